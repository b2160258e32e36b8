//! The `riedel` binary run in a temporary project directory.

use std::fs;
use std::path::Path;
use std::process::Command;

fn riedel(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_riedel"))
        .args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .unwrap()
}

fn project() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    fs::create_dir_all(d.path().join("datasets")).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    for f in fs::read_dir(&src).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|x| x == "csv") {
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
            "fits/t.json",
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
    assert!((j["rss"].as_f64().unwrap() - 0.632004).abs() < 1e-5);
    assert!(j["rmse"].is_f64());
    assert_eq!(j["n_points"], 10);
    assert_eq!(j["converged"], true);
    assert!(j["iterations"].as_u64().unwrap() > 0);
    assert_eq!(j["bootstrap"]["replicates"], 200);
    assert_eq!(j["bootstrap"]["seed"], 7);
    assert!(j["bootstrap"]["failed"].is_u64());
    assert!(
        j["datasets"][0]
            .as_str()
            .unwrap()
            .ends_with("dem_donze2021_table2.csv")
    );
    let csv = fs::read_to_string(d.path().join("fits/t_bootstrap.csv")).unwrap();
    assert_eq!(csv.lines().count(), 201);
    assert!(csv.starts_with("replicate,a,b,c,d,rss,converged,at_edge,iterations"));
    parse_svg(&d.path().join("reports/fig8_fit.svg"));
}

#[test]
fn fit_is_identical_for_one_and_two_threads() {
    let d = project();
    let run = |threads: &str, out: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_riedel"))
            .args(["fit", "--bootstrap", "300", "--quiet", "--out", out])
            .current_dir(d.path())
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success());
        fs::read_to_string(d.path().join(out)).unwrap()
    };
    let one = run("1", "fits/one.json");
    let two = run("2", "fits/two.json");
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
        "reports/notes.md",
        "fits/default.json",
        "fits/default_bootstrap.csv",
    ] {
        assert!(d.path().join(f).exists(), "{f} missing");
    }
    parse_svg(&d.path().join("reports/fig8_fit.svg"));
    let summary = fs::read_to_string(d.path().join("reports/fit_summary.csv")).unwrap();
    assert!(
        summary
            .lines()
            .any(|l| l.starts_with("published,a,1.2,1.2"))
    );
    assert_eq!(
        summary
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
                "--bootstrap",
                "0",
                "--quiet",
                "--out",
                "fits/keep.json"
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
            "fit",
            "--data",
            "bad.csv",
            "--quiet",
            "--out",
            "fits/keep.json",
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

#[test]
fn digitised_sidecar_is_picked_up_by_default() {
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
    let out = riedel(
        d.path(),
        &["fit", "--bootstrap", "0", "--quiet", "--out", "fits/x.json"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("fits/x.json")).unwrap()).unwrap();
    assert_eq!(j["n_points"], 12);
}
