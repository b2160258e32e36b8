//! Cohesive bonds and their law (paper Eqs. 1–5; Yade's JCFpm for the semantics).
//!
//! ```text
//! pen   = Ri + Rj − D                        penetration [m] (negative for distant pairs)
//! ΔD    = pen − pen₀                         pen₀ at bonding; ΔD > 0 in compression [m]
//! Fn    = kn·ΔD,  kn = 2·E·Ri·Rj/(Ri + Rj)   normal force [N], stiffness [N/m]   (Eqs. 1, 2)
//! A_int = π·min(Ri, Rj)²                     interaction area [m²]
//! mode I:  Fn < −t·A_int                     → tensile crack, bond removed
//! Fs    = rot(Fs) − ks·Δu_s,  ks = (ks/kn)·kn   incremental shear force [N]          (Eqs. 3, 4)
//! mode II: |Fs| > Fn·tanφ_b + c·A_int        → shear crack; Fs scaled to max(0, Fn·tanφ_c),
//!                                              the pair goes on as a frictional contact   (Eqs. 5, 6)
//! ```
//! The shear force lives in the bond's tangent plane and is carried along as the bond rotates
//! (Yade's `ScGeom::rotate`: the normal's rotation, then the mean spin about the normal, then a
//! projection back onto the plane). Δu_s is the tangential relative displacement of the contact
//! surfaces over the step, taken at Ri·n and −Rj·n with the translation scaled by (Ri + Rj)/D
//! (Yade's `avoidGranularRatcheting`). The torques act at the contact point, arm Ri − ½·pen, so
//! for distant bonds (pen₀ < 0) the shear law is not exactly conservative, as in Yade.

use super::cracks::CrackKind;
use super::math::{F4, Lanes, Real, V3, add, cross, dot, norm, norm2, scale, sub};
use super::params::LawConsts;

/// A cohesive bond between particles `i < j` (40 B; its stiffness kn follows from the radii,
/// [`stiffness`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bond {
    /// First particle.
    pub i: u32,
    /// Second particle (j > i).
    pub j: u32,
    /// Penetration at bonding pen₀ = Ri + Rj − D_eq [m]: the equilibrium of the bond.
    pub pen0: f64,
    /// Shear force on j, in the bond's tangent plane [N].
    pub shear: V3,
}

impl Bond {
    /// Whether the bond still holds (a broken one waits, dead, for the next flush of
    /// [`crate::dem::Sim`]; it exerts no force).
    #[inline(always)]
    pub fn is_intact(&self) -> bool {
        self.pen0 != f64::INFINITY
    }

    /// Mark the bond dead: pen₀ = +∞, so that its Fn is −∞ and the lane law hands it to
    /// [`bond_force`], which returns no force.
    pub fn kill(&mut self) {
        self.pen0 = f64::INFINITY;
    }
}

/// Normal stiffness of a pair kn = 2·E·Ri·Rj/(Ri + Rj) [N/m] (paper Eq. 2), computed as
/// [`crate::dem::Material::kn`] does (bit-identical).
#[inline(always)]
pub fn stiffness<T: Real>(law: &LawConsts, ri: T, rj: T) -> T {
    T::splat(2.0 * law.young_pa) * ri * rj / (ri + rj)
}

/// The force a pair exerts, written by the laws into per-pair scratch (56 B) and gathered per
/// particle. The torque on either particle is (R − ½·pen)·(n × F_i), R its radius
/// ([`PairForce::torque`]): the force acts at the contact point x_i + (Ri − ½·pen)·n.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairForce {
    /// Force on i [N]; the force on j is its opposite.
    pub f_i: V3,
    /// n × F_i [N].
    pub n_x_f: V3,
    /// Penetration Ri + Rj − D [m].
    pub pen: f64,
}

impl PairForce {
    /// Torque on the pair's particle of radius `r` [m], i or j [N·m].
    #[inline(always)]
    pub fn torque(&self, r: f64) -> V3 {
        scale(self.n_x_f, r - 0.5 * self.pen)
    }
}

/// A bond broken by the law this step (the caller turns it into a [`crate::dem::CrackEvent`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Break {
    /// Failure mode.
    pub kind: CrackKind,
    /// Contact point [m].
    pub point: V3,
    /// Unit normal from i to j [-].
    pub normal: V3,
    /// Elastic energy at break ½(Fn²/kn + Fs²/ks) [J].
    pub energy_j: f64,
}

/// Read-only particle state the laws need.
#[derive(Clone, Copy)]
pub struct Kinematics<'a> {
    /// Positions [m].
    pub pos: &'a [V3],
    /// Velocities at the half step [m/s].
    pub vel: &'a [V3],
    /// Angular velocities at the half step [rad/s].
    pub ang_vel: &'a [V3],
    /// Radii [m].
    pub radius: &'a [f64],
    /// Time step [s].
    pub dt: f64,
}

impl<'a> Kinematics<'a> {
    /// The same slices cut to the length of `pos`, so that one bounds check per particle index
    /// covers all of them in the hot loops (panics if one is shorter).
    #[inline(always)]
    pub fn same_len(self) -> Self {
        let n = self.pos.len();
        Kinematics {
            pos: self.pos,
            vel: &self.vel[..n],
            ang_vel: &self.ang_vel[..n],
            radius: &self.radius[..n],
            dt: self.dt,
        }
    }
}

/// Geometry of a pair at the current positions, in `f64` or in two lanes ([`F2`]).
#[derive(Debug, Clone, Copy)]
pub struct PairGeom<T = f64> {
    /// Unit normal from i to j [-].
    pub n: [T; 3],
    /// Centre distance D [m].
    pub dist: T,
    /// 1/D [1/m].
    pub inv_dist: T,
    /// Penetration Ri + Rj − D [m].
    pub pen: T,
    /// Radius of i [m].
    pub ri: T,
    /// Radius of j [m].
    pub rj: T,
}

impl PairGeom {
    /// Contact point x_i + (Ri − ½·pen)·n [m] (Yade's convention).
    #[inline(always)]
    pub fn point(&self, xi: V3) -> V3 {
        add(xi, scale(self.n, self.ri - 0.5 * self.pen))
    }
}

/// Geometry of a pair from the centres `xi`, `xj` [m] and radii `ri`, `rj` [m].
#[inline(always)]
pub fn geom<T: Real>(xi: [T; 3], xj: [T; 3], ri: T, rj: T) -> PairGeom<T> {
    let d = sub(xj, xi);
    let dist = norm(d);
    let inv_dist = T::splat(1.0) / dist;
    PairGeom {
        n: scale(d, inv_dist),
        dist,
        inv_dist,
        pen: ri + rj - dist,
        ri,
        rj,
    }
}

/// Geometry of pair (i, j).
#[inline(always)]
pub fn pair_geom(k: &Kinematics, i: usize, j: usize) -> PairGeom {
    geom(k.pos[i], k.pos[j], k.radius[i], k.radius[j])
}

/// Carry the shear force `s` [N] of pair (i, j) over one step and add −ks·Δu_s.
///
/// ```text
/// Δv     = v_j − v_i
/// θ_⊥    = (dt/D)·(n × Δv)                 rotation of the normal over the step (= n_prev × n,
///                                          with n_prev from the leapfrog positions x − v·dt and
///                                          |x_j − x_i| one step ago taken as D)
/// θ_∥    = ½·dt·((ω_i + ω_j)·n)·n          mean spin about the normal
/// Fs    ← Fs − Fs × θ_⊥;  Fs ← Fs − Fs × θ_∥;  Fs ← Fs − (n·Fs)·n
/// v_s    = α·(Δv − (n·Δv)·n) − (Ri·ω_i + Rj·ω_j) × n,   α = (Ri + Rj)/D
/// Fs    ← Fs − ks·dt·v_s
/// ```
#[inline(always)]
pub fn update_shear(k: &Kinematics, i: usize, j: usize, g: &PairGeom, s: V3, ks: f64) -> V3 {
    let v = [k.vel[i], k.vel[j], k.ang_vel[i], k.ang_vel[j]];
    shear_step(g, v, s, ks, k.dt)
}

/// [`update_shear`] on loaded values: `v` = [v_i, v_j, ω_i, ω_j] [m/s, rad/s], `dt` [s].
#[inline(always)]
pub fn shear_step<T: Real>(g: &PairGeom<T>, v: [[T; 3]; 4], s: [T; 3], ks: T, dt: f64) -> [T; 3] {
    let [vi, vj, wi, wj] = v;
    let n = g.n;
    let dv = sub(vj, vi);
    let orth = scale(cross(n, dv), T::splat(dt) * g.inv_dist);
    let mut s = sub(s, cross(s, orth));
    let twist = scale(n, T::splat(0.5 * dt) * dot(add(wi, wj), n));
    s = sub(s, cross(s, twist));
    s = sub(s, scale(n, dot(n, s)));
    // tangential relative velocity of the contact surfaces of j with respect to i, Yade's
    // avoidGranularRatcheting form: constant branches Ri·n, −Rj·n, translation scaled by α
    let alpha = (g.ri + g.rj) * g.inv_dist;
    let dv_t = sub(dv, scale(n, dot(n, dv)));
    let spin = add(scale(wi, g.ri), scale(wj, g.rj));
    let vs = sub(scale(dv_t, alpha), cross(spin, n));
    sub(s, scale(vs, ks * T::splat(dt)))
}

/// The force on i and n × F_i from a normal force `fn_n` [N] (positive in compression) and a
/// shear force `s` on j [N], in `f64` or lanes: (F_i, n × F_i).
#[inline(always)]
pub fn force_and_moment<T: Real>(g: &PairGeom<T>, fn_n: T, s: [T; 3]) -> ([T; 3], [T; 3]) {
    let f_i = scale(add(scale(g.n, fn_n), s), T::splat(-1.0));
    (f_i, cross(g.n, f_i))
}

/// The pair force from a normal force `fn_n` [N] (positive in compression) and a shear force
/// `s` on j [N].
#[inline(always)]
pub fn pair_force(g: &PairGeom, fn_n: f64, s: V3) -> PairForce {
    let (f_i, n_x_f) = force_and_moment(g, fn_n, s);
    PairForce {
        f_i,
        n_x_f,
        pen: g.pen,
    }
}

/// The intact-bond part of the law, in `f64` or lanes: geometry, Fn, the updated Fs and the two
/// failure tests. Shared by [`bond_force`] and [`bond_forces`] so that both compute the same bits.
struct Trial<T> {
    g: PairGeom<T>,
    kn: T,
    ks: T,
    fn_n: T,
    /// −t·A_int: tensile failure when Fn < it [N].
    fn_min: T,
    s: [T; 3],
    fs2: T,
    /// c·A_int + Fn·tanφ_b [N].
    fs_max: T,
}

#[inline(always)]
fn trial<T: Real>(
    x: [[T; 3]; 2],
    r: [T; 2],
    v: [[T; 3]; 4],
    pen0: T,
    shear: [T; 3],
    law: &LawConsts,
    dt: f64,
) -> Trial<T> {
    let g = geom(x[0], x[1], r[0], r[1]);
    let kn = stiffness(law, r[0], r[1]);
    let dd = g.pen - pen0;
    let fn_n = kn * dd;
    let ks = T::splat(law.ks_over_kn) * kn;
    // A_int = π·min(Ri, Rj)², as Material::area
    let rmin = r[0].min(r[1]);
    let area = T::splat(std::f64::consts::PI) * rmin * rmin;
    let fn_min = T::splat(-law.tensile_pa) * area;
    let s = shear_step(&g, v, shear, ks, dt);
    let fs2 = norm2(s);
    let fs_max = T::splat(law.cohesion_pa) * area + fn_n * T::splat(law.tan_bond);
    Trial {
        g,
        kn,
        ks,
        fn_n,
        fn_min,
        s,
        fs2,
        fs_max,
    }
}

/// The cohesive law for one bond: updates its shear force, returns the pair force and, when the
/// bond breaks this step, the break. A tensile break exerts no force this step (Yade erases the
/// interaction); a shear break exerts the capped force and the caller turns the bond into a
/// frictional contact. A dead bond ([`Bond::kill`]) exerts nothing and does not break again.
#[inline(always)]
pub fn bond_force(b: &mut Bond, k: &Kinematics, law: &LawConsts) -> (PairForce, Option<Break>) {
    if !b.is_intact() {
        return (PairForce::default(), None);
    }
    let (i, j) = (b.i as usize, b.j as usize);
    let v = [k.vel[i], k.vel[j], k.ang_vel[i], k.ang_vel[j]];
    let t = trial(
        [k.pos[i], k.pos[j]],
        [k.radius[i], k.radius[j]],
        v,
        b.pen0,
        b.shear,
        law,
        k.dt,
    );
    let (g, fn_n) = (t.g, t.fn_n);
    if fn_n < t.fn_min {
        let energy_j = 0.5 * (fn_n * fn_n / t.kn + norm2(b.shear) / t.ks);
        let brk = Break {
            kind: CrackKind::Tensile,
            point: g.point(k.pos[i]),
            normal: g.n,
            energy_j,
        };
        return (PairForce::default(), Some(brk));
    }
    let mut s = t.s;
    let mut brk = None;
    // |Fs| > Fs,max without a square root on the intact path
    if t.fs_max < 0.0 || t.fs2 > t.fs_max * t.fs_max {
        let fs = t.fs2.sqrt();
        let energy_j = 0.5 * (fn_n * fn_n / t.kn + fs * fs / t.ks);
        brk = Some(Break {
            kind: CrackKind::Shear,
            point: g.point(k.pos[i]),
            normal: g.n,
            energy_j,
        });
        let cap = (fn_n * law.tan_contact).max(0.0);
        s = if fs > 0.0 {
            scale(s, cap / fs)
        } else {
            [0.0; 3]
        };
    }
    b.shear = s;
    (pair_force(&g, fn_n, s), brk)
}

/// Lanes of the bond law in [`bond_forces`].
pub type BondLanes = F4;

/// The cohesive law over a run of bonds, [`BondLanes`] at a time (bit-identical to
/// [`bond_force`] per bond, which takes over for a group of bonds where one breaks and for the
/// last bonds that do not fill a group). `out[m]` receives bond m's force; breaks are pushed as
/// (`base` + m, break).
pub fn bond_forces(
    bonds: &mut [Bond],
    out: &mut [PairForce],
    k: &Kinematics,
    law: &LawConsts,
    base: u32,
    broken: &mut Vec<(u32, Break)>,
) {
    bond_forces_in::<BondLanes>(bonds, out, k, law, base, broken)
}

#[inline(always)]
fn bond_forces_in<L: Lanes>(
    bonds: &mut [Bond],
    out: &mut [PairForce],
    k: &Kinematics,
    law: &LawConsts,
    base: u32,
    broken: &mut Vec<(u32, Break)>,
) {
    assert_eq!(bonds.len(), out.len());
    let k = k.same_len();
    let (pos, vel, w, rad) = (k.pos, k.vel, k.ang_vel, k.radius);
    let scalar = |m: usize, b: &mut Bond, o: &mut PairForce, broken: &mut Vec<(u32, Break)>| {
        let (f, brk) = bond_force(b, &k, law);
        *o = f;
        if let Some(x) = brk {
            broken.push((base + m as u32, x));
        }
    };
    let mut bs = bonds.chunks_exact_mut(L::N);
    let mut os = out.chunks_exact_mut(L::N);
    let mut m = 0;
    for (bg, og) in (&mut bs).zip(&mut os) {
        let lane = |l: usize| &bg[if l < L::N { l } else { 0 }];
        let (b0, b1, b2, b3) = (lane(0), lane(1), lane(2), lane(3));
        let iv = [b0.i as usize, b1.i as usize, b2.i as usize, b3.i as usize];
        let jv = [b0.j as usize, b1.j as usize, b2.j as usize, b3.j as usize];
        let t = trial(
            [load3(pos, &iv), load3(pos, &jv)],
            [L::from_fn(|l| rad[iv[l]]), L::from_fn(|l| rad[jv[l]])],
            [
                load3(vel, &iv),
                load3(vel, &jv),
                load3(w, &iv),
                load3(w, &jv),
            ],
            L::from_fn(|l| lane(l).pen0),
            [
                L::from_fn(|l| lane(l).shear[0]),
                L::from_fn(|l| lane(l).shear[1]),
                L::from_fn(|l| lane(l).shear[2]),
            ],
            law,
            k.dt,
        );
        // any failure (tensile, or shear: Fs,max < 0 or |Fs|² > Fs,max²) → the scalar law
        let fails = t.fn_n.lt_mask(t.fn_min)
            | t.fs_max.lt_mask(L::splat(0.0))
            | (t.fs_max * t.fs_max).lt_mask(t.fs2);
        if fails != 0 {
            for (l, (b, o)) in bg.iter_mut().zip(og.iter_mut()).enumerate() {
                scalar(m + l, b, o, broken);
            }
        } else {
            let (f, nf) = force_and_moment(&t.g, t.fn_n, t.s);
            let un = |v: [L; 3]| [v[0].to_array(), v[1].to_array(), v[2].to_array()];
            let (s, f, nf, pen) = (un(t.s), un(f), un(nf), t.g.pen.to_array());
            for l in 0..L::N {
                bg[l].shear = [s[0][l], s[1][l], s[2][l]];
                og[l] = PairForce {
                    f_i: [f[0][l], f[1][l], f[2][l]],
                    n_x_f: [nf[0][l], nf[1][l], nf[2][l]],
                    pen: pen[l],
                };
            }
        }
        m += L::N;
    }
    for (b, o) in bs.into_remainder().iter_mut().zip(os.into_remainder()) {
        scalar(m, b, o, broken);
        m += 1;
    }
}

/// Lanes l of `v[idx[l]]`.
#[inline(always)]
fn load3<L: Lanes>(v: &[V3], idx: &[usize; 4]) -> [L; 3] {
    [
        L::from_fn(|l| v[idx[l]][0]),
        L::from_fn(|l| v[idx[l]][1]),
        L::from_fn(|l| v[idx[l]][2]),
    ]
}

/// Elastic energy stored in a bond ½·kn·ΔD² + ½·|Fs|²/ks [J].
pub fn bond_energy(b: &Bond, k: &Kinematics, law: &LawConsts) -> f64 {
    let g = pair_geom(k, b.i as usize, b.j as usize);
    let kn = stiffness(law, g.ri, g.rj);
    let dd = g.pen - b.pen0;
    0.5 * kn * dd * dd + 0.5 * norm2(b.shear) / (law.ks_over_kn * kn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::params::Material;

    const R: f64 = 1e-3;

    fn kin<'a>(pos: &'a [V3], vel: &'a [V3], w: &'a [V3], r: &'a [f64], dt: f64) -> Kinematics<'a> {
        Kinematics {
            pos,
            vel,
            ang_vel: w,
            radius: r,
            dt,
        }
    }

    fn bond_at_touch() -> Bond {
        Bond {
            i: 0,
            j: 1,
            pen0: 0.0,
            shear: [0.0; 3],
        }
    }

    #[test]
    fn normal_stiffness_is_kn_delta() {
        let m = Material::default();
        let law = m.law();
        let mut b = bond_at_touch();
        let delta = 1e-7;
        let pos = [[0.0; 3], [2.0 * R - delta, 0.0, 0.0]];
        let z = [[0.0; 3]; 2];
        let (f, brk) = bond_force(&mut b, &kin(&pos, &z, &z, &[R, R], 1e-8), &law);
        assert!(brk.is_none());
        let kn = 2.0 * 15e9 * R * R / (2.0 * R);
        assert!((f.f_i[0] + kn * delta).abs() < 1e-9 * kn * delta, "{f:?}");
        assert_eq!(f.f_i[1], 0.0);
        assert_eq!(f.torque(R), [0.0; 3]);
    }

    #[test]
    fn tensile_break_exactly_at_t_times_area() {
        let m = Material::default();
        let law = m.law();
        let kn = m.kn(R, R);
        let limit = m.tensile_strength_pa * std::f64::consts::PI * R * R / kn; // stretch at break
        let z = [[0.0; 3]; 2];
        for (factor, breaks) in [(0.999, false), (1.001, true)] {
            let mut b = bond_at_touch();
            let pos = [[0.0; 3], [2.0 * R + factor * limit, 0.0, 0.0]];
            let (f, brk) = bond_force(&mut b, &kin(&pos, &z, &z, &[R, R], 1e-8), &law);
            assert_eq!(brk.is_some(), breaks, "factor {factor}");
            if let Some(brk) = brk {
                assert_eq!(brk.kind, CrackKind::Tensile);
                assert_eq!(f, PairForce::default());
                assert!((brk.point[0] - (R + 0.5 * factor * limit)).abs() < 1e-15);
                let fn_n = kn * factor * limit;
                assert!((brk.energy_j - 0.5 * fn_n * fn_n / kn).abs() < 1e-12 * brk.energy_j);
            } else {
                assert!((f.f_i[0] - kn * factor * limit).abs() < 1e-6 * kn * limit);
            }
        }
    }

    #[test]
    fn shear_break_at_mohr_coulomb_cap_then_friction() {
        let m = Material::default();
        let law = m.law();
        let kn = m.kn(R, R);
        let ks = m.ks_over_kn * kn;
        let area = std::f64::consts::PI * R * R;
        let delta = 2e-7; // compression
        let fn_n = kn * delta;
        let cap = fn_n * law.tan_bond + m.cohesion_pa * area;
        let dt = 1e-8;
        let z = [[0.0; 3]; 2];
        for (factor, breaks) in [(0.999, false), (1.001, true)] {
            let mut b = bond_at_touch();
            let alpha = 2.0 * R / (2.0 * R - delta); // Yade's translation scaling (Ri + Rj)/D
            let u = factor * cap / (ks * dt * alpha); // tangential speed of j along y
            let pos = [[0.0; 3], [2.0 * R - delta, 0.0, 0.0]];
            let vel = [[0.0; 3], [0.0, u, 0.0]];
            let (f, brk) = bond_force(&mut b, &kin(&pos, &vel, &z, &[R, R], dt), &law);
            assert_eq!(brk.is_some(), breaks, "factor {factor}");
            let fs = norm(b.shear);
            if breaks {
                assert_eq!(brk.unwrap().kind, CrackKind::Shear);
                assert!(
                    (fs - fn_n * law.tan_contact).abs() < 1e-9 * fs,
                    "residual {fs}"
                );
            } else {
                assert!((fs - factor * cap).abs() < 1e-6 * cap, "{fs} vs {cap}");
                // force on j is +shear, on i −shear; torques from the shear force
                assert!((f.f_i[1] + b.shear[1]).abs() < 1e-9 * fs);
                let (ti, tj) = (f.torque(R), f.torque(R));
                assert!(ti[2].abs() > 0.0 && (ti[2] - tj[2]).abs() < 1e-9 * ti[2].abs());
            }
        }
    }

    #[test]
    fn shear_force_rotates_with_the_bond() {
        // a bond along x with a shear force along y, whose pair rotates rigidly by a small angle
        // about z in one step, keeps |Fs| and stays perpendicular to the new normal
        let m = Material::default();
        let law = m.law();
        let dt = 1e-6;
        let th: f64 = 1e-3; // rotation in one step [rad]
        let w = th / dt;
        let d = 2.0 * R;
        let pos = [[0.0; 3], [d * th.cos(), d * th.sin(), 0.0]];
        // rigid rotation about particle 0's centre at rate w: v_j = w × r
        let vel = [[0.0; 3], [-w * pos[1][1], w * pos[1][0], 0.0]];
        let spin = [[0.0, 0.0, w], [0.0, 0.0, w]];
        let mut b = Bond {
            i: 0,
            j: 1,
            pen0: 0.0,
            shear: [0.0, 1.0, 0.0],
        };
        // correct the previous positions: x_prev = x − v·dt is the leapfrog one
        let _ = bond_force(&mut b, &kin(&pos, &vel, &spin, &[R, R], dt), &law);
        let n = [th.cos(), th.sin(), 0.0];
        assert!(dot(b.shear, n).abs() < 1e-12);
        assert!((norm(b.shear) - 1.0).abs() < 1e-5, "{:?}", b.shear);
    }

    #[test]
    fn stiffness_is_material_kn() {
        let m = Material::default();
        for (a, b) in [(R, R), (0.7 * R, 1.3 * R), (1.9e-3, 2.3e-4)] {
            assert_eq!(stiffness(&m.law(), a, b).to_bits(), m.kn(a, b).to_bits());
        }
    }

    /// The two-lane law gives the bits of the scalar one, on intact bonds and on bonds that
    /// break in tension or in shear (mixed in one pair of lanes), with an odd count.
    #[test]
    fn lanes_are_bit_identical_to_the_scalar_law() {
        use rand::Rng as _;
        let m = Material::default();
        let law = m.law();
        let mut rng = crate::rng::stream(3, 0);
        let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
        let n = 62;
        let pos: Vec<V3> = (0..n)
            .map(|k| {
                [
                    k as f64 * 1.9 * R + u(-1e-5, 1e-5),
                    u(-1e-5, 1e-5),
                    u(-1e-5, 1e-5),
                ]
            })
            .collect();
        let vel: Vec<V3> = (0..n)
            .map(|_| [u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)])
            .collect();
        let w: Vec<V3> = (0..n)
            .map(|_| [u(-1e3, 1e3), u(-1e3, 1e3), u(-1e3, 1e3)])
            .collect();
        let rad: Vec<f64> = (0..n).map(|_| u(0.9 * R, 1.1 * R)).collect();
        let bonds: Vec<Bond> = (0..n - 1)
            .map(|k| {
                // spread pen₀ and Fs so that some bonds break in tension and some in shear
                let d = norm(sub(pos[k + 1], pos[k]));
                let pen0 = rad[k] + rad[k + 1] - d + u(-1e-6, 1.2e-6);
                let s = u(0.0, 160.0);
                Bond {
                    i: k as u32,
                    j: k as u32 + 1,
                    pen0,
                    shear: [0.0, s, u(-s, s)],
                }
            })
            .collect();
        let k = kin(&pos, &vel, &w, &rad, 1e-7);
        let mut scalar_bonds = bonds.clone();
        let scalar: Vec<_> = scalar_bonds
            .iter_mut()
            .map(|b| bond_force(b, &k, &law))
            .collect();
        let kinds: Vec<_> = scalar.iter().filter_map(|x| x.1.map(|b| b.kind)).collect();
        assert!(kinds.contains(&CrackKind::Tensile) && kinds.contains(&CrackKind::Shear));
        assert!(
            kinds.len() < bonds.len() / 2,
            "most bonds intact: {}",
            kinds.len()
        );
        let bits = |f: &PairForce| {
            let mut v: Vec<u64> = f.f_i.iter().chain(&f.n_x_f).map(|x| x.to_bits()).collect();
            v.push(f.pen.to_bits());
            v
        };
        let expect: Vec<_> = scalar
            .iter()
            .enumerate()
            .filter_map(|(m, x)| x.1.map(|b| (10 + m as u32, b)))
            .collect();
        let sb: Vec<_> = scalar_bonds
            .iter()
            .map(|b| b.shear.map(f64::to_bits))
            .collect();
        type Law =
            fn(&mut [Bond], &mut [PairForce], &Kinematics, &LawConsts, u32, &mut Vec<(u32, Break)>);
        let laws: [(&str, Law); 3] = [
            ("F2", bond_forces_in::<crate::dem::math::F2>),
            ("F4", bond_forces_in::<F4>),
            ("BondLanes", bond_forces),
        ];
        for (name, law_fn) in laws {
            let mut lb = bonds.clone();
            let mut out = vec![PairForce::default(); lb.len()];
            let mut broken = Vec::new();
            law_fn(&mut lb, &mut out, &k, &law, 10, &mut broken);
            for (m, ((sf, _), o)) in scalar.iter().zip(&out).enumerate() {
                assert_eq!(bits(sf), bits(o), "{name}: bond {m}");
            }
            let lbits: Vec<_> = lb.iter().map(|b| b.shear.map(f64::to_bits)).collect();
            assert_eq!(sb, lbits, "{name}");
            assert_eq!(broken, expect, "{name}");
        }
    }
}
