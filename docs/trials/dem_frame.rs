// TRIAL, NOT COMPILED (issue 26.3; README "Dependencies"). Copy to src/report/dem_frame.rs, add
// `pub mod dem_frame;` to src/report/mod.rs and "lazy" to polars' features in Cargo.toml, then
// `cargo test --release --lib dem_frame`.
//! Trial (issue 26.3): the mean over realizations of [`aggregate_realizations`] written as
//! polars lazy expressions over a tidy frame of the runs, to compare with the iterator code.

use polars::prelude::*;

use super::dem::{DemRun, LongerSet};

/// The runs as a tidy frame: one row per run, the columns the aggregation reads.
pub fn runs_frame(runs: &[DemRun]) -> PolarsResult<DataFrame> {
    let f = |g: &dyn Fn(&DemRun) -> Option<f64>| runs.iter().map(g).collect::<Vec<_>>();
    let l = |g: &dyn Fn(&LongerSet) -> Option<f64>| {
        runs.iter()
            .map(|r| r.longer.as_ref().and_then(g))
            .collect::<Vec<_>>()
    };
    DataFrame::new_infer_height(vec![
        Column::new(
            "id".into(),
            runs.iter().map(|r| r.id.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "stable".into(),
            runs.iter().map(|r| r.stable).collect::<Vec<_>>(),
        ),
        Column::new("omega_deg".into(), f(&|r| r.omega_deg)),
        Column::new("omega_sd_deg".into(), f(&|r| r.omega_sd_deg)),
        Column::new("s_over_t".into(), f(&|r| r.s_over_t)),
        Column::new("s_over_t_sd".into(), f(&|r| r.s_over_t_sd)),
        Column::new("n_fractures".into(), f(&|r| Some(r.n_fractures as f64))),
        Column::new("particles".into(), f(&|r| Some(r.particles as f64))),
        Column::new("diameters_across_t".into(), f(&|r| Some(r.diameters_across_t))),
        Column::new("wall_s".into(), f(&|r| Some(r.wall_s))),
        Column::new("l_omega_deg".into(), l(&|x| Some(x.omega_deg))),
        Column::new("l_s_over_t".into(), l(&|x| Some(x.s_over_t))),
        Column::new("l_n_fractures".into(), l(&|x| Some(x.n_fractures as f64))),
        Column::new("l_offset_over_t".into(), l(&|x| Some(x.offset_over_t))),
        Column::new("l_realizations".into(), l(&|x| Some(x.realizations as f64))),
        Column::new("l_intact".into(), l(&|x| x.intact_fraction)),
    ])
}

/// One row per id (first-seen order): the means, sds and counts of
/// [`super::dem::aggregate_realizations`], as expressions.
pub fn aggregate_frame(df: DataFrame) -> PolarsResult<DataFrame> {
    let measured = col("omega_deg")
        .is_not_null()
        .and(col("s_over_t").is_not_null());
    let stable_measured = col("stable").and(measured.clone());
    // the stable runs that measured both, or every run that did when none is stable
    let used = when(stable_measured.clone().any(true).over([col("id")])?)
        .then(stable_measured)
        .otherwise(measured);
    let has_longer = col("l_omega_deg").is_not_null();
    let u = |c: &str| col(c).filter(col("used"));
    let lg = |c: &str| col(c).filter(col("has_longer"));
    // a mean and its sd: the sd between runs when two or more, else the one run's own
    let mean_sd = |c: &str, sd: &str| {
        [
            u(c).mean().alias(c),
            when(u(c).count().gt(lit(1)))
                .then(u(c).std(1))
                .otherwise(u(sd).first())
                .alias(sd),
        ]
    };
    let mut aggs = vec![
        len().alias("n"),
        col("stable").sum().alias("n_stable"),
        u("n_fractures").mean().alias("n_fractures"),
        col("particles").mean(),
        col("diameters_across_t").mean(),
        col("wall_s").sum(),
        has_longer.clone().sum().alias("l_n"),
        lg("l_omega_deg").mean().alias("l_omega_deg"),
        lg("l_omega_deg").std(1).alias("l_omega_sd_deg"),
        lg("l_s_over_t").mean().alias("l_s_over_t"),
        lg("l_s_over_t").std(1).alias("l_s_over_t_sd"),
        lg("l_n_fractures").mean().alias("l_n_fractures"),
        lg("l_offset_over_t").mean().alias("l_offset_over_t"),
        lg("l_realizations").sum().alias("l_realizations"),
        when(lg("l_intact").null_count().eq(lit(0)))
            .then(lg("l_intact").min())
            .otherwise(lit(NULL).cast(DataType::Float64))
            .alias("l_intact"),
    ];
    aggs.extend(mean_sd("omega_deg", "omega_sd_deg"));
    aggs.extend(mean_sd("s_over_t", "s_over_t_sd"));
    df.lazy()
        .with_columns([used.alias("used"), has_longer.alias("has_longer")])
        .group_by_stable([col("id")])
        .agg(aggs)
        .collect()
}

/// [`super::dem::aggregate_realizations`] through [`aggregate_frame`].
pub fn aggregate_realizations(runs: &[DemRun]) -> PolarsResult<Vec<DemRun>> {
    let agg = aggregate_frame(runs_frame(runs)?)?;
    let f = |c: &str| -> PolarsResult<Vec<Option<f64>>> {
        Ok(agg
            .column(c)?
            .cast(&DataType::Float64)?
            .f64()?
            .iter()
            .collect())
    };
    let ids: Vec<String> = agg
        .column("id")?
        .str()?
        .iter()
        .map(|s| s.unwrap_or_default().to_string())
        .collect();
    let [n, n_stable, nf, particles, dpt, wall, w, wsd, st, stsd] = [
        "n",
        "n_stable",
        "n_fractures",
        "particles",
        "diameters_across_t",
        "wall_s",
        "omega_deg",
        "omega_sd_deg",
        "s_over_t",
        "s_over_t_sd",
    ]
    .map(f);
    let [ln, lw, lwsd, lst, lstsd, lnf, loff, lreal, lint] = [
        "l_n",
        "l_omega_deg",
        "l_omega_sd_deg",
        "l_s_over_t",
        "l_s_over_t_sd",
        "l_n_fractures",
        "l_offset_over_t",
        "l_realizations",
        "l_intact",
    ]
    .map(f);
    let (n, n_stable, nf, particles, dpt, wall, w, wsd, st, stsd) =
        (n?, n_stable?, nf?, particles?, dpt?, wall?, w?, wsd?, st?, stsd?);
    let (ln, lw, lwsd, lst, lstsd, lnf, loff, lreal, lint) =
        (ln?, lw?, lwsd?, lst?, lstsd?, lnf?, loff?, lreal?, lint?);
    Ok(ids
        .iter()
        .enumerate()
        .map(|(k, id)| {
            let group: Vec<&DemRun> = runs.iter().filter(|r| &r.id == id).collect();
            let first = group[0];
            if group.len() == 1 {
                return first.clone();
            }
            let count = n[k].unwrap_or(0.0) as usize;
            let stable_n = n_stable[k].unwrap_or(0.0) as usize;
            let longer = match ln[k].unwrap_or(0.0) as usize {
                0 => None,
                1 => group.iter().find_map(|r| r.longer),
                _ => Some(LongerSet {
                    omega_deg: lw[k].unwrap_or(f64::NAN),
                    omega_sd_deg: lwsd[k],
                    s_over_t: lst[k].unwrap_or(f64::NAN),
                    s_over_t_sd: lstsd[k],
                    n_fractures: lnf[k].unwrap_or(0.0).round() as usize,
                    offset_over_t: loff[k].unwrap_or(f64::NAN),
                    realizations: lreal[k].unwrap_or(0.0) as usize,
                    intact_fraction: lint[k],
                }),
            };
            DemRun {
                id: id.clone(),
                seed: None,
                realizations: count,
                stable_realizations: stable_n,
                diameters_across_t: dpt[k].unwrap_or(f64::NAN),
                body: first.body.clone(),
                particles: particles[k].unwrap_or(0.0).round() as usize,
                omega_deg: w[k],
                omega_sd_deg: wsd[k],
                s_over_t: st[k],
                s_over_t_sd: stsd[k],
                n_fractures: nf[k].unwrap_or(0.0).round() as usize,
                stable: stable_n >= 1 && 2 * stable_n >= count,
                wall_s: wall[k].unwrap_or(0.0),
                longer,
                ..first.clone()
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every committed set of run records (`reports/**/dem_standard/run_*.json`) aggregates to
    /// the same rows through polars as through the iterator code.
    #[test]
    fn polars_aggregation_equals_the_iterator_one_on_the_committed_runs() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
        let mut dirs = vec![root];
        let mut runs = Vec::new();
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                if p.is_dir() {
                    dirs.push(p);
                } else if name.starts_with("run_") && name.ends_with(".json") {
                    let v: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
                    let run: DemRun = serde_json::from_value(v["run"].clone()).unwrap();
                    runs.push(run);
                }
            }
        }
        runs.sort_by(|a, b| a.id.cmp(&b.id).then(a.seed.cmp(&b.seed)));
        assert!(runs.len() > 50, "{} run records", runs.len());
        let a = super::super::dem::aggregate_realizations(&runs);
        let b = aggregate_realizations(&runs).unwrap();
        assert_eq!(a.len(), b.len());
        let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
            (None, None) => true,
            _ => false,
        };
        for (x, y) in a.iter().zip(&b) {
            let ok = x.id == y.id
                && x.realizations == y.realizations
                && x.stable_realizations == y.stable_realizations
                && x.stable == y.stable
                && x.particles == y.particles
                && x.n_fractures == y.n_fractures
                && close(x.omega_deg, y.omega_deg)
                && close(x.omega_sd_deg, y.omega_sd_deg)
                && close(x.s_over_t, y.s_over_t)
                && close(x.s_over_t_sd, y.s_over_t_sd)
                && close(Some(x.wall_s), Some(y.wall_s))
                && match (x.longer, y.longer) {
                    (None, None) => true,
                    (Some(p), Some(q)) => {
                        close(Some(p.omega_deg), Some(q.omega_deg))
                            && close(p.omega_sd_deg, q.omega_sd_deg)
                            && close(Some(p.s_over_t), Some(q.s_over_t))
                            && close(p.s_over_t_sd, q.s_over_t_sd)
                            && p.n_fractures == q.n_fractures
                            && p.realizations == q.realizations
                            && close(p.intact_fraction, q.intact_fraction)
                    }
                    _ => false,
                };
            assert!(ok, "{}:\n iterator {x:?}\n polars   {y:?}", x.id);
        }
    }
}
