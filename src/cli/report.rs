//! `riedel report`: the main job. Refits the shipped datasets with the bootstrap and writes the
//! report set under `reports/` (and the fits under `fits/`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use super::catalogue::{
    load_catalogue, summary_table, write_invert_outputs, write_outcome_outputs,
};
use super::data::{default_datasets, load_all};
use super::fitting::{fit_figure, fit_with_bootstrap, print_summary, select_form, write_fit};
use super::{Global, with_threads};
use crate::dataset::{EchelonSet, Mode, records_to_csv};
use crate::fit::select::Selection;
use crate::fit::{BootstrapOptions, FitOptions, FitResult};
use crate::inversion::{
    BandOptions, LawSource, Outcome, SystemResult, invert_each, invert_within_data,
};
use crate::io::{OutputSet, write_string_atomic};
use crate::law::PARAM_NAMES;
use crate::report::fig7::DEFAULT_POISSON;
use crate::report::fig8::fig8_svg;
use crate::report::tables::{NamedFit, fit_forms_csv, fit_parameters_csv, fit_summary_csv};
use crate::sim::sweep::tables::{copy_topviews, write_tables};
use crate::sim::sweep::{SweepRequest, plan, sweep};

/// Arguments of `riedel report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Project root holding `datasets/` and `sims/quick/`; it must exist.
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// Folder of the tables and figures [default: ROOT/reports].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Folder of the fit files [default: ROOT/fits].
    #[arg(long, value_name = "DIR")]
    pub fits: Option<PathBuf>,
    /// Dataset files of the refit (as `riedel fit --data`), repeatable [default: table2 and
    /// ROOT/datasets/laboratory.csv if present].
    #[arg(long = "data", value_name = "FILE")]
    pub data: Vec<PathBuf>,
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
    let checkpoints = crate::sim::checkpoint::Policy {
        resume: crate::sim::checkpoint::Resume::IfPresent,
        ..Default::default()
    };
    let cache = a.root.join(crate::sim::CACHE_DIR);
    let swept = with_threads(a.threads, || {
        sweep(&SweepRequest {
            runs: &runs,
            measure_only: false,
            force: true,
            policy: &checkpoints,
            stored: None,
            cache: Some(&cache),
            log: &g,
        })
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

/// The points of this DEM's realization ensemble (source `riedel_dem`) that carry an sd on both
/// ω and S/T: the set a weighted fit can use.
fn dem_points_with_sd(set: &EchelonSet) -> EchelonSet {
    let mut out = EchelonSet::default();
    out.records = set
        .records
        .iter()
        .filter(|r| r.source == crate::sim::shear_box::DEM_SOURCE)
        .filter(|r| r.omega_sd.is_some_and(|v| v > 0.0) && r.s_over_t_sd.is_some_and(|v| v > 0.0))
        .cloned()
        .collect();
    out.origins = vec![format!(
        "{} (riedel DEM ensemble points with an sd: {} points)",
        super::data::GENERATED,
        out.records.len()
    )];
    out
}

/// Where the report writes.
struct Paths {
    reports: PathBuf,
    fits: PathBuf,
}

impl Paths {
    fn of(a: &ReportArgs) -> Self {
        Paths {
            reports: a.out.clone().unwrap_or_else(|| a.root.join("reports")),
            fits: a.fits.clone().unwrap_or_else(|| a.root.join("fits")),
        }
    }
}

/// Run `riedel report`: its files under `reports/` and `fits/` appear together at the end, or
/// not at all (the quick runs under `sims/out/quick/` are runs of their own).
pub fn run(a: ReportArgs, g: Global) -> Result<()> {
    if !a.root.is_dir() {
        anyhow::bail!(
            "--root {}: no such folder (the project root holding datasets/ and sims/quick/)",
            a.root.display()
        );
    }
    let p = Paths::of(&a);
    let set = OutputSet::begin("report", &[&p.reports, &p.fits])?;
    let extra = serde_json::json!({ "samples": a.samples, "seed": a.seed });
    run_in(a, &p, g)?;
    set.commit(extra)?;
    Ok(())
}

/// The fits of a report: the refit the tables and the curve are drawn from (when a form
/// passes the rule), and the fits shown beside it for information.
struct Fits {
    /// The form selection on the refit's data.
    selection: Selection,
    /// Its chosen fit.
    selected: Option<FitResult>,
    /// All four parameters free on the same data (information: what the old default gave).
    all_free: Option<FitResult>,
    /// The same data plus this DEM's ensemble points, form chosen the same way (information:
    /// the DEM's points do not join the refit, docs/results.md).
    with_dem: Option<(EchelonSet, Selection)>,
    /// This DEM's ensemble alone, weighted, all free (information).
    dem_weighted: Option<(EchelonSet, FitResult)>,
}

fn refit(set: &EchelonSet, a: &ReportArgs, boot: &BootstrapOptions, g: Global) -> Result<Fits> {
    let base = FitOptions::default();
    let selection = with_threads(a.threads, || select_form(set, &base, boot, g))?;
    let selected = selection.chosen_fit();
    let all_free = with_threads(a.threads, || fit_with_bootstrap(set, &base, boot, g))?
        .map_err(|e| g.info(format!("all-free fit: {e:#}")))
        .ok();
    let generated = a.root.join(super::data::GENERATED);
    let (with_dem, dem_weighted) = if generated.exists() {
        let mut dem = load_all(std::slice::from_ref(&generated))?;
        // named as in the project (datasets/…), whatever --root: the outputs do not depend on it
        let shown = generated.display().to_string();
        for o in &mut dem.origins {
            *o = o.replacen(&shown, super::data::GENERATED, 1);
        }
        let mut both = set.clone();
        both.extend(dem.clone());
        let sel = with_threads(a.threads, || select_form(&both, &base, boot, g))?;
        let only = dem_points_with_sd(&dem);
        let weighted = if only.len() >= 6 {
            let o = FitOptions {
                weighted: true,
                ..Default::default()
            };
            with_threads(a.threads, || fit_with_bootstrap(&only, &o, boot, g))?
                .ok()
                .map(|f| (only, f))
        } else {
            None
        };
        (Some((both, sel)), weighted)
    } else {
        (None, None)
    };
    Ok(Fits {
        selection,
        selected,
        all_free,
        with_dem,
        dem_weighted,
    })
}

/// The report's console line on what the refit rests on, and one line per fit not used.
fn say_fits(f: &Fits, set: &EchelonSet, g: Global) -> std::io::Result<()> {
    match &f.selected {
        Some(s) => crate::outln!(
            "refit: Equation 8 with {} free (the others at the published values), chosen by AICc among the {} of 15 forms that pass the reliability rule; {} points: {}",
            s.free_names(),
            f.selection.admissible().count(),
            set.len(),
            set.origins.join(", ")
        )?,
        None => crate::outln!(
            "refit: none: no form of Equation 8 passes the reliability rule on {} points ({}); reports/refit/ is not written and the figure draws no refit",
            set.len(),
            set.origins.join(", ")
        )?,
    }
    let used = f
        .selected
        .as_ref()
        .map(|s| format!("`selected` ({} free)", s.free_names()))
        .unwrap_or_else(|| "the published law".into());
    let mut info: Vec<(&str, &FitResult)> = Vec::new();
    if let Some(x) = &f.all_free {
        info.push(("all_free", x));
    }
    let with_dem = f.with_dem.as_ref().and_then(|(_, s)| {
        s.chosen_fit()
            .or_else(|| s.candidates.last().and_then(|c| c.fit.clone().ok()))
    });
    if let Some(x) = &with_dem {
        info.push(("with_riedel_dem", x));
    }
    if let Some((_, x)) = &f.dem_weighted {
        info.push(("dem_ensemble_weighted", x));
    }
    for (name, x) in info {
        match x.reliability().reason {
            Some(r) => g.warn(format!(
                "fit `{name}` is not used: {r}; used instead: {used}"
            )),
            None => g.info(format!(
                "fit `{name}` passes the rule; shown for information, not used"
            )),
        }
    }
    Ok(())
}

fn run_in(mut a: ReportArgs, p: &Paths, g: Global) -> Result<()> {
    a.threads = super::clamp_threads(a.threads)?; // warn once, not at every pool
    let reports = &p.reports;
    // The refit's data: Table 2 and the laboratory points shipped from their sources (or
    // what --data names). The DEM's own points and digitised series are listed, not fitted.
    let paths = if a.data.is_empty() {
        for s in super::data::digitised_sidecars(&a.root)? {
            g.info(format!(
                "not fitted (name it with --data to fit it): {}",
                s.display()
            ));
        }
        default_datasets(&a.root)?
    } else {
        a.data.clone()
    };
    let set = load_all(&paths)?;
    let dem_dir = a.root.join(&a.dem_configs);
    if a.no_dem {
        g.info("--no-dem: no shear-box runs");
    } else if !dem_dir.is_dir() {
        g.info(format!("no shear-box configs in {}", dem_dir.display()));
    } else {
        let quick = quick_dem(&a, reports, g)?;
        g.info(format!(
            "{} stable quick shear-box point(s): a pipeline check (reports/dem_quick/), not fitted",
            quick.len()
        ));
    }
    let boot = BootstrapOptions {
        replicates: a.bootstrap,
        seed: a.seed,
        ..Default::default()
    };
    let fits = refit(&set, &a, &boot, g)?;
    say_fits(&fits, &set, g)?;
    if let Some(s) = &fits.selected
        && !g.quiet
    {
        print_summary(s, g)?;
    }
    write_fit_outputs(&fits, &set, p)?;
    let evidence = write_body_law_test(&a, &fits, &set, reports, g)?;
    write_string_atomic(&reports.join("notes.md"), &notes(&set, &fits))?;
    g.info(format!(
        "wrote the fit tables, notes.md and fig8_fit.svg under {}, the fits under {}",
        reports.display(),
        p.fits.display()
    ));
    let inverted = invert_catalogue_both(&a, &fits, reports, g)?;
    if let Some(e) = evidence {
        let rows = crate::report::bodies::systems_evidence(
            &e.catalogue,
            &inverted[0],
            inverted.get(1).map(|v| v.as_slice()),
            &e.rows,
            &e.laws,
            &e.self_consistent,
        );
        write_string_atomic(
            &reports.join("bodies").join("systems.csv"),
            &String::from_utf8(crate::sim::csv_table_bytes(rows.iter())?)?,
        )?;
        g.info(format!(
            "bodies: every line of evidence on {} system(s) side by side (bodies/systems.csv)",
            rows.len()
        ));
    }
    Ok(())
}

/// What the bodies' part of the report found, for `bodies/systems.csv`.
struct BodyEvidence {
    catalogue: crate::inversion::Catalogue,
    rows: Vec<crate::report::bodies::LawTestRow>,
    laws: Vec<crate::report::bodies::AppliedLaw>,
    self_consistent: Vec<crate::inversion::self_consistent::SelfConsistent>,
}

/// The bodies' DEM points (when `datasets/dem_bodies.csv` exists) against the refit's
/// prediction band: `bodies/law_test.csv` and `bodies/bodies_pi.svg` (issue 24), the body
/// laws and the self-consistent thicknesses; `None` without `datasets/dem_bodies.csv`.
fn write_body_law_test(
    a: &ReportArgs,
    f: &Fits,
    set: &EchelonSet,
    reports: &Path,
    g: Global,
) -> Result<Option<BodyEvidence>> {
    let path = a.root.join(super::data::BODIES);
    if !path.exists() {
        return Ok(None);
    }
    let points = load_all(std::slice::from_ref(&path))?;
    let rows = crate::report::bodies::law_test(&points.records, f.selected.as_ref());
    let dir = reports.join("bodies");
    std::fs::create_dir_all(&dir)?;
    write_string_atomic(
        &dir.join("law_test.csv"),
        &String::from_utf8(crate::sim::csv_table_bytes(rows.iter())?)?,
    )?;
    let outside = rows.iter().filter(|r| r.verdict == "outside").count();
    let title = match &f.selected {
        Some(s) => format!(
            "The bodies' DEM points against the refit ({} free) and its 95 % prediction band",
            s.free_names()
        ),
        None => "The bodies' DEM points (no refit passed the rule: no band)".to_string(),
    };
    write_string_atomic(
        &dir.join("bodies_pi.svg"),
        &crate::report::bodies::bodies_svg(&rows, &title)?,
    )?;
    g.info(format!(
        "bodies: {} DEM point(s) from {}, {outside} outside the refit's band beyond their scatter (bodies/law_test.csv)",
        rows.len(),
        path.display()
    ));
    write_body_fig8(&points.records, f, set, &dir)?;
    let catalogue = a.root.join("datasets/catalogue.csv");
    let catalogue = load_catalogue(Some(catalogue.as_path()).filter(|p| p.exists()), None)?;
    let laws = write_body_laws(a, f, &catalogue, &points.records, &rows, &dir, g)?;
    let self_consistent = write_self_consistent(&catalogue, &points.records, &dir, g)?;
    Ok(Some(BodyEvidence {
        catalogue,
        rows,
        laws,
        self_consistent,
    }))
}

/// The fewest DEM points (thicknesses) a body law is fitted to [-]: one free parameter and a
/// bootstrap over the points need more than one or two.
const MIN_BODY_LAW_POINTS: usize = 3;

/// A body law where a body's points leave the refit's band beyond their scatter (issue 24): the
/// main refit's form (its free parameters, from its values) refitted on the body's points with
/// the same bootstrap, and, when it passes the reliability rule, the body's catalogue systems
/// inverted with it: `bodies/<body>/body_law.json`, `thickness.csv`, `thickness_bands.svg` (the
/// paper's printed range beside each; the main refit's inversion is `refit/thickness.csv`).
/// The same for every material that several bodies' boxes share, on their points pooled, in
/// `bodies/<material>/` ([`crate::report::bodies::law_groups`]). `bodies/body_laws.csv` says for
/// every body and pooled material what was done and why.
fn write_body_laws(
    a: &ReportArgs,
    f: &Fits,
    catalogue: &crate::inversion::Catalogue,
    points: &[crate::dataset::Record],
    rows: &[crate::report::bodies::LawTestRow],
    dir: &Path,
    g: Global,
) -> Result<Vec<crate::report::bodies::AppliedLaw>> {
    let mut applied = Vec::new();
    let Some(main) = &f.selected else {
        return Ok(applied);
    };
    let mut table =
        String::from("body,bodies,points,outside,body_law,systems,systems_inverted,reason\n");
    for (body, members) in crate::report::bodies::law_groups(rows) {
        let of = |b: &str| members.iter().any(|m| m == b);
        let n = rows.iter().filter(|r| of(&r.body)).count();
        let outside = rows
            .iter()
            .filter(|r| of(&r.body) && r.verdict == "outside")
            .count();
        let body = body.as_str();
        let who = members.join("+");
        let d = dir.join(body);
        let stale = [
            "body_law.json",
            "thickness.csv",
            "thickness_estimates.csv",
            "table3_reproduction.csv",
            "thickness_bands.svg",
        ];
        let (law, reason) = if outside == 0 {
            (
                None,
                "no point outside the refit's band beyond its scatter".to_string(),
            )
        } else if n < MIN_BODY_LAW_POINTS {
            (
                None,
                format!(
                    "{outside} of {n} point(s) outside the band, but a body law needs {MIN_BODY_LAW_POINTS} points or more"
                ),
            )
        } else {
            body_law(a, main, points, body, &members, outside, g)?
        };
        let Some(fit) = law else {
            let _ = writeln!(table, "{body},{who},{n},{outside},none,,,\"{reason}\"");
            applied.push(crate::report::bodies::AppliedLaw {
                name: body.to_string(),
                members: members.clone(),
                label: None,
                reason: reason.clone(),
                outcomes: Vec::new(),
            });
            for s in stale {
                let p = d.join(s);
                if p.exists() {
                    std::fs::remove_file(&p)?;
                }
            }
            continue;
        };
        std::fs::create_dir_all(&d)?;
        write_fit(&fit, &d.join("body_law.json"))?;
        let systems: Vec<_> = catalogue
            .systems
            .iter()
            .filter(|s| of(s.body.as_str()))
            .cloned()
            .collect();
        let sub = crate::inversion::Catalogue { systems };
        let band = BandOptions::new(a.samples, a.seed)?;
        let law = LawSource::from_fit(&fit, format!("bodies/{body}/body_law.json"))?;
        let outcomes = with_threads(a.threads, || invert_within_data(&sub, &law, &band))?;
        for o in &outcomes {
            if let Outcome::NotInverted { system, reason, .. } = o {
                g.info(format!("{body}: {} not inverted: {reason}", system.id));
            }
        }
        write_outcome_outputs(&outcomes, &d)?;
        let inverted = outcomes.iter().filter(|o| o.result().is_some()).count();
        let _ = writeln!(
            table,
            "{body},{who},{n},{outside},{},{},{inverted},\"{reason}\"",
            format_args!(
                "{} free: a {:.4} b {:.4} c {:.4} d {:.4}",
                fit.free_names(),
                fit.params.a,
                fit.params.b,
                fit.params.c,
                fit.params.d
            ),
            outcomes.len(),
        );
        g.info(format!(
            "bodies: {body}'s own law ({reason}); {inverted} of its {} systems inverted with it, the others lie outside its points' ω (bodies/{body}/thickness.csv)",
            outcomes.len()
        ));
        applied.push(crate::report::bodies::AppliedLaw {
            name: body.to_string(),
            members: members.clone(),
            label: Some(format!("bodies/{body}/body_law.json")),
            reason,
            outcomes,
        });
    }
    let catalogued: Vec<&str> = catalogue.systems.iter().map(|s| s.body.as_str()).collect();
    for body in crate::report::bodies::bodies_without_points(&catalogued, rows) {
        let _ = writeln!(
            table,
            "{body},{body},0,0,none,,,\"no DEM point: its boxes made a longer set of {} fractures or more in fewer than half their realizations, or were not run (reports/bodies/table2_dem_vs_paper.csv has the runs)\"",
            crate::report::dem::MIN_SET_FRACTURES
        );
    }
    write_string_atomic(&dir.join("body_laws.csv"), &table)?;
    Ok(applied)
}

/// The main refit's form fitted on one body's DEM points with the report's bootstrap; `None`
/// with the reason when it cannot be fitted or fails the reliability rule.
fn body_law(
    a: &ReportArgs,
    main: &FitResult,
    points: &[crate::dataset::Record],
    body: &str,
    members: &[String],
    outside: usize,
    g: Global,
) -> Result<(Option<FitResult>, String)> {
    let set = EchelonSet {
        records: points
            .iter()
            .filter(|r| {
                r.context
                    .body
                    .as_deref()
                    .is_some_and(|b| members.iter().any(|m| m == b))
            })
            .cloned()
            .collect(),
        origins: vec![format!("datasets/dem_bodies.csv ({body})")],
    };
    let o = FitOptions {
        start: main.params,
        free: [main.free.a, main.free.b, main.free.c, main.free.d],
        ..Default::default()
    };
    let boot = BootstrapOptions {
        replicates: a.bootstrap,
        seed: a.seed,
        ..Default::default()
    };
    let fit = match with_threads(a.threads, || fit_with_bootstrap(&set, &o, &boot, g))? {
        Ok(x) => x,
        Err(e) => return Ok((None, format!("the body law could not be fitted: {e:#}"))),
    };
    Ok(match fit.reliability().reason {
        Some(r) => (
            None,
            format!("the body law fails the reliability rule: {r}"),
        ),
        None => (
            Some(fit),
            format!(
                "{outside} of its {} points outside the refit's band beyond their scatter",
                set.len()
            ),
        ),
    })
}

/// Figure 8 per body: the refit's data and its bands, with the body's own DEM points beside
/// them (`bodies/<body>/fig8.svg`).
fn write_body_fig8(
    points: &[crate::dataset::Record],
    f: &Fits,
    set: &EchelonSet,
    dir: &Path,
) -> Result<()> {
    let mut bodies: Vec<&str> = points
        .iter()
        .filter_map(|r| r.context.body.as_deref())
        .collect();
    bodies.sort_unstable();
    bodies.dedup();
    for body in bodies {
        let mut with = set.clone();
        with.records.extend(
            points
                .iter()
                .filter(|r| r.context.body.as_deref() == Some(body))
                .map(|r| crate::dataset::Record {
                    source: format!("riedel_dem_body_{body}"),
                    ..r.clone()
                }),
        );
        let name = crate::report::fig8::capitalised(body);
        let title = format!(
            "Equation 8 on {name}: the refit's data and bands, and {name}'s own DEM boxes (longer set)"
        );
        let notes = vec![format!(
            "{name}'s points: the longer set at maturity of the boxes standing for {name} at their own Π_t (bodies/law_test.csv); not fitted"
        )];
        let svg = fig8_svg(&with, f.selected.as_ref(), &title, &notes)?;
        let d = dir.join(body);
        std::fs::create_dir_all(&d)?;
        write_string_atomic(&d.join("fig8.svg"), &svg)?;
    }
    Ok(())
}

/// The self-consistent thickness of every catalogued system whose body has DEM points (a body
/// with points at one thickness gets a row that says no T can be solved for):
/// `bodies/self_consistent.csv` (issue 24).
fn write_self_consistent(
    catalogue: &crate::inversion::Catalogue,
    points: &[crate::dataset::Record],
    dir: &Path,
    g: Global,
) -> Result<Vec<crate::inversion::self_consistent::SelfConsistent>> {
    let curves = crate::report::bodies::body_curves(points);
    let rows: Vec<_> = catalogue
        .systems
        .iter()
        .filter_map(|s| {
            let c = curves.get(s.body.as_str())?;
            crate::inversion::self_consistent::self_consistent(c, s)
        })
        .collect();
    let path = dir.join("self_consistent.csv");
    if rows.is_empty() {
        if path.exists() {
            std::fs::remove_file(&path)?;
        }
        return Ok(rows);
    }
    write_string_atomic(
        &path,
        &String::from_utf8(crate::sim::csv_table_bytes(rows.iter())?)?,
    )?;
    g.info(format!(
        "bodies: self-consistent thickness of {} system(s) from their bodies' DEM points (bodies/self_consistent.csv)",
        rows.len()
    ));
    Ok(rows)
}

/// `fits/default.json` (the selected fit), the fit tables and Figure 8-b.
fn write_fit_outputs(f: &Fits, set: &EchelonSet, p: &Paths) -> Result<()> {
    let reports = &p.reports;
    if let Some(s) = &f.selected {
        write_fit(s, &p.fits.join("default.json"))?;
    }
    write_string_atomic(&reports.join("fit_forms.csv"), &fit_forms_csv(&f.selection))?;
    let mut named = Vec::new();
    if let Some(s) = &f.selected {
        named.push(NamedFit {
            name: "selected",
            fit: s,
            set,
            role: "used",
        });
    }
    if let Some(x) = &f.all_free {
        named.push(NamedFit {
            name: "all_free",
            fit: x,
            set,
            role: "information",
        });
    }
    let with_dem = f
        .with_dem
        .as_ref()
        .map(|(both, sel)| (both, sel.chosen_fit(), sel));
    if let Some((both, chosen, sel)) = &with_dem {
        if let Some(x) = chosen {
            named.push(NamedFit {
                name: "with_riedel_dem",
                fit: x,
                set: both,
                role: "information",
            });
        }
        write_string_atomic(
            &reports.join("fit_forms_with_riedel_dem.csv"),
            &fit_forms_csv(sel),
        )?;
    }
    if let Some((only, x)) = &f.dem_weighted {
        named.push(NamedFit {
            name: "dem_ensemble_weighted",
            fit: x,
            set: only,
            role: "information",
        });
    }
    write_string_atomic(&reports.join("fit_summary.csv"), &fit_summary_csv(&named))?;
    write_string_atomic(
        &reports.join("fit_parameters.csv"),
        &fit_parameters_csv(&named),
    )?;
    write_string_atomic(
        &reports.join("fit_points.csv"),
        &crate::numbers::tidy_csv_string(&records_to_csv(&set.records)),
    )?;
    let figure = match &f.selected {
        Some(s) => fit_figure(s, set)?,
        None => {
            let unused = f
                .all_free
                .as_ref()
                .context("no refit: neither a selected nor an all-free fit to show")?;
            let why = unused.reliability().reason.unwrap_or_default();
            fig8_svg(
                set,
                None,
                "Equation 8: no refit passes the reliability rule",
                &[format!(
                    "refit not drawn (no fit passes the reliability rule); the all-free fit: {why}"
                )],
            )?
        }
    };
    write_string_atomic(&reports.join("fig8_fit.svg"), &figure)?;
    Ok(())
}

/// Thickness inversion of the catalogue: with the published law (reproduces the paper's
/// numbers) into reports/, and with the selected refit and its bootstrap ensemble into
/// reports/refit/ (only when a refit passes the rule). Returns the results, the published law's first.
fn invert_catalogue_both(
    a: &ReportArgs,
    f: &Fits,
    reports: &Path,
    g: Global,
) -> Result<Vec<Vec<SystemResult>>> {
    let opt_file = |rel: &str| Some(a.root.join(rel)).filter(|p| p.exists());
    let catalogue = load_catalogue(
        opt_file("datasets/catalogue.csv").as_deref(),
        opt_file("datasets/independent_estimates.csv").as_deref(),
    )?;
    let band = BandOptions::new(a.samples, a.seed)?;
    let mut laws = vec![(LawSource::Published, reports.to_path_buf())];
    if let Some(s) = &f.selected {
        laws.push((
            LawSource::from_fit(s, "fits/default.json")?,
            reports.join("refit"),
        ));
    }
    let mut all = Vec::new();
    for (law, dir) in laws {
        // The published law must invert every system; a refit may not (it can go negative at
        // small ω): those systems are listed in refit/not_inverted.csv and get a row with the
        // reason in refit/thickness.csv, the others inverted.
        let each = with_threads(a.threads, || invert_each(&catalogue, &law, &band))?;
        let mut results = Vec::new();
        let mut outcomes = Vec::new();
        let mut failed = String::from("system_id,reason\n");
        for (sys, r) in catalogue.systems.iter().zip(each) {
            match r {
                Ok(x) => {
                    results.push(x.clone());
                    outcomes.push(Outcome::Inverted(Box::new(x)));
                }
                Err(e) if !matches!(law, LawSource::Published) => {
                    g.info(format!("refit: {e}"));
                    let reason = e.to_string().replace('"', "'");
                    let _ = writeln!(failed, "{},\"{reason}\"", sys.id);
                    outcomes.push(Outcome::NotInverted {
                        system: sys.clone(),
                        law: law.label().to_string(),
                        reason: format!("the law cannot invert it: {e}"),
                    });
                }
                Err(e) => return Err(e.into()),
            }
        }
        let paths = if matches!(law, LawSource::Published) {
            write_invert_outputs(&results, &dir)?
        } else {
            write_string_atomic(&dir.join("not_inverted.csv"), &failed)?;
            write_outcome_outputs(&outcomes, &dir)?
        };
        if !g.quiet {
            crate::outln!(
                "thickness with law `{}`:\n{}",
                law.label(),
                summary_table(&results)
            )?;
        }
        g.info(format!(
            "wrote {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        all.push(results);
    }
    Ok(all)
}

/// One fit's paragraph in the notes.
fn fit_paragraph(s: &mut String, title: &str, f: &FitResult) {
    let p = f.params;
    let rel = f.reliability();
    let _ = writeln!(
        s,
        "## {title}\n\nData: {}. Form: {} free. a = {:.4}, b = {:.4}, c = {:.4}, d = {:.4}; RSS {:.6}, RMSE {:.4}, R² {:.3}, {} in {} iterations.",
        f.datasets.join(", "),
        f.free_names(),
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
            "NOT converged"
        },
        f.iterations
    );
    if let Some(b) = &f.bootstrap {
        let c = b.ci95.to_array();
        let free = f.free.to_array();
        let cis: Vec<String> = (0..4)
            .filter(|&k| free[k])
            .map(|k| format!("{} [{:.4}, {:.4}]", PARAM_NAMES[k], c[k][0], c[k][1]))
            .collect();
        let _ = writeln!(
            s,
            "Bootstrap ({:?}, {} replicates, seed {}): {} of {} failed, {} of {} at the edge. 95 % intervals{}: {}.",
            b.method,
            b.replicates,
            b.seed,
            b.failed,
            b.replicates,
            b.at_edge,
            b.replicates,
            if rel.passes {
                ""
            } else {
                " (NOT confidence intervals: the fit fails the rule)"
            },
            cis.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "\nReliability rule: {}.",
        match &rel.reason {
            None => "passes".to_string(),
            Some(r) => format!("FAILS ({r})"),
        }
    );
    for w in &f.warnings {
        let _ = writeln!(s, "\n- warning: {w}");
    }
    let _ = writeln!(s);
}

/// The report's notes: what the refit rests on and how its form was chosen, what the other
/// fits say, and where the paper contradicts itself.
fn notes(set: &EchelonSet, f: &Fits) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# riedel report: notes\n");
    let _ = writeln!(
        s,
        "The rule: a fit drives a table or a curve only if it converged, is not at the edge, and at most {:.0} % of its bootstrap replicates failed or ended at the edge (every count below is out of all replicates). The refit's form (which of a, b, c, d are free, the others at the published values) is the one of least AICc among the 15 forms that pass the rule (`fit_forms.csv`).\n",
        100.0 * crate::fit::MAX_UNUSABLE_FRACTION
    );
    match &f.selected {
        Some(sel) => {
            let c = sel.form.as_ref();
            let _ = writeln!(
                s,
                "Refit (`fits/default.json`, `reports/refit/`, the red curve of `fig8_fit.svg`): {} free, {} of 15 forms pass the rule{}.\n",
                sel.free_names(),
                c.map(|c| c.n_admissible).unwrap_or(0),
                c.and_then(|c| c.runner_up.as_ref())
                    .map(|(n, d)| format!("; the next is {n} free (ΔAICc {d:.2})"))
                    .unwrap_or_default()
            );
            fit_paragraph(&mut s, "The refit (selected form)", sel);
        }
        None => {
            let _ = writeln!(
                s,
                "No form passes the rule on these {} points ({}): no refit is written (`refit/` is absent, the figure draws the published law alone).\n",
                set.len(),
                set.origins.join(", ")
            );
        }
    }
    if let Some(x) = &f.all_free {
        fit_paragraph(
            &mut s,
            "All four parameters free (information, not used)",
            x,
        );
    }
    if let Some((_, sel)) = &f.with_dem {
        match sel.chosen_fit() {
            Some(x) => fit_paragraph(
                &mut s,
                "With this DEM's ensemble points (information, not used: the resolution ladder does not converge)",
                &x,
            ),
            None => {
                let _ = writeln!(
                    s,
                    "## With this DEM's ensemble points (information)\n\nNo form passes the rule when this DEM's points ({}) join (`fit_forms_with_riedel_dem.csv`).\n",
                    super::data::GENERATED
                );
            }
        }
    }
    if let Some((_, x)) = &f.dem_weighted {
        fit_paragraph(
            &mut s,
            "This DEM's ensemble alone, weighted by the sd between realizations (information)",
            x,
        );
    }
    contradictions(&mut s, set, f);
    let _ = writeln!(
        s,
        "\n## Thickness\n\n`thickness.csv`, `table3_reproduction.csv` and `thickness_bands.svg` use Equation 8 as published \
         (they reproduce the paper's arithmetic and flag where its printed ranges do not follow from its inputs). \
         `refit/`, when a refit passes the rule, holds the same tables with the refit and its bootstrap ensemble: \
         the band then carries the law's uncertainty too, and its comparison with the paper's ranges is information, not a verdict."
    );
    let _ = writeln!(
        s,
        "\nThe report's quick shear-box runs (`sims/quick`, 6 diameters across T) check the pipeline; their points are in \
         `dem_quick/` and enter no fit."
    );
    s
}

/// Where the paper contradicts itself (the transtension trend against its own text) and what
/// is not shipped.
fn contradictions(s: &mut String, set: &EchelonSet, f: &Fits) {
    let _ = writeln!(s, "## Where the paper contradicts itself\n");
    let dem = crate::sim::shear_box::DEM_SOURCE;
    let all = match &f.with_dem {
        Some((both, _)) => both,
        None => set,
    };
    let trend = |from_dem: bool| {
        let mut tt: Vec<_> = all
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
        "- Figure 8-b's laboratory points (clay, sand, walnut, gypsum) are not published as values we could source \
         (datasets/laboratory_sources.md lists the searches); unless datasets/laboratory.csv holds some, the refit rests \
         on Table 2, whose ω spans 24–43° only."
    );
}
