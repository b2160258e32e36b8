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
use super::math::{V3, add, cross, dot, norm, norm2, scale, sub};
use super::params::{LawConsts, Material};

/// A cohesive bond between particles `i < j` (40 B + its stiffness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    /// First particle.
    pub i: u32,
    /// Second particle (j > i).
    pub j: u32,
    /// Penetration at bonding pen₀ = Ri + Rj − D_eq [m]: the equilibrium of the bond.
    pub pen0: f64,
    /// Normal stiffness kn [N/m].
    pub kn: f64,
    /// Shear force on j, in the bond's tangent plane [N].
    pub shear: V3,
}

/// The force a pair exerts, written by the laws into per-pair scratch and gathered per particle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairForce {
    /// Force on i [N]; the force on j is its opposite.
    pub f_i: V3,
    /// Torque on i [N·m].
    pub t_i: V3,
    /// Torque on j [N·m].
    pub t_j: V3,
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

/// Geometry of a pair at the current positions.
#[derive(Debug, Clone, Copy)]
pub struct PairGeom {
    /// Unit normal from i to j [-].
    pub n: V3,
    /// Centre distance D [m].
    pub dist: f64,
    /// 1/D [1/m].
    pub inv_dist: f64,
    /// Penetration Ri + Rj − D [m].
    pub pen: f64,
    /// Radius of i [m].
    pub ri: f64,
    /// Radius of j [m].
    pub rj: f64,
}

impl PairGeom {
    /// Contact point x_i + (Ri − ½·pen)·n [m] (Yade's convention).
    #[inline(always)]
    pub fn point(&self, xi: V3) -> V3 {
        add(xi, scale(self.n, self.ri - 0.5 * self.pen))
    }
}

/// Geometry of pair (i, j).
#[inline(always)]
pub fn pair_geom(k: &Kinematics, i: usize, j: usize) -> PairGeom {
    let d = sub(k.pos[j], k.pos[i]);
    let dist = norm(d);
    let inv_dist = 1.0 / dist;
    let (ri, rj) = (k.radius[i], k.radius[j]);
    PairGeom {
        n: scale(d, inv_dist),
        dist,
        inv_dist,
        pen: ri + rj - dist,
        ri,
        rj,
    }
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
    let dt = k.dt;
    let (wi, wj) = (k.ang_vel[i], k.ang_vel[j]);
    let n = g.n;
    let dv = sub(k.vel[j], k.vel[i]);
    let orth = scale(cross(n, dv), dt * g.inv_dist);
    let mut s = sub(s, cross(s, orth));
    let twist = scale(n, 0.5 * dt * dot(add(wi, wj), n));
    s = sub(s, cross(s, twist));
    s = sub(s, scale(n, dot(n, s)));
    // tangential relative velocity of the contact surfaces of j with respect to i, Yade's
    // avoidGranularRatcheting form: constant branches Ri·n, −Rj·n, translation scaled by α
    let alpha = (g.ri + g.rj) * g.inv_dist;
    let dv_t = sub(dv, scale(n, dot(n, dv)));
    let spin = add(scale(wi, g.ri), scale(wj, g.rj));
    let vs = sub(scale(dv_t, alpha), cross(spin, n));
    sub(s, scale(vs, ks * dt))
}

/// The force on i and the torques from a normal force `fn_n` [N] (positive in compression) and
/// a shear force `s` on j [N].
#[inline(always)]
pub fn pair_force(g: &PairGeom, fn_n: f64, s: V3) -> PairForce {
    let f_i = scale(add(scale(g.n, fn_n), s), -1.0);
    let nf = cross(g.n, f_i);
    PairForce {
        f_i,
        t_i: scale(nf, g.ri - 0.5 * g.pen),
        t_j: scale(nf, g.rj - 0.5 * g.pen),
    }
}

/// The cohesive law for one bond: updates its shear force, returns the pair force and, when the
/// bond breaks this step, the break. A tensile break exerts no force this step (Yade erases the
/// interaction); a shear break exerts the capped force and the caller turns the bond into a
/// frictional contact.
#[inline(always)]
pub fn bond_force(b: &mut Bond, k: &Kinematics, law: &LawConsts) -> (PairForce, Option<Break>) {
    let (i, j) = (b.i as usize, b.j as usize);
    let g = pair_geom(k, i, j);
    let dd = g.pen - b.pen0;
    let fn_n = b.kn * dd;
    let ks = law.ks_over_kn * b.kn;
    let area = Material::area(g.ri, g.rj);
    if fn_n < -law.tensile_pa * area {
        let energy_j = 0.5 * (fn_n * fn_n / b.kn + norm2(b.shear) / ks);
        let brk = Break {
            kind: CrackKind::Tensile,
            point: g.point(k.pos[i]),
            normal: g.n,
            energy_j,
        };
        return (PairForce::default(), Some(brk));
    }
    let mut s = update_shear(k, i, j, &g, b.shear, ks);
    let fs2 = norm2(s);
    let fs_max = law.cohesion_pa * area + fn_n * law.tan_bond;
    let mut brk = None;
    // |Fs| > Fs,max without a square root on the intact path
    if fs_max < 0.0 || fs2 > fs_max * fs_max {
        let fs = fs2.sqrt();
        let energy_j = 0.5 * (fn_n * fn_n / b.kn + fs * fs / ks);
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

/// Elastic energy stored in a bond ½·kn·ΔD² + ½·|Fs|²/ks [J].
pub fn bond_energy(b: &Bond, k: &Kinematics, law: &LawConsts) -> f64 {
    let g = pair_geom(k, b.i as usize, b.j as usize);
    let dd = g.pen - b.pen0;
    0.5 * b.kn * dd * dd + 0.5 * norm2(b.shear) / (law.ks_over_kn * b.kn)
}

#[cfg(test)]
mod tests {
    use super::*;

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

    fn bond_at_touch(m: &Material) -> Bond {
        Bond {
            i: 0,
            j: 1,
            pen0: 0.0,
            kn: m.kn(R, R),
            shear: [0.0; 3],
        }
    }

    #[test]
    fn normal_stiffness_is_kn_delta() {
        let m = Material::default();
        let law = m.law();
        let mut b = bond_at_touch(&m);
        let delta = 1e-7;
        let pos = [[0.0; 3], [2.0 * R - delta, 0.0, 0.0]];
        let z = [[0.0; 3]; 2];
        let (f, brk) = bond_force(&mut b, &kin(&pos, &z, &z, &[R, R], 1e-8), &law);
        assert!(brk.is_none());
        let kn = 2.0 * 15e9 * R * R / (2.0 * R);
        assert!((f.f_i[0] + kn * delta).abs() < 1e-9 * kn * delta, "{f:?}");
        assert_eq!(f.f_i[1], 0.0);
        assert_eq!(f.t_i, [0.0; 3]);
    }

    #[test]
    fn tensile_break_exactly_at_t_times_area() {
        let m = Material::default();
        let law = m.law();
        let kn = m.kn(R, R);
        let limit = m.tensile_strength_pa * std::f64::consts::PI * R * R / kn; // stretch at break
        let z = [[0.0; 3]; 2];
        for (factor, breaks) in [(0.999, false), (1.001, true)] {
            let mut b = bond_at_touch(&m);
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
            let mut b = bond_at_touch(&m);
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
                assert!(
                    f.t_i[2].abs() > 0.0 && (f.t_i[2] - f.t_j[2]).abs() < 1e-9 * f.t_i[2].abs()
                );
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
            kn: m.kn(R, R),
            shear: [0.0, 1.0, 0.0],
        };
        // correct the previous positions: x_prev = x − v·dt is the leapfrog one
        let _ = bond_force(&mut b, &kin(&pos, &vel, &spin, &[R, R], dt), &law);
        let n = [th.cos(), th.sin(), 0.0];
        assert!(dot(b.shear, n).abs() < 1e-12);
        assert!((norm(b.shear) - 1.0).abs() < 1e-5, "{:?}", b.shear);
    }
}
