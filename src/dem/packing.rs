//! Packings: read from CSV, or generated (seeded, dense, random).

use std::path::Path;

use rand::Rng as _;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::{DemError, positive};
use super::grid::CellGrid;
use super::math::{V3, norm2, scale, sub};

/// Sphere centres [m] and radii [m].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Packing {
    /// Centres [m].
    pub pos: Vec<V3>,
    /// Radii [m].
    pub radius: Vec<f64>,
}

impl Packing {
    /// Porosity of the packing within the box of its sphere surfaces, 1 − ΣV/V_box [-].
    pub fn porosity(&self) -> f64 {
        let (lo, hi) = super::particles::surface_bounds(&self.pos, &self.radius);
        let v_box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
        1.0 - self.solid_volume() / v_box
    }

    /// Σ (4/3)·π·R³ [m³].
    pub fn solid_volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }
}

/// Parse a packing CSV `x_m,y_m,z_m,radius_m` (also `x,y,z,r`); the header is optional.
/// `name` is used in messages (`name row 17: radius_m = -0.002 must be > 0`); rows are 1-based
/// line numbers in the file.
pub fn parse_csv(text: &str, name: &str) -> Result<Packing, DemError> {
    let row_err = |row: usize, message: String| DemError::PackingRow {
        file: name.to_string(),
        row,
        message,
    };
    let mut pk = Packing::default();
    let mut cols = ["x_m", "y_m", "z_m", "radius_m"];
    let mut order = [0usize, 1, 2, 3];
    for (ln, line) in text.lines().enumerate() {
        let row = ln + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        if pk.pos.is_empty() && fields.first().is_some_and(|f| f.parse::<f64>().is_err()) {
            // header
            if fields.len() != 4 {
                return Err(row_err(
                    row,
                    format!(
                        "header has {} columns, expected 4 (x_m,y_m,z_m,radius_m)",
                        fields.len()
                    ),
                ));
            }
            for (c, f) in fields.iter().enumerate() {
                let k = match f.to_ascii_lowercase().as_str() {
                    "x" | "x_m" => 0,
                    "y" | "y_m" => 1,
                    "z" | "z_m" => 2,
                    "r" | "radius" | "radius_m" => 3,
                    other => {
                        return Err(row_err(
                            row,
                            format!("unknown column `{other}` (expected x_m, y_m, z_m, radius_m)"),
                        ));
                    }
                };
                order[k] = c;
                cols[k] = ["x_m", "y_m", "z_m", "radius_m"][k];
            }
            continue;
        }
        if fields.len() != 4 {
            return Err(row_err(
                row,
                format!("{} fields, expected 4 (x_m,y_m,z_m,radius_m)", fields.len()),
            ));
        }
        let mut v = [0.0; 4];
        for k in 0..4 {
            let s = fields[order[k]];
            v[k] = s
                .parse::<f64>()
                .map_err(|_| row_err(row, format!("{} = `{s}` is not a number", cols[k])))?;
            if !v[k].is_finite() {
                return Err(row_err(row, format!("{} = {s} must be finite", cols[k])));
            }
        }
        if v[3] <= 0.0 {
            return Err(row_err(row, format!("radius_m = {} must be > 0", v[3])));
        }
        pk.pos.push([v[0], v[1], v[2]]);
        pk.radius.push(v[3]);
    }
    if pk.pos.is_empty() {
        return Err(DemError::EmptyPacking {
            origin: name.to_string(),
        });
    }
    Ok(pk)
}

/// Read a packing CSV file; see [`parse_csv`].
pub fn load_csv(path: &Path) -> Result<Packing, DemError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DemError::PackingIo {
        file: name.clone(),
        source,
    })?;
    parse_csv(&text, &name)
}

/// Parse a group file `id,group` (header optional; Yade's `*_groups.csv`) for `n` particles:
/// every id in 0..n exactly once. Rows are 1-based line numbers in messages.
pub fn parse_groups_csv(text: &str, name: &str, n: usize) -> Result<Vec<u16>, DemError> {
    let row_err = |row: usize, message: String| DemError::PackingRow {
        file: name.to_string(),
        row,
        message,
    };
    let mut group = vec![u16::MAX; n];
    for (ln, line) in text.lines().enumerate() {
        let row = ln + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || (ln == 0 && line.starts_with("id")) {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 2 {
            return Err(row_err(
                row,
                format!("{} fields, expected 2 (id,group)", f.len()),
            ));
        }
        let id: usize = f[0]
            .parse()
            .map_err(|_| row_err(row, format!("id = `{}` is not an index", f[0])))?;
        let g: u16 = f[1]
            .parse()
            .map_err(|_| row_err(row, format!("group = `{}` is not a group index", f[1])))?;
        if id >= n {
            return Err(row_err(
                row,
                format!("id = {id} must be < {n} (the number of particles)"),
            ));
        }
        if group[id] != u16::MAX {
            return Err(row_err(row, format!("id = {id} appears twice")));
        }
        group[id] = g;
    }
    if let Some(k) = group.iter().position(|g| *g == u16::MAX) {
        return Err(DemError::invalid(
            format!("{name}: group of particle {k}"),
            "missing",
            "must be given",
        ));
    }
    Ok(group)
}

/// The packing as CSV text `x_m,y_m,z_m,radius_m`, every value in Rust's shortest round-trip
/// form (reading it back gives the same bits).
pub fn to_csv(p: &Packing) -> String {
    let mut s = String::with_capacity(80 * p.radius.len() + 32);
    s.push_str("x_m,y_m,z_m,radius_m\n");
    for (c, r) in p.pos.iter().zip(&p.radius) {
        s.push_str(&format!("{},{},{},{}\n", c[0], c[1], c[2], r));
    }
    s
}

/// Settings of the packing generator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    /// Box edge lengths (x, y, z), the box spans [0, L] on each axis [m].
    pub box_m: [f64; 3],
    /// Mean radius [m].
    pub mean_radius_m: f64,
    /// Relative half-width of the uniform radius distribution, e.g. 0.3 for ±30 % [-].
    #[serde(default = "default_spread")]
    pub radius_spread: f64,
    /// Target porosity [-]; the number of spheres is chosen to reach it. Default 0.40.
    #[serde(default = "default_porosity")]
    pub porosity: f64,
    /// Seed of the random stream [-].
    #[serde(default)]
    pub seed: u64,
}

fn default_spread() -> f64 {
    0.3
}
fn default_porosity() -> f64 {
    0.40
}

/// What the generator reached.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GenerateReport {
    /// Spheres [-].
    pub n_spheres: usize,
    /// Porosity within the box [-].
    pub porosity: f64,
    /// Largest remaining overlap relative to the smaller radius [-].
    pub max_overlap_rel: f64,
    /// Mean overlap of the overlapping pairs relative to the smaller radius [-].
    pub mean_overlap_rel: f64,
    /// Mean number of touching neighbours per sphere (pairs with D ≤ 1.001·(Ri + Rj)) [-].
    pub contacts_per_sphere: f64,
}

impl GenerateSpec {
    /// Check every field.
    pub fn validate(&self) -> Result<(), DemError> {
        for (k, l) in self.box_m.iter().enumerate() {
            positive(&format!("packing.generate.box_m[{k}]"), *l)?;
        }
        positive("packing.generate.mean_radius_m", self.mean_radius_m)?;
        if !(self.radius_spread.is_finite() && (0.0..1.0).contains(&self.radius_spread)) {
            return Err(DemError::invalid(
                "packing.generate.radius_spread",
                self.radius_spread,
                "must be in [0, 1)",
            ));
        }
        if !(self.porosity.is_finite() && (0.3..0.9).contains(&self.porosity)) {
            return Err(DemError::invalid(
                "packing.generate.porosity",
                self.porosity,
                "must be in [0.3, 0.9) (random packings of spheres do not go much denser)",
            ));
        }
        let min_edge = self.box_m.iter().copied().fold(f64::INFINITY, f64::min);
        if min_edge < 4.0 * self.mean_radius_m * (1.0 + self.radius_spread) {
            return Err(DemError::invalid(
                "packing.generate.box_m",
                format!("{:?}", self.box_m),
                "must be at least 2 sphere diameters on every side",
            ));
        }
        Ok(())
    }
}

/// Generate a dense random packing: radii drawn uniformly in mean·(1 ± spread) until the solid
/// volume reaches (1 − porosity)·V_box, centres drawn uniformly in the box, then grown from
/// half size to full size while overlaps are relaxed (Jacobi iterations, each sphere moved by
/// half of each overlap, kept inside the box). Deterministic for a seed, whatever the threads.
pub fn generate(spec: &GenerateSpec) -> Result<(Packing, GenerateReport), DemError> {
    spec.validate()?;
    let mut rng = crate::rng::stream(spec.seed, 0xD3A1);
    let v_box = spec.box_m[0] * spec.box_m[1] * spec.box_m[2];
    let target = (1.0 - spec.porosity) * v_box;
    let (lo_r, hi_r) = (
        spec.mean_radius_m * (1.0 - spec.radius_spread),
        spec.mean_radius_m * (1.0 + spec.radius_spread),
    );
    let mut radius = Vec::new();
    let mut vol = 0.0;
    while vol < target {
        let r: f64 = if hi_r > lo_r {
            rng.random_range(lo_r..hi_r)
        } else {
            lo_r
        };
        vol += 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        radius.push(r);
        if radius.len() > 50_000_000 {
            return Err(DemError::Generation(
                "more than 5·10⁷ spheres: box too large for the radius".into(),
            ));
        }
    }
    let n = radius.len();
    let mut pos: Vec<V3> = (0..n)
        .map(|k| {
            let r = radius[k];
            [0, 1, 2].map(|a| rng.random_range(r..(spec.box_m[a] - r).max(r + 1e-12)))
        })
        .collect();
    let stages = 40usize;
    let mut cur_r = radius.clone();
    for s in 0..=stages {
        let f = 0.5 + 0.5 * (s as f64 / stages as f64);
        cur_r.iter_mut().zip(&radius).for_each(|(c, r)| *c = r * f);
        let iters = if s == stages { 3000 } else { 60 };
        for _ in 0..iters {
            let moved = relax(&mut pos, &cur_r, spec.box_m);
            if moved < 1e-5 * spec.mean_radius_m {
                break;
            }
        }
    }
    let (max_ov, mean_ov, contacts) = overlap_stats(&pos, &radius);
    let pk = Packing { pos, radius };
    let rep = GenerateReport {
        n_spheres: n,
        porosity: 1.0 - pk.solid_volume() / v_box,
        max_overlap_rel: max_ov,
        mean_overlap_rel: mean_ov,
        contacts_per_sphere: contacts,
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

fn overlap_stats(pos: &[V3], radius: &[f64]) -> (f64, f64, f64) {
    let pairs = super::grid::pairs_within(pos, radius, 1.001, 0.0);
    let mut max_ov: f64 = 0.0;
    let mut sum = 0.0;
    let mut n_ov = 0usize;
    for &(i, j) in &pairs {
        let (i, j) = (i as usize, j as usize);
        let ov = radius[i] + radius[j] - norm2(sub(pos[j], pos[i])).sqrt();
        if ov > 0.0 {
            let rel = ov / radius[i].min(radius[j]);
            max_ov = max_ov.max(rel);
            sum += rel;
            n_ov += 1;
        }
    }
    (
        max_ov,
        if n_ov > 0 { sum / n_ov as f64 } else { 0.0 },
        2.0 * pairs.len() as f64 / pos.len() as f64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_with_and_without_header() {
        let a = parse_csv("x,y,z,r\n0,0,0,0.1\n0.2,0,0,0.1\n", "a.csv").unwrap();
        let b = parse_csv("0,0,0,0.1\n0.2,0,0,0.1\n", "b.csv").unwrap();
        assert_eq!(a, b);
        let c = parse_csv("radius_m,x_m,y_m,z_m\n0.1,0,0,0\n0.1,0.2,0,0\n", "c.csv").unwrap();
        assert_eq!(a, c);
    }

    #[test]
    fn csv_errors_name_file_row_and_value() {
        let e = parse_csv(
            "x_m,y_m,z_m,radius_m\n0,0,0,0.1\n1,1,1,-0.002\n",
            "packing.csv",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "packing.csv row 3: radius_m = -0.002 must be > 0"
        );
        let e = parse_csv("0,0,0,0.1\n1,abc,1,0.1\n", "p.csv").unwrap_err();
        assert_eq!(e.to_string(), "p.csv row 2: y_m = `abc` is not a number");
        let e = parse_csv("x,y,z,r\n", "empty.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "packing empty.csv is empty: it holds no sphere"
        );
        let e = parse_csv("0,0,0\n", "short.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "short.csv row 1: 3 fields, expected 4 (x_m,y_m,z_m,radius_m)"
        );
    }

    #[test]
    fn csv_round_trip_is_exact() {
        let p = Packing {
            pos: vec![[0.1, -2.0 / 3.0, 1e-7], [std::f64::consts::PI, 0.0, -5.5]],
            radius: vec![0.123456789012345678, 1.0 / 3.0],
        };
        assert_eq!(parse_csv(&to_csv(&p), "rt.csv").unwrap(), p);
    }

    #[test]
    fn group_files_are_checked() {
        assert_eq!(
            parse_groups_csv("id,group\n0,1\n1,0\n", "g.csv", 2).unwrap(),
            vec![1, 0]
        );
        let e = parse_groups_csv("id,group\n0,1\n0,2\n", "g.csv", 2)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "g.csv row 3: id = 0 appears twice");
        let e = parse_groups_csv("0,1\n", "g.csv", 2)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "g.csv: group of particle 1 = missing must be given");
    }

    #[test]
    fn generator_is_dense_seeded_and_inside_the_box() {
        let spec = GenerateSpec {
            box_m: [0.02, 0.02, 0.04],
            mean_radius_m: 0.002,
            radius_spread: 0.3,
            porosity: 0.45,
            seed: 3,
        };
        let (a, rep) = generate(&spec).unwrap();
        let (b, _) = generate(&spec).unwrap();
        assert_eq!(a, b);
        assert!((rep.porosity - 0.45).abs() < 0.01, "{rep:?}");
        assert!(rep.max_overlap_rel < 0.05, "{rep:?}");
        assert!(rep.contacts_per_sphere > 3.0, "{rep:?}");
        for (p, r) in a.pos.iter().zip(&a.radius) {
            for (c, l) in p.iter().zip(spec.box_m) {
                assert!(c - r >= -1e-12 && c + r <= l + 1e-12);
            }
        }
    }
}
