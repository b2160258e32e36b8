//! Set-up: bonding at step 0 and the critical time step.

use super::bonds::Bond;
use super::grid;
use super::math::{dot, norm, sub};
use super::params::Material;
use super::particles::Particles;

/// A bond for every pair with centre distance D ≤ γ_int·(Ri + Rj), equilibrium at its initial
/// distance, sorted by (i, j).
pub fn create_bonds(p: &Particles, m: &Material) -> Vec<Bond> {
    grid::pairs_within(&p.pos, &p.radius, m.interaction_range, 0.0)
        .into_iter()
        .map(|(i, j)| {
            let (ri, rj) = (p.radius[i as usize], p.radius[j as usize]);
            let d = norm(sub(p.pos[j as usize], p.pos[i as usize]));
            Bond {
                i,
                j,
                pen0: ri + rj - d,
                shear: [0.0; 3],
            }
        })
        .collect()
}

/// Critical time step as Yade's `GlobalStiffnessTimeStepper` computes it:
///
/// ```text
/// K_a   = Σ_bonds kn·n_a² + ks·(1 − n_a²)            translational stiffness along axis a [N/m]
/// K_r,a = Σ_bonds ks·ℓ²·(1 − n_a²), ℓ = R − ½·pen     rotational stiffness about a [N·m]
/// dt_c  = min over particles and axes of √(m/K_a), √(I/K_r,a)   [s]
/// ```
/// Returns (dt_c [s], the particle that sets it). Unbonded particles are skipped; with no bond
/// at all, dt_c = ∞.
pub fn critical_time_step(p: &Particles, bonds: &[Bond], m: &Material) -> (f64, u32) {
    let n = p.len();
    let mut kt = vec![[0.0f64; 3]; n];
    let mut kr = vec![[0.0f64; 3]; n];
    for b in bonds {
        let (i, j) = (b.i as usize, b.j as usize);
        let d = sub(p.pos[j], p.pos[i]);
        let dist = norm(d);
        let nrm = [d[0] / dist, d[1] / dist, d[2] / dist];
        let kn = m.kn(p.radius[i], p.radius[j]);
        let ks = m.ks_over_kn * kn;
        let pen = p.radius[i] + p.radius[j] - dist;
        let (li, lj) = (p.radius[i] - 0.5 * pen, p.radius[j] - 0.5 * pen);
        debug_assert!((dot(nrm, nrm) - 1.0).abs() < 1e-9);
        for a in 0..3 {
            let na2 = nrm[a] * nrm[a];
            let k = kn * na2 + ks * (1.0 - na2);
            kt[i][a] += k;
            kt[j][a] += k;
            kr[i][a] += ks * li * li * (1.0 - na2);
            kr[j][a] += ks * lj * lj * (1.0 - na2);
        }
    }
    let mut best = (f64::INFINITY, 0u32);
    for k in 0..n {
        let mass = 1.0 / p.inv_mass[k];
        let inertia = 1.0 / p.inv_inertia[k];
        for a in 0..3 {
            if kt[k][a] > 0.0 {
                let dt = (mass / kt[k][a]).sqrt();
                if dt < best.0 {
                    best = (dt, k as u32);
                }
            }
            if kr[k][a] > 0.0 {
                let dt = (inertia / kr[k][a]).sqrt();
                if dt < best.0 {
                    best = (dt, k as u32);
                }
            }
        }
    }
    best
}

/// The P-wave time step rule of the Yade protocol: `factor`·min(R)/√(E/ρ) [s].
pub fn p_wave_time_step(p: &Particles, m: &Material, factor: f64) -> f64 {
    let (r_min, _, _) = p.radius_stats();
    factor * r_min / m.wave_speed()
}
