//! CSV tables of the fit: the bootstrap replicates and the fit summary against the paper.

use crate::dataset::EchelonSet;
use crate::fit::{Bootstrap, FitResult};
use crate::law::{ArctanLaw, PARAM_NAMES};

fn num(v: f64) -> String {
    crate::numbers::cell(v)
}

/// One row per bootstrap replicate: `replicate,a,b,c,d,rss,converged,at_edge,iterations`.
pub fn bootstrap_csv(b: &Bootstrap) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "replicate",
        "a",
        "b",
        "c",
        "d",
        "rss",
        "converged",
        "at_edge",
        "iterations",
    ])
    .expect("in-memory");
    for r in &b.samples {
        let p = r.params.to_array();
        w.write_record([
            r.index.to_string(),
            num(p[0]),
            num(p[1]),
            num(p[2]),
            num(p[3]),
            r.rss.map(num).unwrap_or_default(),
            r.converged.to_string(),
            r.at_edge.to_string(),
            r.iterations.to_string(),
        ])
        .expect("in-memory");
    }
    String::from_utf8(w.into_inner().expect("flush")).expect("utf-8")
}

/// A named fit for the summary table.
pub struct NamedFit<'a> {
    /// Label of the fit (e.g. `all_free`).
    pub name: &'a str,
    /// The fit.
    pub fit: &'a FitResult,
}

/// Residual sum of squares [1] and RMSE [1] of a law on a dataset (unweighted).
pub fn rss_of(law: &ArctanLaw, set: &EchelonSet) -> (f64, f64) {
    let rss: f64 = set
        .records
        .iter()
        .map(|r| (law.eval(r.omega) - r.s_over_t).powi(2))
        .sum();
    (rss, (rss / set.len().max(1) as f64).sqrt())
}

/// The fit summary, one row per fit (tidy: fit-level facts only), with a `published` row whose
/// RSS is that of the paper's constants on the same data. The parameters are in
/// [`fit_parameters_csv`].
pub fn fit_summary_csv(fits: &[NamedFit], set: &EchelonSet) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "fit",
        "n_points",
        "rss",
        "rmse",
        "r2",
        "converged",
        "iterations",
        "replicates",
        "failed",
        "at_edge",
    ])
    .expect("in-memory");
    let (prss, prmse) = rss_of(&ArctanLaw::PUBLISHED, set);
    w.write_record([
        "published".to_string(),
        set.len().to_string(),
        num(prss),
        num(prmse),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
    ])
    .expect("in-memory");
    for nf in fits {
        let f = nf.fit;
        let (reps, failed, edge) = match &f.bootstrap {
            Some(b) => (
                b.replicates.to_string(),
                b.failed.to_string(),
                b.at_edge.to_string(),
            ),
            None => Default::default(),
        };
        w.write_record([
            nf.name.to_string(),
            f.n_points.to_string(),
            num(f.rss),
            num(f.rmse),
            num(f.r2),
            f.converged.to_string(),
            f.iterations.to_string(),
            reps,
            failed,
            edge,
        ])
        .expect("in-memory");
    }
    String::from_utf8(w.into_inner().expect("flush")).expect("utf-8")
}

/// The parameters of each fit, one row per (fit, parameter), the published constant beside
/// each estimate; a `published` fit holds the constants themselves.
pub fn fit_parameters_csv(fits: &[NamedFit]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "fit",
        "parameter",
        "published",
        "estimate",
        "stderr",
        "ci95_lo",
        "ci95_hi",
        "free",
    ])
    .expect("in-memory");
    let publ = ArctanLaw::PUBLISHED.to_array();
    for (k, name) in PARAM_NAMES.iter().enumerate() {
        w.write_record([
            "published".to_string(),
            name.to_string(),
            num(publ[k]),
            num(publ[k]),
            String::new(),
            String::new(),
            String::new(),
            "false".into(),
        ])
        .expect("in-memory");
    }
    for nf in fits {
        let f = nf.fit;
        let est = f.params.to_array();
        let se = f.stderr.to_array();
        let free = f.free.to_array();
        for k in 0..4 {
            let (lo, hi) = match &f.bootstrap {
                Some(b) => {
                    let c = b.ci95.to_array()[k];
                    (num(c[0]), num(c[1]))
                }
                None => Default::default(),
            };
            w.write_record([
                nf.name.to_string(),
                PARAM_NAMES[k].to_string(),
                num(publ[k]),
                num(est[k]),
                se[k].map(num).unwrap_or_default(),
                lo,
                hi,
                free[k].to_string(),
            ])
            .expect("in-memory");
        }
    }
    String::from_utf8(w.into_inner().expect("flush")).expect("utf-8")
}
