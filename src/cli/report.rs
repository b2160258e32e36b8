//! `riedel report`: the main job. Refits the shipped datasets with the bootstrap and writes the
//! report set under `reports/` (and the fits under `fits/`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;

use super::Global;
use super::data::{default_datasets, load_all};
use super::fit::{fit_with_bootstrap, print_summary, with_threads, write_fit};
use super::invert::{load_catalogue, summary_table, write_invert_outputs};
use super::sweep::{copy_topviews, plan, sweep, write_tables};
use crate::dataset::{EchelonSet, Mode, records_to_csv};
use crate::fit::{BootstrapOptions, FitOptions, FitResult};
use crate::inversion::{BandOptions, LawSource, invert_each};
use crate::io::{OutputSet, write_string_atomic};
use crate::report::fig7::DEFAULT_POISSON;
use crate::report::tables::{NamedFit, fit_parameters_csv, fit_summary_csv};

/// Arguments of `riedel report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Project root holding `datasets/` (outputs go to ROOT/fits and ROOT/reports).
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// Bootstrap replicates of each fit.
    #[arg(long, default_value_t = 2000)]
    pub bootstrap: usize,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Monte-Carlo samples per system of the thickness inversion.
    #[arg(long, default_value_t = BandOptions::default().n_samples)]
    pub samples: usize,
    /// Folder of the shear-box configs the report runs (quick resolution), relative to ROOT.
    #[arg(long, default_value = "sims/quick")]
    pub dem_configs: PathBuf,
    /// Skip the shear-box runs (the refit then uses the dataset files only).
    #[arg(long)]
    pub no_dem: bool,
}

/// Run the report's shear-box configs (every `*.toml` of `dir`, in name order) into
/// ROOT/sims/out/quick; write their comparison with Table 2, Figure 7 and top views into
/// `reports/dem_quick/`; return the points of the stable measurements, marked as quick.
fn quick_dem(a: &ReportArgs, reports: &Path, g: Global) -> Result<EchelonSet> {
    let dir = a.root.join(&a.dem_configs);
    let mut configs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| anyhow::anyhow!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    configs.sort();
    let out_root = a.root.join("sims/out/quick");
    // Always simulated again (force): the report shows what this build of the engine gives.
    let runs = plan(&configs, None, &out_root)?;
    let checkpoints = super::sim::checkpoint::Policy {
        resume: super::sim::checkpoint::Resume::IfPresent,
        ..Default::default()
    };
    let swept = with_threads(a.threads, || {
        sweep(&runs, false, true, &checkpoints, None, &g)
    })??;
    let quick = reports.join("dem_quick");
    let table2 = crate::dataset::table2();
    let runs: Vec<_> = swept.iter().map(|s| s.run.clone()).collect();
    write_tables(&runs, &table2, DEFAULT_POISSON, &quick)?;
    copy_topviews(&swept, &quick)?;
    let mut set = EchelonSet::default();
    for s in &swept {
        match &s.record {
            Ok(r) => {
                let mut r = r.clone();
                r.id = format!("quick:{}", r.id);
                r.source = "riedel_dem_quick".into();
                set.records.push(r);
            }
            Err(why) => g.info(format!("{}: quick point not used: {why}", s.run.id)),
        }
    }
    set.origins
        .push(format!("{} (quick shear-box runs)", dir.display()));
    Ok(set)
}

/// A one-line, plain-words verdict on a fit at the edge (the arctan turned into a step).
pub fn edge_warning(name: &str, f: &FitResult) -> Option<String> {
    f.at_edge.then(|| {
        format!(
            "fit `{name}` is AT THE EDGE: b = {:.3e}, c = {:.3e}, the arctan of Equation 8 has become a step \
             (S/T ≈ {:.2} below ω ≈ {:.1}° and ≈ {:.2} above), so it does not describe how S/T varies with ω; \
             thicknesses inverted with it hardly depend on ω (read the band, not the interval)",
            f.params.b,
            f.params.c,
            f.params.d - f.params.a.abs() * std::f64::consts::FRAC_PI_2,
            (f.params.c / f.params.b).to_degrees(),
            f.params.d + f.params.a.abs() * std::f64::consts::FRAC_PI_2,
        )
    })
}

/// The points of this DEM's realization ensemble (source `riedel_dem`) that carry an sd on both
/// ω and S/T: the set a weighted fit can use.
fn dem_points_with_sd(set: &EchelonSet) -> EchelonSet {
    let mut out = EchelonSet::default();
    out.records = set
        .records
        .iter()
        .filter(|r| r.source == super::sim::shear_box::DEM_SOURCE)
        .filter(|r| r.omega_sd.is_some_and(|v| v > 0.0) && r.s_over_t_sd.is_some_and(|v| v > 0.0))
        .cloned()
        .collect();
    out.origins = vec![format!(
        "{} (riedel DEM ensemble points with an sd)",
        super::data::GENERATED
    )];
    out
}

/// Run `riedel report`: its files under `reports/` and `fits/` appear together at the end, or
/// not at all (the quick runs under `sims/out/quick/` are runs of their own).
pub fn run(a: ReportArgs, g: Global) -> Result<()> {
    let (reports, fits) = (a.root.join("reports"), a.root.join("fits"));
    let set = OutputSet::begin("report", &[&reports, &fits])?;
    let extra = serde_json::json!({ "samples": a.samples, "seed": a.seed });
    run_in(a, g)?;
    set.commit(extra)?;
    Ok(())
}

fn run_in(mut a: ReportArgs, g: Global) -> Result<()> {
    a.threads = super::clamp_threads(a.threads)?; // warn once, not at every pool
    let fits_dir = a.root.join("fits");
    let reports = a.root.join("reports");
    // The refit uses the dataset files: the paper's Table 2, this DEM's ensemble (one point per
    // configuration, a mean over realizations: datasets/dem_generated.csv) and any digitised
    // laboratory points. The report's quick shear-box runs check the pipeline only: at 6
    // diameters across T their points are not what the study supports, so none enters a fit.
    let set = load_all(&default_datasets(&a.root)?)?;
    let dem_dir = a.root.join(&a.dem_configs);
    if a.no_dem {
        g.info("--no-dem: no shear-box runs");
    } else if !dem_dir.is_dir() {
        g.info(format!("no shear-box configs in {}", dem_dir.display()));
    } else {
        let quick = quick_dem(&a, &reports, g)?;
        g.info(format!(
            "{} stable quick shear-box point(s): a pipeline check (reports/dem_quick/), not fitted",
            quick.len()
        ));
    }
    g.info(format!(
        "{} points from {}",
        set.len(),
        set.origins.join(", ")
    ));
    let boot = BootstrapOptions {
        replicates: a.bootstrap,
        seed: a.seed,
        ..Default::default()
    };

    // 1. The default refit: all four parameters free, from the published constants.
    let all_free = FitOptions::default();
    let main = with_threads(a.threads, || fit_with_bootstrap(&set, &all_free, &boot, g))??;
    if !g.quiet {
        print_summary(&main, g);
    }
    let edge_title = match (main.at_edge, main.converged) {
        (true, _) => " — AT THE EDGE (a step)",
        (false, false) => " — NOT CONVERGED",
        _ => "",
    };
    write_fit(
        &main,
        &set,
        &fits_dir.join("default.json"),
        &reports,
        &format!("Equation 8 refit, all parameters free{edge_title}"),
    )?;

    // 2. A constrained variant: d fixed at the published π/2 (one fewer degree of freedom).
    let d_fixed = FitOptions {
        free: [true, true, true, false],
        ..Default::default()
    };
    let fixed = with_threads(a.threads, || fit_with_bootstrap(&set, &d_fixed, &boot, g))??;
    let text = serde_json::to_string_pretty(&fixed)?;
    write_string_atomic(&fits_dir.join("d_fixed.json"), &text)?;

    // 3. The paper's own DEM points alone (Table 2), the reference the others are read against.
    let table2 = crate::dataset::table2();
    let base = with_threads(a.threads, || {
        fit_with_bootstrap(&table2, &all_free, &boot, g)
    })??;

    // 4. This DEM's ensemble alone, weighted by the sd between realizations (when it holds
    //    enough points with an sd for four parameters).
    let dem = dem_points_with_sd(&set);
    let weighted = if dem.len() >= 6 {
        let o = FitOptions {
            weighted: true,
            ..Default::default()
        };
        Some(with_threads(a.threads, || {
            fit_with_bootstrap(&dem, &o, &boot, g)
        })??)
    } else {
        g.info(format!(
            "{} DEM ensemble point(s) with an sd: too few for a weighted fit of four parameters (6 needed)",
            dem.len()
        ));
        None
    };
    if let Some(w) = &weighted {
        write_string_atomic(
            &fits_dir.join("dem_weighted.json"),
            &serde_json::to_string_pretty(w)?,
        )?;
    }
    let mut fits = vec![
        NamedFit {
            name: "all_free",
            fit: &main,
        },
        NamedFit {
            name: "d_fixed",
            fit: &fixed,
        },
        NamedFit {
            name: "table2_only",
            fit: &base,
        },
    ];
    if let Some(w) = &weighted {
        fits.push(NamedFit {
            name: "dem_ensemble_weighted",
            fit: w,
        });
    }
    let edges: Vec<String> = fits
        .iter()
        .filter_map(|f| edge_warning(f.name, f.fit))
        .collect();
    for e in &edges {
        eprintln!("warning: {e}");
    }
    write_string_atomic(
        &reports.join("fit_summary.csv"),
        &fit_summary_csv(&fits, &set),
    )?;
    write_string_atomic(
        &reports.join("fit_parameters.csv"),
        &fit_parameters_csv(&fits),
    )?;
    write_string_atomic(
        &reports.join("fit_points.csv"),
        &crate::numbers::tidy_csv_string(&records_to_csv(&set.records)),
    )?;
    let mut text = notes(&set, &main, &fixed);
    if !edges.is_empty() {
        let _ = writeln!(text, "\n## Fits at the edge\n");
        for e in &edges {
            let _ = writeln!(text, "- **{e}**");
        }
    }
    let bp = base.params;
    let _ = writeln!(
        text,
        "\n## The paper's points alone\n\nTable 2 alone ({} points): a = {:.4}, b = {:.4}, c = {:.4}, d = {:.4}, RSS {:.6}, R² {:.3}{}.",
        table2.len(),
        bp.a,
        bp.b,
        bp.c,
        bp.d,
        base.rss,
        base.r2,
        if base.at_edge { " (at the edge)" } else { "" }
    );
    match &weighted {
        Some(w) => {
            let p = w.params;
            let _ = writeln!(
                text,
                "\n## This DEM's ensemble alone, weighted\n\n{} configuration means (weights 1/(sd(S/T)² + (f′(ω)·sd(ω))²), sd between realizations): \
                 a = {:.4}, b = {:.4}, c = {:.4}, d = {:.4}, RSS {:.6} (weighted), R² {:.3}{}.",
                dem.len(),
                p.a,
                p.b,
                p.c,
                p.d,
                w.rss,
                w.r2,
                if w.at_edge { " (at the edge)" } else { "" }
            );
        }
        None => {
            let _ = writeln!(
                text,
                "\n## This DEM's ensemble alone, weighted\n\nNot fitted: {} point(s) with an sd, 6 needed.",
                dem.len()
            );
        }
    }
    let _ = writeln!(
        text,
        "\nThe report's quick shear-box runs (`{}`, 6 diameters across T) check the pipeline; their points are in \
         `dem_quick/` and enter no fit.",
        a.dem_configs.display()
    );
    write_string_atomic(&reports.join("notes.md"), &text)?;
    g.info(format!("wrote {}", list_outputs(&reports, &fits_dir)));

    // 3. Thickness inversion of the catalogue: with the published law (reproduces the paper's
    //    numbers) into reports/, and with the refit and its bootstrap ensemble into reports/refit/.
    let opt_file = |rel: &str| Some(a.root.join(rel)).filter(|p| p.exists());
    let catalogue = load_catalogue(
        opt_file("datasets/catalogue.csv").as_deref(),
        opt_file("datasets/independent_estimates.csv").as_deref(),
    )?;
    let band = BandOptions::new(a.samples, a.seed)?;
    for (law, dir) in [
        (LawSource::Published, reports.clone()),
        (
            LawSource::from_fit(&main, "fits/default.json")?,
            reports.join("refit"),
        ),
    ] {
        // The published law must invert every system; a refit may not (Equation 8 refitted to
        // points it does not describe can go negative at small ω): those systems are listed in
        // refit/not_inverted.csv and the others are inverted.
        let each = with_threads(a.threads, || invert_each(&catalogue, &law, &band))?;
        let mut results = Vec::new();
        let mut failed = String::from("system_id,reason\n");
        for (sys, r) in catalogue.systems.iter().zip(each) {
            match r {
                Ok(x) => results.push(x),
                Err(e) if !matches!(law, LawSource::Published) => {
                    g.info(format!("refit: {e}"));
                    let reason = e.to_string().replace('"', "'");
                    let _ = writeln!(failed, "{},\"{reason}\"", sys.id);
                }
                Err(e) => return Err(e.into()),
            }
        }
        if !matches!(law, LawSource::Published) {
            write_string_atomic(&dir.join("not_inverted.csv"), &failed)?;
        }
        let paths = write_invert_outputs(&results, &dir)?;
        if !g.quiet {
            println!(
                "thickness with law `{}`:\n{}",
                law.label(),
                summary_table(&results)
            );
        }
        g.info(format!(
            "wrote {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(())
}

fn list_outputs(reports: &Path, fits: &Path) -> String {
    [
        "fig8_fit.svg",
        "fit_summary.csv",
        "fit_parameters.csv",
        "fit_points.csv",
        "notes.md",
    ]
    .iter()
    .map(|f| reports.join(f).display().to_string())
    .chain(
        ["default.json", "default_bootstrap.csv", "d_fixed.json"]
            .iter()
            .map(|f| fits.join(f).display().to_string()),
    )
    .collect::<Vec<_>>()
    .join(", ")
}

/// The report's notes: what the fits say, and where the paper contradicts itself.
pub fn notes(set: &EchelonSet, main: &FitResult, fixed: &FitResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# riedel report: notes\n");
    let _ = writeln!(
        s,
        "Data: {} points from {}.\n",
        set.len(),
        set.origins.join(", ")
    );
    for (name, f) in [("all parameters free", main), ("d fixed at π/2", fixed)] {
        let p = f.params;
        let _ = writeln!(
            s,
            "## Fit, {name}\n\na = {:.4}, b = {:.4}, c = {:.4}, d = {:.4}; RSS {:.6}, RMSE {:.4}, R² {:.3}, {} in {} iterations.",
            p.a,
            p.b,
            p.c,
            p.d,
            f.rss,
            f.rmse,
            f.r2,
            if f.converged {
                "converged"
            } else {
                "not converged"
            },
            f.iterations
        );
        if let Some(b) = &f.bootstrap {
            let c = b.ci95.to_array();
            let _ = writeln!(
                s,
                "Bootstrap ({:?}, {} replicates, seed {}): {} failed, {} at the edge. 95 % CIs: a [{:.4}, {:.4}], b [{:.4}, {:.4e}], c [{:.4}, {:.4e}], d [{:.4}, {:.4}].",
                b.method,
                b.replicates,
                b.seed,
                b.failed,
                b.at_edge,
                c[0][0],
                c[0][1],
                c[1][0],
                c[1][1],
                c[2][0],
                c[2][1],
                c[3][0],
                c[3][1]
            );
        }
        for w in &f.warnings {
            let _ = writeln!(s, "\n- warning: {w}");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Where the paper contradicts itself\n");
    // The paper's own transtension rows (Table 2) against its text; this DEM's rows apart.
    let dem = super::sim::shear_box::DEM_SOURCE;
    let trend = |from_dem: bool| {
        let mut tt: Vec<_> = set
            .records
            .iter()
            .filter(|r| r.mode == Mode::Transtension && (r.source == dem) == from_dem)
            .collect();
        tt.sort_by(|a, b| a.mode_angle.total_cmp(&b.mode_angle));
        let rising = tt.windows(2).all(|w| w[1].omega >= w[0].omega);
        let falling = tt.windows(2).all(|w| w[1].omega <= w[0].omega);
        let row = tt
            .iter()
            .map(|r| {
                format!(
                    "θ_D = {:.0}° → ω = {:.1}°, S/T = {:.2}",
                    r.mode_angle.to_degrees(),
                    r.omega.to_degrees(),
                    r.s_over_t
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let word = if rising {
            "rise"
        } else if falling {
            "fall"
        } else {
            "do not change monotonically"
        };
        (tt.len(), row, word)
    };
    let (n_paper, row, word) = trend(false);
    if n_paper >= 2 {
        let (n_dem, dem_row, dem_word) = trend(true);
        let ours = if n_dem >= 2 {
            format!(
                " This DEM's longer sets ({dem_row}; datasets/dem_generated.csv) {dem_word} with θ_D in ω."
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "- Transtension: the text (Section 2.3.2) says ω and S \"decrease strongly\" as the divergence angle θ_D grows, \
             while Table 2 ({row}) {word} with θ_D in ω. The data are fitted as printed.{ours}"
        );
    }
    let _ = writeln!(
        s,
        "- Table 2 names its thinnest run PSS_0.66T_ref but prints T = 0.67 T_ref; the dataset keeps 0.67 as printed."
    );
    let _ = writeln!(
        s,
        "- Figure 8-b's laboratory points (clay, sand, walnut, gypsum) are not published as values; they are not shipped, \
         so this refit rests on the DEM points (plus any the user digitises into datasets/digitised/)."
    );
    let _ = writeln!(
        s,
        "\n## Thickness\n\n`thickness.csv`, `table3_reproduction.csv` and `thickness_bands.svg` use Equation 8 as published \
         (they reproduce the paper's arithmetic and flag where its printed ranges do not follow from its inputs). \
         `refit/` holds the same tables with the refit and its bootstrap ensemble: the band then carries the law's \
         uncertainty too, and shows how little Table 2 (ω ≥ 24° only) says about small twist angles."
    );
    s
}
