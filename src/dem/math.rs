//! Small 3-vector helpers on `[f64; 3]` (no dependency, inlined in the hot loops).

/// A 3-vector.
pub type V3 = [f64; 3];

/// a + b
#[inline(always)]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// a − b
#[inline(always)]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// s·a
#[inline(always)]
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// a·b
#[inline(always)]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// a × b
#[inline(always)]
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// |a|²
#[inline(always)]
pub fn norm2(a: V3) -> f64 {
    dot(a, a)
}
/// |a|
#[inline(always)]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
/// Sign with sign(0) = 0 (as Yade's `Mathr::Sign`).
#[inline(always)]
pub fn sign0(x: f64) -> f64 {
    // branchless: the sign of the damping term is data-dependent and unpredictable
    ((x > 0.0) as i8 - (x < 0.0) as i8) as f64
}

#[cfg(test)]
mod tests {
    #[test]
    fn sign0_matches_yade() {
        assert_eq!(super::sign0(2.5), 1.0);
        assert_eq!(super::sign0(-1e-300), -1.0);
        assert_eq!(super::sign0(0.0), 0.0);
        assert_eq!(super::sign0(-0.0), 0.0);
        assert_eq!(super::sign0(f64::NAN), 0.0);
    }
}
