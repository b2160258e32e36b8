//! The `riedel` binary run in a temporary project directory.

mod common;

use std::fs;
use std::path::Path;
use std::process::Command;

use common::{ok, riedel};

fn project() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    fs::create_dir_all(d.path().join("datasets")).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    for f in fs::read_dir(&src).unwrap() {
        let p = f.unwrap().path();
        // the DEM-generated points change with every sweep; the tests pin Table 2 alone
        if p.extension().is_some_and(|x| x == "csv")
            && p.file_name().is_some_and(|n| n != "dem_generated.csv")
        {
            fs::copy(&p, d.path().join("datasets").join(p.file_name().unwrap())).unwrap();
        }
    }
    d
}

fn parse_svg(path: &Path) {
    let text = fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not valid XML: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
}

#[test]
fn fit_writes_json_replicates_and_figure() {
    let d = project();
    let out = riedel(
        d.path(),
        &[
            "fit",
            "--bootstrap",
            "200",
            "--seed",
            "7",
            "--out",
            "fits",
            "--name",
            "t",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("fits/t.json")).unwrap()).unwrap();
    for p in ["a", "b", "c", "d"] {
        assert!(j["params"][p].is_f64(), "params.{p}");
        assert!(j["stderr"].get(p).is_some(), "stderr.{p}");
        assert!(j["bootstrap"]["ci95"][p].is_array(), "ci95.{p}");
    }
    // The default form is chosen (issue 28): by AICc among the forms that pass the rule.
    assert_eq!(j["form"]["n_forms"], 15);
    assert!(j["form"]["n_admissible"].as_u64().unwrap() >= 1);
    let fit = riedel::fit::FitResult::from_json(
        &fs::read_to_string(d.path().join("fits/t.json")).unwrap(),
    )
    .unwrap();
    assert!(fit.reliability().passes, "{:?}", fit.reliability());
    assert!(j["rmse"].is_f64());
    assert_eq!(j["n_points"], 10);
    assert_eq!(j["converged"], true);
    assert_eq!(j["bootstrap"]["replicates"], 200);
    assert_eq!(j["bootstrap"]["seed"], 7);
    assert!(j["bootstrap"]["failed"].is_u64());
    assert!(
        j["datasets"][0]
            .as_str()
            .unwrap()
            .ends_with("dem_donze2021_table2.csv (10 points)"),
        "{}",
        j["datasets"]
    );
    let csv = fs::read_to_string(d.path().join("fits/t_bootstrap.csv")).unwrap();
    assert_eq!(csv.lines().count(), 201);
    assert!(csv.starts_with("replicate,a,b,c,d,rss,converged,at_edge,iterations"));
    let forms = fs::read_to_string(d.path().join("fits/t_forms.csv")).unwrap();
    assert_eq!(forms.lines().count(), 16, "{forms}");
    assert_eq!(
        forms.lines().filter(|l| l.contains(",true,true,")).count(),
        1
    );
    // The figure goes beside the fit, not into reports/ (issue 26).
    parse_svg(&d.path().join("fits/t_fig8_fit.svg"));
    assert!(!d.path().join("reports/fig8_fit.svg").exists());
}

/// All four parameters free on Table 2 alone: the reference minimum (RSS 0.632004), but 46 % of
/// its replicates fail or run off to a step: the fit is written with a warning, and an
/// inversion refuses it unless asked.
#[test]
fn an_all_free_fit_that_fails_the_rule_is_written_but_refused_by_invert() {
    let d = project();
    let (_, e) = ok(riedel(
        d.path(),
        &[
            "fit",
            "--free",
            "a,b,c,d",
            "--bootstrap",
            "200",
            "--out",
            "fits",
            "--name",
            "all",
        ],
    ));
    assert!(e.contains("fails the reliability rule"), "{e}");
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("fits/all.json")).unwrap()).unwrap();
    assert!((j["rss"].as_f64().unwrap() - 0.632004).abs() < 1e-5);
    assert!(j.get("form").is_none());
    let e = common::fails(riedel(
        d.path(),
        &[
            "invert",
            "--law",
            "fits/all.json",
            "--out",
            "inv",
            "--samples",
            "500",
        ],
    ));
    assert!(
        e.contains("fails the reliability rule") && e.contains("--allow-unreliable-law"),
        "{e}"
    );
    assert!(!d.path().join("inv").join("thickness.csv").exists());
    ok(riedel(
        d.path(),
        &[
            "invert",
            "--law",
            "fits/all.json",
            "--out",
            "inv",
            "--samples",
            "500",
            "--allow-unreliable-law",
        ],
    ));
    assert!(d.path().join("inv").join("thickness.csv").exists());
}

#[test]
fn fit_is_identical_for_one_and_two_threads() {
    let d = project();
    let run = |threads: &str, name: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_riedel"))
            .args([
                "fit",
                "--bootstrap",
                "300",
                "--quiet",
                "--out",
                "fits",
                "--name",
                name,
            ])
            .current_dir(d.path())
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success());
        fs::read_to_string(d.path().join(format!("fits/{name}.json"))).unwrap()
    };
    let one = run("1", "one");
    let two = run("2", "two");
    assert_eq!(one, two);
}

#[test]
fn report_writes_the_report_set() {
    let d = project();
    let out = riedel(d.path(), &["report", "--bootstrap", "100", "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "reports/fig8_fit.svg",
        "reports/fit_summary.csv",
        "reports/fit_parameters.csv",
        "reports/notes.md",
        "fits/default.json",
        "fits/default_bootstrap.csv",
    ] {
        assert!(d.path().join(f).exists(), "{f} missing");
    }
    parse_svg(&d.path().join("reports/fig8_fit.svg"));
    assert!(common::assert_figures_readable(&d.path().join("reports")) >= 3);
    // Tidy: one row per fit in fit_summary.csv, one per (fit, parameter) in fit_parameters.csv.
    let summary = fs::read_to_string(d.path().join("reports/fit_summary.csv")).unwrap();
    assert!(
        summary.starts_with("fit,role,data,n_points,free,"),
        "{summary}"
    );
    let fits: Vec<&str> = summary
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    let mut unique = fits.clone();
    unique.dedup();
    assert_eq!(fits, unique, "a fit repeated in fit_summary.csv");
    assert!(
        fits.contains(&"selected") && fits.contains(&"all_free"),
        "{fits:?}"
    );
    // the selected refit passes the rule and is used; the all-free one fails it (issue 28)
    let row = |name: &str| {
        summary
            .lines()
            .find(|l| l.starts_with(&format!("{name},")))
            .unwrap()
            .to_string()
    };
    assert!(row("selected").contains(",used,") && row("selected").contains(",true,"));
    assert!(row("all_free").contains(",information,") && row("all_free").contains(",false,"));
    assert!(d.path().join("reports/fit_forms.csv").exists());
    assert!(d.path().join("reports/refit/thickness.csv").exists());
    let params = fs::read_to_string(d.path().join("reports/fit_parameters.csv")).unwrap();
    assert!(params.lines().any(|l| l.starts_with("published,a,1.2,1.2")));
    assert_eq!(
        params
            .lines()
            .filter(|l| l.starts_with("all_free,"))
            .count(),
        4
    );
    let notes = fs::read_to_string(d.path().join("reports/notes.md")).unwrap();
    assert!(
        notes.contains("decrease strongly"),
        "the TT contradiction must be reported"
    );
}

#[test]
fn bad_input_fails_clearly_and_keeps_previous_outputs() {
    let d = project();
    assert!(
        riedel(
            d.path(),
            &[
                "fit",
                "--free",
                "a,d",
                "--bootstrap",
                "0",
                "--quiet",
                "--out",
                "fits",
                "--name",
                "keep"
            ]
        )
        .status
        .success()
    );
    let before = fs::read_to_string(d.path().join("fits/keep.json")).unwrap();
    let bad = d.path().join("bad.csv");
    fs::write(&bad, "source,material,method,mode,s_over_t,omega_deg\nx,clay,digitised,pss,1.5,30\nx,clay,digitised,pss,1.5,abc\n").unwrap();
    let out = riedel(
        d.path(),
        &[
            "fit", "--data", "bad.csv", "--quiet", "--out", "fits", "--name", "keep",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv line 3, column `omega_deg`: value `abc` is not a number"),
        "{err}"
    );
    assert_eq!(
        fs::read_to_string(d.path().join("fits/keep.json")).unwrap(),
        before,
        "previous output lost"
    );
    let out = riedel(d.path(), &["fit", "--free", "a,q", "--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--free: unknown parameter `q`"));
    let out = riedel(d.path(), &["fit", "--bootstrap", "ten"]);
    assert_eq!(out.status.code(), Some(2), "usage errors exit 2");
}

/// A sidecar dropped in datasets/digitised/ is listed on the console but joins a fit only when
/// named with --data (issue 26: a file in a folder must not change every later fit silently).
#[test]
fn digitised_sidecar_is_listed_by_default_and_fitted_when_named() {
    let d = project();
    let dir = d.path().join("datasets/digitised");
    fs::create_dir_all(&dir).unwrap();
    // SYNTHETIC points made up for this test, marked as such.
    fs::write(
        dir.join("synthetic.csv"),
        "Synthetic,\nX,Y\n20,1.4\n45,3.0\n",
    )
    .unwrap();
    fs::write(
        dir.join("synthetic.toml"),
        "csv = \"synthetic.csv\"\n[axes]\nx = \"omega_deg\"\ny = \"s_over_t\"\n[[series]]\nname = \"Synthetic\"\nsource = \"test\"\nmaterial = \"sand\"\nmethod = \"synthetic\"\n",
    )
    .unwrap();
    let fit = |extra: &[&str], name: &str| {
        let mut a = vec![
            "fit",
            "--free",
            "a,d",
            "--bootstrap",
            "0",
            "--out",
            "fits",
            "--name",
            name,
        ];
        a.extend_from_slice(extra);
        let (_, e) = ok(riedel(d.path(), &a));
        let j: serde_json::Value = serde_json::from_str(
            &fs::read_to_string(d.path().join(format!("fits/{name}.json"))).unwrap(),
        )
        .unwrap();
        (j["n_points"].as_u64().unwrap(), e)
    };
    let (n, e) = fit(&[], "x");
    assert_eq!(n, 10);
    assert!(
        e.contains("not fitted") && e.contains("synthetic.toml"),
        "{e}"
    );
    let (n, _) = fit(
        &[
            "--data",
            "table2",
            "--data",
            "datasets/digitised/synthetic.toml",
        ],
        "y",
    );
    assert_eq!(n, 12);
}

/// A tiny shear box through the binary: `sim` adds no unstable point, `measure` and
/// `sweep --measure-only` read the run back and write the comparison table and Figure 7.
#[test]
fn shear_box_sim_measure_and_sweep() {
    let d = project();
    let cfg = r#"
[packing.shear_box]
length_m = 300.0
width_over_length = 0.5
t_ref_over_length = 0.2
diameters_across_t = 5
seed = 3
[time]
gravity_m_s2 = [0.0, 0.0, -10.0]
[experiment]
kind = "shear_box"
mode = "transtension"
theta_deg = 20.0
offset_m = 0.3
settle_steps = 300
progress_every_m = 0.03
[output]
cracks_parquet = "always"
"#;
    fs::create_dir_all(d.path().join("sims")).unwrap();
    fs::write(d.path().join("sims/TT_20.toml"), cfg).unwrap();
    let out = riedel(
        d.path(),
        &[
            "sim",
            "sims/TT_20.toml",
            "--out",
            "runs/TT_20",
            "--add-to-dataset",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = d.path().join("runs/TT_20");
    for f in [
        "summary.json",
        "progress.csv",
        "measure_series.csv",
        "cracks.csv",
        "cracks.parquet",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    parse_svg(&run.join("topview.svg"));
    // the saturation test per offset: the cumulative field's intact fraction never rises
    // (cracks never heal), and an offset is saturated from the first one below 5 % on
    let series = fs::read_to_string(run.join("measure_series.csv")).unwrap();
    let mut lines = series.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (ci, cs) = (col("intact_fraction"), col("saturated"));
    let (mut prev, mut below) = (1.0f64, false);
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        let f: f64 = v[ci].parse().unwrap();
        assert!((0.0..=prev).contains(&f), "{l}");
        below |= f < 0.05;
        assert_eq!(v[cs], if below { "true" } else { "false" }, "{l}");
        prev = f;
    }
    assert!(prev < 1.0, "the run's cracks cover some cells");
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(j["spec"]["mode"], "transtension");
    assert!(j["measurement"]["at_offset_m"].as_f64().unwrap() >= 0.3);
    // a sound run holds no sphere far out (the count is written, not left null)
    assert_eq!(j["spheres_far_out"], 0, "{j}");
    // a point reaches the dataset only when asked (--add-to-dataset), with a complete, stable
    // measurement
    let ds = d.path().join("datasets/dem_generated.csv");
    assert_eq!(
        ds.exists(),
        j["dataset_note"].is_null(),
        "{}",
        j["dataset_note"]
    );
    let measure_at_0_2 = || -> serde_json::Value {
        let out = riedel(
            d.path(),
            &["measure", "runs/TT_20", "--at-offset-m", "0.2", "--quiet"],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // into the run's measure/ subfolder: the run's own files stay as it wrote them
        serde_json::from_str(&fs::read_to_string(run.join("measure/measure.json")).unwrap())
            .unwrap()
    };
    let m = measure_at_0_2();
    assert!((m["at_offset_m"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    // --json prints on stdout what measure.json holds
    let out = riedel(
        d.path(),
        &[
            "measure",
            "runs/TT_20",
            "--at-offset-m",
            "0.2",
            "--quiet",
            "--json",
        ],
    );
    assert!(out.status.success());
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(printed, m);
    // without the CSV the run is read from cracks.parquet, to the same measurement
    fs::remove_file(run.join("cracks.csv")).unwrap();
    assert_eq!(m, measure_at_0_2());
    let out = riedel(
        d.path(),
        &[
            "sweep",
            "sims/TT_20.toml",
            "--measure-only",
            "--out",
            "runs",
            "--reports",
            "rep",
            "--no-dataset",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = fs::read_to_string(d.path().join("rep/table2_dem_vs_paper.csv")).unwrap();
    assert!(table.starts_with("id,mode,theta_deg"));
    // joined with Table 2's TT_20 (ω 28°)
    assert!(
        table
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("TT_20,transtension,20,")
    );
    let head: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    let paper_omega = head.iter().position(|h| *h == "paper_omega_deg").unwrap();
    assert_eq!(row[paper_omega], "28", "{table}");
    parse_svg(&d.path().join("rep/fig7_twist_vs_kratio.svg"));
    parse_svg(&d.path().join("rep/dem_standard/topview_TT_20.svg"));
    // a changed drive is refused by --measure-only
    fs::write(
        d.path().join("sims/TT_20.toml"),
        cfg.replace("theta_deg = 20.0", "theta_deg = 25.0"),
    )
    .unwrap();
    let out = riedel(
        d.path(),
        &[
            "sweep",
            "sims/TT_20.toml",
            "--measure-only",
            "--out",
            "runs",
            "--reports",
            "rep",
            "--no-dataset",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("was made with another drive"));
}

/// Realizations through the binary: `sweep --seeds 1-2` runs a tiny box on two packings, writes
/// one row per run (realizations.csv) and one per config (the mean), skips finished runs on a
/// second call (`--list` says `done`), and reruns them with `--force`.
#[test]
fn sweep_realizations_list_skip_and_force() {
    let d = project();
    let cfg = common::TINY_BOX;
    fs::create_dir_all(d.path().join("sims")).unwrap();
    fs::write(d.path().join("sims/PSS_Tref.toml"), cfg).unwrap();
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "sims/PSS_Tref.toml",
            "--seeds",
            "1-2",
            "--out",
            "runs",
            "--reports",
            "rep",
            "--no-dataset",
        ];
        args.extend_from_slice(extra);
        let out = riedel(d.path(), &args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let listed = String::from_utf8(sweep(&["--list"]).stdout).unwrap();
    assert_eq!(
        listed,
        "id,state,folder\nPSS_Tref/seed1,pending,runs/PSS_Tref/seed1\nPSS_Tref/seed2,pending,runs/PSS_Tref/seed2\n"
    );
    let first = String::from_utf8(sweep(&[]).stderr).unwrap();
    assert_eq!(first.matches(": simulate").count(), 2, "{first}");
    let summary = |s: u64| -> serde_json::Value {
        serde_json::from_str(
            &fs::read_to_string(d.path().join(format!("runs/PSS_Tref/seed{s}/summary.json")))
                .unwrap(),
        )
        .unwrap()
    };
    // two packings: other spheres
    assert_ne!(
        summary(1)["generated"]["porosity"],
        summary(2)["generated"]["porosity"]
    );
    let per_run = fs::read_to_string(d.path().join("rep/realizations.csv")).unwrap();
    assert_eq!(per_run.lines().count(), 3, "{per_run}");
    let table = fs::read_to_string(d.path().join("rep/table2_dem_vs_paper.csv")).unwrap();
    assert_eq!(table.lines().count(), 2, "one row per config: {table}");
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("realizations"), "2");
    assert_eq!(col("seed"), "");
    parse_svg(&d.path().join("rep/dem_standard/topview_PSS_Tref_seed2.svg"));
    // Every figure the sweep wrote (top views, Figures 7 and 8-a, the runs' own) is readable:
    // no text on another, none off the canvas.
    assert!(common::assert_figures_readable(d.path()) >= 6);
    let listed = String::from_utf8(sweep(&["--list"]).stdout).unwrap();
    assert_eq!(listed.matches(",done,").count(), 2, "{listed}");
    let again = String::from_utf8(sweep(&[]).stderr).unwrap();
    assert_eq!(again.matches(": measure again").count(), 2, "{again}");
    assert_eq!(
        fs::read_to_string(d.path().join("rep/table2_dem_vs_paper.csv")).unwrap(),
        table,
        "measured again to the same table"
    );
    let forced = String::from_utf8(sweep(&["--force"]).stderr).unwrap();
    assert_eq!(forced.matches(": simulate").count(), 2, "{forced}");
    // another config text makes the runs stale
    fs::write(
        d.path().join("sims/PSS_Tref.toml"),
        cfg.replace("offset_m = 0.2", "offset_m = 0.25"),
    )
    .unwrap();
    let listed = String::from_utf8(sweep(&["--list"]).stdout).unwrap();
    assert_eq!(listed.matches(",stale (hash ").count(), 2, "{listed}");
}
