//! `riedel fit`: refit Equation 8 to datasets, with a bootstrap.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::Global;
use super::data::{default_datasets, load_all};
use crate::dataset::EchelonSet;
use crate::fit::{
    BootstrapOptions, FitOptions, FitResult, Resampling, bootstrap, bootstrap_warnings, fit_set,
};
use crate::io::{OutputSet, write_string_atomic};
use crate::law::{ArctanLaw, PARAM_NAMES};
use crate::report::{fig8::fig8_svg, tables::bootstrap_csv};

/// Arguments of `riedel fit`.
#[derive(Debug, Args, Clone)]
pub struct FitArgs {
    /// Dataset files (tidy CSV, or a WebPlotDigitizer `.toml` sidecar), or `table2` for the paper's
    /// Table 2 built into the binary; repeatable.
    /// Default: table2, datasets/dem_generated.csv if present, datasets/digitised/*.toml.
    #[arg(long = "data", value_name = "FILE")]
    pub data: Vec<PathBuf>,
    /// Free parameters, comma-separated; the others stay at their start (published) values.
    #[arg(long, value_name = "a,b,c,d", default_value = "a,b,c,d")]
    pub free: String,
    /// Start value of a parameter, `NAME=VALUE` (repeatable); default the published constants.
    #[arg(long = "start", value_name = "NAME=VALUE")]
    pub start: Vec<String>,
    /// Bound on a parameter, `NAME=LO:HI` (repeatable).
    #[arg(long = "bound", value_name = "NAME=LO:HI")]
    pub bound: Vec<String>,
    /// Weight each point by 1/variance from its `s_over_t_sd` / `omega_sd_deg`.
    #[arg(long)]
    pub weighted: bool,
    /// Bootstrap replicates (0 for none).
    #[arg(long, default_value_t = 2000)]
    pub bootstrap: usize,
    /// Resampling scheme of the bootstrap.
    #[arg(long, value_enum, default_value = "case")]
    pub resample: ResampleArg,
    /// Master seed of the bootstrap.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder: NAME.json (the fit) and NAME_bootstrap.csv (its replicates). A path ending
    /// in `.json` is the old form (that file; hidden, kept for one release).
    #[arg(long, default_value = "fits", value_name = "DIR")]
    pub out: PathBuf,
    /// Name of the fit: the files in --out are NAME.json and NAME_bootstrap.csv.
    #[arg(long, default_value = "fit", value_name = "NAME")]
    pub name: String,
    /// Print the fit as JSON on stdout (what NAME.json holds) instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Folder of the refit figure (fig8_fit.svg).
    #[arg(long, default_value = "reports")]
    pub reports: PathBuf,
}

/// Resampling scheme on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ResampleArg {
    /// Case resampling.
    Case,
    /// Residual resampling.
    Residual,
}

fn param_index(name: &str, flag: &str) -> Result<usize> {
    PARAM_NAMES
        .iter()
        .position(|n| *n == name.trim())
        .with_context(|| {
            format!(
                "{flag}: unknown parameter `{}`; use a, b, c or d",
                name.trim()
            )
        })
}

fn parse_f64(s: &str, flag: &str) -> Result<f64> {
    let v: f64 = s
        .trim()
        .parse()
        .with_context(|| format!("{flag}: `{s}` is not a number"))?;
    if !v.is_finite() {
        bail!("{flag}: `{s}` is not finite");
    }
    Ok(v)
}

/// Turn the flags into fit and bootstrap options.
pub fn options(a: &FitArgs) -> Result<(FitOptions, BootstrapOptions)> {
    let mut o = FitOptions::default();
    o.free = [false; 4];
    for n in a.free.split(',').filter(|s| !s.trim().is_empty()) {
        o.free[param_index(n, "--free")?] = true;
    }
    let mut start = ArctanLaw::PUBLISHED.to_array();
    for s in &a.start {
        let (n, v) = s
            .split_once('=')
            .with_context(|| format!("--start `{s}`: expected NAME=VALUE"))?;
        start[param_index(n, "--start")?] = parse_f64(v, "--start")?;
    }
    o.start = ArctanLaw::from_array(start);
    for s in &a.bound {
        let (n, r) = s
            .split_once('=')
            .with_context(|| format!("--bound `{s}`: expected NAME=LO:HI"))?;
        let (lo, hi) = r
            .split_once(':')
            .with_context(|| format!("--bound `{s}`: expected NAME=LO:HI"))?;
        o.bounds[param_index(n, "--bound")?] =
            Some((parse_f64(lo, "--bound")?, parse_f64(hi, "--bound")?));
    }
    o.weighted = a.weighted;
    o.validate()?;
    let b = BootstrapOptions {
        replicates: a.bootstrap,
        seed: a.seed,
        method: match a.resample {
            ResampleArg::Case => Resampling::Case,
            ResampleArg::Residual => Resampling::Residual,
        },
        ..Default::default()
    };
    Ok((o, b))
}

/// Fit `set` and run the bootstrap (with a progress bar when asked), warnings merged.
pub fn fit_with_bootstrap(
    set: &EchelonSet,
    o: &FitOptions,
    b: &BootstrapOptions,
    g: Global,
) -> Result<FitResult> {
    let mut fit = fit_set(set, o)?;
    if b.replicates > 0 {
        let bar = if g.progress() {
            indicatif::ProgressBar::new(b.replicates as u64).with_style(
                indicatif::ProgressStyle::with_template(
                    "bootstrap {bar:40} {pos}/{len} replicates, ETA {eta}",
                )
                .expect("valid template"),
            )
        } else {
            indicatif::ProgressBar::hidden()
        };
        let boot = bootstrap(set, o, &fit, b, &|| bar.inc(1))?;
        bar.finish_and_clear();
        fit.warnings.extend(bootstrap_warnings(&boot));
        fit.bootstrap = Some(boot);
    }
    Ok(fit)
}

/// Path of the replicate CSV beside a fit JSON: `fits/NAME.json` → `fits/NAME_bootstrap.csv`.
pub fn bootstrap_path(json: &Path) -> PathBuf {
    let stem = json
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "fit".into());
    json.with_file_name(format!("{stem}_bootstrap.csv"))
}

/// Write the fit JSON, its replicate CSV and the figure.
pub fn write_fit(
    fit: &FitResult,
    set: &EchelonSet,
    json: &Path,
    reports: &Path,
    title: &str,
) -> Result<()> {
    let text = serde_json::to_string_pretty(fit).context("cannot serialise the fit")?;
    if let Some(b) = &fit.bootstrap {
        write_string_atomic(&bootstrap_path(json), &bootstrap_csv(b))?;
    }
    write_string_atomic(&reports.join("fig8_fit.svg"), &fig8_svg(set, fit, title)?)?;
    write_string_atomic(json, &text)?;
    Ok(())
}

/// Run `f` in a rayon pool of `threads` threads (or the global pool); see
/// [`super::clamp_threads`] for a count above the cores.
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match super::clamp_threads(threads)? {
        None => Ok(f()),
        Some(0) => bail!("--threads must be ≥ 1"),
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("cannot start the thread pool")?
            .install(f)),
    }
}

/// Print a fit's results on stdout (the parameters, their standard errors and bootstrap
/// intervals) and its warnings on stderr — both even with `--quiet`, as `riedel invert` does:
/// results and warnings are not progress messages.
pub fn print_summary(fit: &FitResult, _g: Global) {
    let p = fit.params.to_array();
    let se = fit.stderr.to_array();
    println!(
        "fit of {} points: rss {:.6}, rmse {:.4}, R² {:.3}, {} after {} iterations",
        fit.n_points,
        fit.rss,
        fit.rmse,
        fit.r2,
        if fit.converged {
            "converged"
        } else {
            "NOT converged"
        },
        fit.iterations
    );
    for k in 0..4 {
        let ci = fit.bootstrap.as_ref().map(|b| b.ci95.to_array()[k]);
        println!(
            "  {} = {:>10.4}  ± {:<10}  95% CI {}",
            PARAM_NAMES[k],
            p[k],
            se[k]
                .map(|v| format!("{v:.4}"))
                .unwrap_or_else(|| "fixed".into()),
            ci.map(|c| format!("[{:.4}, {:.4}]", c[0], c[1]))
                .unwrap_or_default()
        );
    }
    for w in &fit.warnings {
        eprintln!("warning: {w}");
    }
}

/// Run `riedel fit`.
pub fn run(a: FitArgs, g: Global) -> Result<()> {
    let (o, b) = options(&a)?;
    let paths = if a.data.is_empty() {
        default_datasets(Path::new("."))?
    } else {
        a.data.clone()
    };
    let set = load_all(&paths)?;
    let json = fit_json_path(&a, g)?;
    // The fit JSON, its replicates and the figure appear together, or not at all; the folders
    // are checked writable before the fit.
    let fits_dir = crate::io::parent_dir(&json);
    let stem = json
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "fit".into());
    let out_set = OutputSet::begin(&format!("fit_{stem}"), &[fits_dir, a.reports.as_path()])?;
    let fit = with_threads(a.threads, || fit_with_bootstrap(&set, &o, &b, g))??;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&fit)?);
        for w in &fit.warnings {
            g.warn(w);
        }
    } else {
        print_summary(&fit, g);
    }
    write_fit(&fit, &set, &json, &a.reports, "Equation 8 refit")?;
    out_set.commit(serde_json::json!({ "data": paths }))?;
    g.info(format!(
        "wrote {} and {}",
        json.display(),
        a.reports.join("fig8_fit.svg").display()
    ));
    Ok(())
}

/// The fit JSON `fit` writes: `--out DIR` + `--name NAME` → DIR/NAME.json, or the old form
/// `--out FILE.json` (with a warning).
fn fit_json_path(a: &FitArgs, g: Global) -> Result<PathBuf> {
    let name = a.name.trim();
    if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
        bail!(
            "--name `{}`: a fit name is a plain file stem (no folders)",
            a.name
        );
    }
    if a.out.extension().is_some_and(|e| e == "json") {
        g.warn(format!(
            "--out {}: a file given to --out is deprecated; use --out DIR --name NAME",
            a.out.display()
        ));
        return Ok(a.out.clone());
    }
    Ok(a.out.join(format!("{name}.json")))
}
