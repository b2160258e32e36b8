//! The first packing generator (version 1 of [`super::packing::GENERATOR_VERSION`]), kept as
//! the reference that [`super::packing::generate`] is compared with (contact fabric, speed) in
//! tests and in `benches/pack.rs`. Do not use it for runs: it is 5–10× slower.

use rayon::prelude::*;

use super::error::DemError;
use super::grid::CellGrid;
use super::math::{V3, norm2, scale, sub};
use super::packing::{GenerateReport, GenerateSpec, Packing};

/// Generate a dense random packing: radii drawn uniformly in mean·(1 ± spread) until the solid
/// volume reaches (1 − porosity)·V_box, centres drawn uniformly in the box, then grown from
/// half size to full size while overlaps are relaxed (Jacobi iterations, each sphere moved by
/// half of each overlap, kept inside the box). Deterministic for a seed, whatever the threads.
pub fn generate(spec: &GenerateSpec) -> Result<(Packing, GenerateReport), DemError> {
    spec.validate()?;
    let (mut pos, radius) = super::packing::draw(spec)?;
    let n = radius.len();
    let v_box = spec.box_m[0] * spec.box_m[1] * spec.box_m[2];
    let stages = 40usize;
    let mut cur_r = radius.clone();
    let mut sweeps = 0;
    for s in 0..=stages {
        let f = 0.5 + 0.5 * (s as f64 / stages as f64);
        cur_r.iter_mut().zip(&radius).for_each(|(c, r)| *c = r * f);
        let iters = if s == stages { 3000 } else { 60 };
        for _ in 0..iters {
            let moved = relax(&mut pos, &cur_r, spec.box_m);
            sweeps += 1;
            if moved < 1e-5 * spec.mean_radius_m {
                break;
            }
        }
    }
    let (max_ov, mean_ov, contacts) = super::packing::overlap_stats(&pos, &radius);
    let pk = Packing { pos, radius };
    let rep = GenerateReport {
        n_spheres: n,
        porosity: 1.0 - pk.solid_volume() / v_box,
        max_overlap_rel: max_ov,
        mean_overlap_rel: mean_ov,
        contacts_per_sphere: contacts,
        bonds_per_sphere: super::packing::bonds_per_sphere(&pk),
        sweeps,
        neighbour_builds: sweeps,
    };
    Ok((pk, rep))
}

/// One Jacobi relaxation sweep; returns the largest displacement [m].
fn relax(pos: &mut [V3], radius: &[f64], box_m: [f64; 3]) -> f64 {
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let grid = CellGrid::build(pos, 2.0 * r_max);
    let disp: Vec<V3> = (0..pos.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| {
            let mut d = [0.0; 3];
            grid.for_each_near(&pos[i], |j| {
                let j = j as usize;
                if j == i {
                    return;
                }
                let dx = sub(pos[i], pos[j]);
                let dist2 = norm2(dx);
                let reach = radius[i] + radius[j];
                if dist2 < reach * reach {
                    let dist = dist2.sqrt().max(1e-12 * reach);
                    let ov = reach - dist;
                    let dir = if dist2 > 0.0 {
                        scale(dx, 1.0 / dist)
                    } else {
                        [1.0, 0.0, 0.0]
                    };
                    d = super::math::add(d, scale(dir, 0.5 * ov));
                }
            });
            d
        })
        .collect();
    let mut max_m: f64 = 0.0;
    for (i, p) in pos.iter_mut().enumerate() {
        let r = radius[i];
        for a in 0..3 {
            let old = p[a];
            p[a] = (p[a] + disp[i][a]).clamp(r, (box_m[a] - r).max(r));
            max_m = max_m.max((p[a] - old).abs());
        }
    }
    max_m
}
