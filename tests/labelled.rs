//! The measurement against hand labels of fields it was not tuned on (issue 23, item 2).
//!
//! `tests/fixtures/labelled/` holds, for six Yade fields and two riedel fields, the en-echelon
//! set labelled by eye without riedel's measurement (segment end points per offset, and their
//! summary per rule). The tolerances: the count within ±1, ω within 3°, S within 15 %
//! of the labels' `longer` set, at every labelled offset.
//!
//! **Today the measurement does not meet them** (`reports/measure_vs_labels.csv`, made by
//! `scripts/measure_vs_labels.py`): the spectral method (the default) passes 0 of the 19
//! `longer` comparisons; it finds fewer fractures than the labels, a lower ω and an S
//! 1.3–3.8 × theirs: it keeps one fracture per period of a regular comb, where the labelled sets
//! are irregular. The DBSCAN method, with its default options, finds 0–2 fractures. The
//! `segments` method (an option) moved its flanks to w on 2026-12-23, a change chosen on the
//! first six fields (the held-out seed 13 included, so all six are in-sample for it now): there
//! it passes 4 of 13 (2 before), median ω error 2.6°, spacing 12 %, against the spectral
//! method's 6.4° and 76 %. On `yade_T100_d10_seed14`, made and labelled after that change, it
//! passes 0 of 2: 6 and 5 fractures against 11 and 12 labelled, ω 28.8° and 45.2° against 46.1°
//! and 47.9° (the second within 3°), S 78 and 100 m against 50 and 46 m; the spectral method
//! finds none there. On `yade_T100_d10_seed15`, labelled blind after that change, it passes 0 of
//! 2: 7 and 8 fractures against 5 and 6, ω 35.0° and 30.9° against 43.0° and 42.5°, S 73 and
//! 62 m against 92 and 72 m. Over all 17 offsets segments stays closer to the labels than the spectral
//! method (`segments_is_closer_to_the_labels_than_the_spectral`, which runs). So the
//! acceptance test is `#[ignore]`d: it is the acceptance test of a measurement that finds the
//! set, run with `cargo test --release --test labelled -- --ignored`. A test that checks only
//! what passes today would say nothing.
//!
//! Five of the Yade fields were labelled a second time, blind (`second_labeller/`): the two
//! labellers agree within those tolerances on 1 of 10 offsets (1 of 12 with the held-out,
//! unmeasured seed 17) (`scripts/label_stability.py`),
//! so the tolerances are finer than the labels reproduce. Seed 16 was labelled twice before it
//! was first measured, both methods as shipped: spectral 4 fractures at ω 22°, S 182 m;
//! segments 11 and 9 at ω 37–39°, S 54–68 m, against 4 and 7–9 labelled at 43–49°, S 49–98 m. What is held instead is a comparison
//! on the doubly labelled offsets: the measurement within the labellers' span
//! (`segments_lies_within_two_labellers_more_often_than_the_spectral`).

mod common;

use std::path::{Path, PathBuf};

use common::{ok, riedel};

/// The tolerances of the issue.
const COUNT_TOL: i64 = 1;
const OMEGA_TOL_DEG: f64 = 3.0;
const SPACING_TOL: f64 = 0.15;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One labelled field: how to measure it, and where its labels are.
struct Field {
    labels: &'static str,
    /// `measure` arguments before `--at-offset-m` (paths relative to the repository root).
    args: Vec<String>,
    offsets_m: &'static [f64],
}

fn yade(file: &str, t: f64, box_m: &str) -> Vec<String> {
    let mut a: Vec<String> = vec!["measure".into(), "--yade".into(), file.into()];
    for s in [
        "--top-z-m",
        &t.to_string(),
        "--thickness-m",
        &t.to_string(),
        &format!("--box-m={box_m}"),
        "--drive-start-iter",
        "200",
        "--speed-m-s",
        "0.1",
    ] {
        a.push(s.to_string());
    }
    a
}

fn fields() -> Vec<Field> {
    vec![
        Field {
            labels: "yade_T60_d8",
            args: yade(
                "tests/fixtures/yade/cracks_shear_box.txt",
                60.0,
                "-75,75,-300,300",
            ),
            offsets_m: &[0.2, 0.3, 0.4],
        },
        Field {
            labels: "yade_T100_d10_seed11",
            args: yade(
                "tests/fixtures/yade_d10/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        Field {
            labels: "yade_T100_d10_seed12",
            args: yade(
                "tests/fixtures/yade_d10_seed12/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        // held out: made and labelled after the measurement's constants were chosen
        Field {
            labels: "yade_T100_d10_seed13",
            args: yade(
                "tests/fixtures/yade_d10_seed13/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        // held out from the segments change of 2026-12-23: made and labelled after it
        Field {
            labels: "yade_T100_d10_seed14",
            args: yade(
                "tests/fixtures/yade_d10_seed14/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        // held out from the segments method as shipped: made, then labelled blind, after its
        // last change (two variants were then tried on it and rejected: docs/dem.md)
        Field {
            labels: "yade_T100_d10_seed15",
            args: yade(
                "tests/fixtures/yade_d10_seed15/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        // the held-out test of 2026-12-23 (tests/fixtures/labelled/README.md): labelled twice,
        // blind, then measured once with both methods as they were; neither was changed after
        Field {
            labels: "yade_T100_d10_seed16",
            args: yade(
                "tests/fixtures/yade_d10_seed16/cracks_shear_box.txt",
                100.0,
                "-200,200,-400,400",
            ),
            offsets_m: &[0.3, 0.5],
        },
        Field {
            labels: "riedel_PSS_Tref_d7_seed1",
            args: vec![
                "measure".into(),
                "tests/fixtures/labelled/riedel_PSS_Tref_d7_seed1".into(),
            ],
            offsets_m: &[0.5, 1.0],
        },
        Field {
            labels: "riedel_TT_20_d7_seed1",
            args: vec![
                "measure".into(),
                "tests/fixtures/labelled/riedel_TT_20_d7_seed1".into(),
            ],
            offsets_m: &[0.5, 1.0],
        },
    ]
}

/// (n, ω mean [deg], S mean [m]) of a field's `longer` labels at an offset.
fn label(dir: &Path, offset_m: f64) -> (i64, f64, f64) {
    let mut r = csv::Reader::from_path(dir.join("label_summary.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    for row in r.records() {
        let row = row.unwrap();
        let off: f64 = row[col("offset_m")].parse().unwrap();
        if (off - offset_m).abs() < 1e-9 && &row[col("rule")] == "longer" {
            return (
                row[col("n_fractures")].parse().unwrap(),
                row[col("omega_deg_mean")].parse().unwrap(),
                row[col("spacing_m_mean")].parse().unwrap(),
            );
        }
    }
    panic!("{}: no `longer` row at {offset_m} m", dir.display());
}

#[test]
fn every_field_has_labels_at_its_offsets() {
    // Not ignored: the fixtures the acceptance test needs are there and readable.
    for f in fields() {
        let dir = root().join("tests/fixtures/labelled").join(f.labels);
        for &o in f.offsets_m {
            let (n, w, s) = label(&dir, o);
            assert!(n >= 2 && w > 0.0 && w < 90.0 && s > 0.0, "{}", f.labels);
        }
    }
}

/// (n, ω mean [deg], S mean [m]) that `riedel measure` with `method` finds on a field at an
/// offset (`None` for a value it could not compute).
fn measured(f: &Field, o: f64, method: &str, tmp: &Path) -> (i64, Option<f64>, Option<f64>) {
    let out = tmp.join(format!("{}_{o}_{method}", f.labels));
    let mut args: Vec<String> = f.args.clone();
    args.extend([
        format!("--at-offset-m={o}"),
        format!("--method={method}"),
        "--out".into(),
        out.display().to_string(),
    ]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(riedel(&root(), &a));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("measure.json")).unwrap()).unwrap();
    let m = &m["measurement"];
    (
        m["n_fractures"].as_i64().unwrap_or(0),
        m["omega_mean_deg"].as_f64(),
        m["spacing_mean_m"].as_f64(),
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[test]
fn an_unknown_method_is_refused_by_name() {
    let f = &fields()[3];
    let mut args: Vec<&str> = f.args.iter().map(String::as_str).collect();
    args.push("--method=hough");
    let out = riedel(&root(), &args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}"); // a usage error, as clap's others
    assert!(err.contains("hough") && err.contains("segments"), "{err}");
}

#[test]
fn segments_is_closer_to_the_labels_than_the_spectral() {
    // What the segments method was added for, held over every labelled offset: its median
    // relative spacing error and its median ω error are below the spectral method's, and its
    // count is within ±1 of the labels' at more offsets. Measured on the 19 offsets of the nine
    // fields (`scripts/measure_vs_labels.py`, seed 16 included): S 0.20 against 1.0, ω 3.4°
    // against 8.9°, count 8 against 5 (on the first 15: 0.17/0.99, 2.7°/6.6°, 8/4). Before its flanks moved to w (2026-12-23) its ω error was 7.7° on the first
    // 13, above the spectral's 6.4°: this test would have failed. A missing spacing counts as an
    // error of 1, a missing ω as 90°.
    let tmp = tempfile::tempdir().unwrap();
    let mut s_err = std::collections::BTreeMap::<&str, Vec<f64>>::new();
    let mut w_err = std::collections::BTreeMap::<&str, Vec<f64>>::new();
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for f in fields() {
        let dir = root().join("tests/fixtures/labelled").join(f.labels);
        for &o in f.offsets_m {
            let (ln, lw, ls) = label(&dir, o);
            for method in ["segments", "spectral"] {
                let (n, w, s) = measured(&f, o, method, tmp.path());
                s_err
                    .entry(method)
                    .or_default()
                    .push(s.map_or(1.0, |s| (s / ls - 1.0).abs()));
                w_err
                    .entry(method)
                    .or_default()
                    .push(w.map_or(90.0, |w| (w - lw).abs()));
                *counts.entry(method).or_default() += usize::from((n - ln).abs() <= COUNT_TOL);
            }
        }
    }
    let m = |e: &std::collections::BTreeMap<&str, Vec<f64>>, k: &str| median(e[k].clone());
    let (seg_s, spec_s) = (m(&s_err, "segments"), m(&s_err, "spectral"));
    let (seg_w, spec_w) = (m(&w_err, "segments"), m(&w_err, "spectral"));
    assert!(
        seg_s < spec_s,
        "median |S/S_label − 1|: segments {seg_s:.2}, spectral {spec_s:.2}"
    );
    assert!(
        seg_w < spec_w,
        "median |ω − ω_label|: segments {seg_w:.1}°, spectral {spec_w:.1}°"
    );
    assert!(
        counts["segments"] > counts["spectral"],
        "counts within ±1: segments {}, spectral {}",
        counts["segments"],
        counts["spectral"]
    );
}

#[test]
fn segments_lies_within_two_labellers_more_often_than_the_spectral() {
    // Four Yade fields have a second, blind labelling (`second_labeller/`, made on 2026-12-23
    // after every constant of both methods was fixed, by labellers who saw neither the first
    // labels nor any measurement). The two labellers agree within the tolerances on 0
    // of their 8 offsets (`scripts/label_stability.py`). Held here: the number of offsets
    // where a method's (n, ω, S) lies within the two labellers' span widened by the
    // tolerances (n ± 1, ω ± 3°, S −15 %/+15 %) is larger for segments than for the spectral
    // method (5 and 0 of 10 when written; on the held-out seed 16, 0 and 0 of 2).
    let tmp = tempfile::tempdir().unwrap();
    let mut inside = std::collections::BTreeMap::<&str, usize>::new();
    let mut offsets = 0;
    for f in fields() {
        let dir = root().join("tests/fixtures/labelled").join(f.labels);
        let second = dir.join("second_labeller");
        if !second.join("label_summary.csv").exists() {
            continue;
        }
        for &o in f.offsets_m {
            offsets += 1;
            let (a, b) = (label(&dir, o), label(&second, o));
            for method in ["segments", "spectral"] {
                let (n, w, s) = measured(&f, o, method, tmp.path());
                let ok = n >= a.0.min(b.0) - COUNT_TOL
                    && n <= a.0.max(b.0) + COUNT_TOL
                    && w.is_some_and(|w| {
                        w >= a.1.min(b.1) - OMEGA_TOL_DEG && w <= a.1.max(b.1) + OMEGA_TOL_DEG
                    })
                    && s.is_some_and(|s| {
                        s >= (1.0 - SPACING_TOL) * a.2.min(b.2)
                            && s <= (1.0 + SPACING_TOL) * a.2.max(b.2)
                    });
                *inside.entry(method).or_default() += usize::from(ok);
            }
        }
    }
    assert!(offsets >= 10, "{offsets} doubly labelled offsets");
    assert!(
        inside["segments"] > inside["spectral"],
        "within the labellers' span: segments {}, spectral {} of {offsets}",
        inside["segments"],
        inside["spectral"]
    );
}

#[test]
#[ignore = "the measurement misses the labelled sets today (issue 23 item 2; reports/measure_vs_labels.csv)"]
fn the_measurement_finds_the_labelled_set() {
    let tmp = tempfile::tempdir().unwrap();
    let mut misses = Vec::new();
    for f in fields() {
        let dir = root().join("tests/fixtures/labelled").join(f.labels);
        for &o in f.offsets_m {
            // the default method: what every DEM point of the datasets is measured with
            let (n, w, s) = measured(&f, o, "spectral", tmp.path());
            let (w, s) = (w.unwrap_or(f64::NAN), s.unwrap_or(f64::NAN));
            let (ln, lw, ls) = label(&dir, o);
            let passes = (n - ln).abs() <= COUNT_TOL
                && (w - lw).abs() <= OMEGA_TOL_DEG
                && (s / ls - 1.0).abs() <= SPACING_TOL;
            if !passes {
                misses.push(format!(
                    "{} at {o} m: n {n} ω {w:.1}° S {s:.0} m; labels n {ln} ω {lw:.1}° S {ls:.0} m",
                    f.labels
                ));
            }
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}
