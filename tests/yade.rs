//! `riedel measure --yade` on a crack file written by Yade 2023.02a itself (issue 12, item 6):
//! `tests/fixtures/yade/` holds the run of `sims/yade/shear_box_jcfpm.py` on the packing of
//! `sims/yade/yade_box.toml` (its README says how it was made). The cut by iteration and the cut
//! by offset select the same cracks; a box turned so that its fault runs along x and moved off
//! the origin measures as the original; the file's own crack count and riedel's on the same
//! packing and protocol agree.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{ok, riedel};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/yade")
        .join(name)
}

fn summary() -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(fixture("summary.json")).unwrap()).unwrap()
}

/// `measure --yade FILE` with the fixture's box, plus `extra`; the measure.json it writes.
fn measure(dir: &Path, file: &Path, box_m: &str, extra: &[&str]) -> serde_json::Value {
    let s = summary();
    let (top, t) = (
        s["top_z_m"].as_f64().unwrap(),
        s["thickness_m"].as_f64().unwrap(),
    );
    let out = dir.join(format!("m{}", fs::read_dir(dir).unwrap().count()));
    let mut args = vec![
        "measure".to_string(),
        "--yade".into(),
        file.display().to_string(),
        "--top-z-m".into(),
        top.to_string(),
        "--thickness-m".into(),
        t.to_string(),
        format!("--box-m={box_m}"),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(riedel(dir, &a));
    serde_json::from_str(&fs::read_to_string(out.join("measure.json")).unwrap()).unwrap()
}

fn fixture_box() -> String {
    let s = summary();
    let (lo, hi) = (&s["lower_m"], &s["upper_m"]);
    format!("{},{},{},{}", lo[0], hi[0], lo[1], hi[1])
}

/// Rows of the file (header excluded), split on whitespace.
fn rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(String::from).collect())
        .collect()
}

#[test]
fn cut_by_iteration_and_cut_by_offset_select_the_same_cracks() {
    let d = tempfile::tempdir().unwrap();
    let s = summary();
    let (i0, dt, v) = (
        s["drive_start_iter"].as_u64().unwrap(),
        s["dt_s"].as_f64().unwrap(),
        s["speed_m_s"].as_f64().unwrap(),
    );
    let at = 0.3;
    let n_iter = i0 + (at / (2.0 * v * dt)).floor() as u64;
    let text = fs::read_to_string(fixture("cracks_shear_box.txt")).unwrap();
    let expected = rows(&text)
        .iter()
        .filter(|r| r[0].parse::<u64>().unwrap() <= n_iter)
        .count();
    let by_iter = measure(
        d.path(),
        &fixture("cracks_shear_box.txt"),
        &fixture_box(),
        &["--until-iter", &n_iter.to_string()],
    );
    let by_offset = measure(
        d.path(),
        &fixture("cracks_shear_box.txt"),
        &fixture_box(),
        &[
            "--drive-start-iter",
            &i0.to_string(),
            "--speed-m-s",
            &v.to_string(),
            "--at-offset-m",
            &at.to_string(),
        ],
    );
    assert_eq!(
        by_iter["n_cracks_until"].as_u64().unwrap() as usize,
        expected
    );
    assert_eq!(
        by_offset["n_cracks_until"].as_u64().unwrap() as usize,
        expected
    );
    assert!(expected > 100 && expected < rows(&text).len(), "{expected}");
    assert_eq!(by_iter["measurement"], by_offset["measurement"]);
    // Yade's dt given explicitly: the same cut as the one read from the file's time/iter.
    let by_dt = measure(
        d.path(),
        &fixture("cracks_shear_box.txt"),
        &fixture_box(),
        &[
            "--drive-start-iter",
            &i0.to_string(),
            "--speed-m-s",
            &v.to_string(),
            "--at-offset-m",
            &at.to_string(),
            "--dt-s",
            &dt.to_string(),
        ],
    );
    assert_eq!(by_dt["n_cracks_until"], by_offset["n_cracks_until"]);
    assert_eq!(by_dt["measurement"], by_offset["measurement"]);
    assert!((by_offset["at_offset_m"].as_f64().unwrap() - at).abs() < 1e-12);
}

#[test]
fn a_box_along_x_off_the_origin_measures_as_the_original() {
    let d = tempfile::tempdir().unwrap();
    let text = fs::read_to_string(fixture("cracks_shear_box.txt")).unwrap();
    let header = text.lines().next().unwrap();
    let col = |name: &str| header.split_whitespace().position(|c| c == name).unwrap();
    let (p0, p1, n0, n1) = (col("p0"), col("p1"), col("norm0"), col("norm1"));
    // The inverse of riedel's turn: x = y' + ox, y = −x' + oy; n likewise.
    let (ox, oy) = (500.0, -300.0);
    let mut turned = String::from(header);
    turned.push('\n');
    for r in rows(&text) {
        let f = |k: usize| r[k].parse::<f64>().unwrap();
        let mut r2 = r.clone();
        r2[p0] = (f(p1) + ox).to_string();
        r2[p1] = (-f(p0) + oy).to_string();
        r2[n0] = f(n1).to_string();
        r2[n1] = (-f(n0)).to_string();
        turned.push_str(&r2.join(" "));
        turned.push('\n');
    }
    let file = d.path().join("turned.txt");
    fs::write(&file, turned).unwrap();
    let a = measure(
        d.path(),
        &fixture("cracks_shear_box.txt"),
        &fixture_box(),
        &[],
    );
    let b = measure(
        d.path(),
        &file,
        &fixture_box(),
        &[
            "--fault-axis",
            "x",
            "--origin-x-m",
            &ox.to_string(),
            "--origin-y-m",
            &oy.to_string(),
        ],
    );
    let (ma, mb) = (&a["measurement"], &b["measurement"]);
    for k in [
        "n_cracks_used",
        "n_fractures",
        "n_positive",
        "n_negative",
        "n_spacings",
    ] {
        assert_eq!(ma[k], mb[k], "{k}");
    }
    assert!(ma["n_fractures"].as_u64().unwrap() >= 2, "{ma}");
    for k in ["omega_mean_deg", "spacing_mean_m"] {
        let (x, y) = (ma[k].as_f64().unwrap(), mb[k].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-6 * x.abs(), "{k}: {x} vs {y}");
    }
}

#[test]
fn yade_and_riedel_break_as_many_bonds_on_the_same_packing() {
    // riedel's run of the fixture's box: the same packing file, protocol and offset.
    let d = tempfile::tempdir().unwrap();
    let s = summary();
    let offset = s["offset_m"].as_f64().unwrap();
    fs::copy(fixture("packing.csv"), d.path().join("packing.csv")).unwrap();
    let cfg = format!(
        "[packing]\nfile = \"packing.csv\"\n[time]\ngravity_m_s2 = [0.0, 0.0, -10.0]\n[experiment]\nkind = \"shear_box\"\nmode = \"pss\"\noffset_m = {offset}\nsettle_steps = 200\n"
    );
    fs::write(d.path().join("box.toml"), cfg).unwrap();
    ok(riedel(
        d.path(),
        &["sim", "box.toml", "--out", "run", "--no-dataset", "--quiet"],
    ));
    let run: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("run/summary.json")).unwrap())
            .unwrap();
    assert_eq!(run["bonds"], s["bonds"], "bonds at set-up");
    assert_eq!(
        run["setup"]["notch_bonds_cut"], s["notch_bonds_cut"],
        "notch"
    );
    assert_eq!(run["steps"], s["steps"], "steps");
    let ours = (run["result"]["cracks_tensile"].as_u64().unwrap()
        + run["result"]["cracks_shear"].as_u64().unwrap()) as f64;
    let text = fs::read_to_string(fixture("cracks_shear_box.txt")).unwrap();
    let yade = rows(&text).len() as f64;
    assert!(
        (ours - yade).abs() <= 0.10 * yade,
        "riedel {ours} cracks, Yade {yade}"
    );
}

#[test]
fn bad_yade_options_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = fixture("cracks_shear_box.txt").display().to_string();
    let e = riedel(
        d.path(),
        &[
            "measure",
            "--yade",
            &f,
            "--top-z-m",
            "60",
            "--thickness-m",
            "60",
            "--box-m=1,2,3",
        ],
    );
    assert_eq!(e.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&e.stderr).contains("--box-m"));
    // A DBSCAN option with the spectral method: measured, with a warning that it is ignored.
    let w = riedel(
        d.path(),
        &[
            "measure",
            "--yade",
            &f,
            "--top-z-m",
            "60",
            "--thickness-m",
            "60",
            "--link-m",
            "10",
            "--until-iter",
            "600",
            "--out",
            "w",
        ],
    );
    let err = String::from_utf8_lossy(&w.stderr);
    assert!(w.status.success(), "{err}");
    assert!(
        err.contains("warning: --link-m") && err.contains("ignores"),
        "{err}"
    );
    let e = riedel(d.path(), &["measure", "--until-iter", "5"]);
    assert_eq!(e.status.code(), Some(2), "--until-iter without --yade");
    let e = riedel(
        d.path(),
        &[
            "measure",
            "--yade",
            &f,
            "--top-z-m",
            "60",
            "--thickness-m",
            "60",
            "--drive-start-iter",
            "200",
            "--speed-m-s=-1",
            "--at-offset-m",
            "0.3",
        ],
    );
    assert_eq!(e.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&e.stderr).contains("--speed-m-s"));
}
