//! The committed reports are this build's (issue 26: "`git status` is clean after `cargo run
//! --release -- report` on a fresh clone").
//!
//! `riedel report`, run with its defaults on a copy of what it reads (`datasets/`, `sims/quick/`),
//! must write every file of `reports/` and `fits/` byte for byte as committed. Only
//! `manifest_report.json` may differ, and only in the command line it records (`--root`); the
//! hashes it lists are those of the files compared here. A change that moves a number, a figure
//! or a column of the main job fails here until the report is regenerated and committed.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{ok, riedel};

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            fs::copy(&p, &dest).unwrap();
        }
    }
}

fn files_under(dir: &Path, root: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, root, out);
        } else {
            out.push(p.strip_prefix(root).unwrap().to_path_buf());
        }
    }
}

#[test]
fn the_main_job_rewrites_no_committed_file() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(&repo.join("datasets"), &tmp.path().join("datasets"));
    copy_dir(&repo.join("sims/quick"), &tmp.path().join("sims/quick"));
    let root = tmp.path().display().to_string();
    ok(riedel(repo, &["report", "--root", &root, "--quiet"]));
    let mut written = Vec::new();
    for d in ["reports", "fits"] {
        files_under(&tmp.path().join(d), tmp.path(), &mut written);
    }
    assert!(written.len() >= 30, "{written:?}");
    let mut differ = Vec::new();
    for f in &written {
        if f.ends_with("manifest_report.json") {
            continue;
        }
        let new = fs::read(tmp.path().join(f)).unwrap();
        match fs::read(repo.join(f)) {
            Ok(old) if old == new => {}
            Ok(_) => differ.push(format!("{} differs", f.display())),
            Err(_) => differ.push(format!("{} is not committed", f.display())),
        }
    }
    assert!(
        differ.is_empty(),
        "the shipped report is not this build's (run `cargo run --release -- report` and commit):\n{}",
        differ.join("\n")
    );
}

/// `reports/bodies/systems.csv` (issue 24) puts every line of evidence on a body's system side
/// by side; each of its numbers is the one of the table it comes from: the published law's and
/// the refit's `thickness.csv`, the body law's and the pooled material law's
/// `bodies/<law>/thickness.csv` (the interval, or empty with the same reason as there), and
/// `self_consistent.csv`. The committed files are this build's (the test above), so a join that
/// took a value from the wrong table or law fails here.
#[test]
fn the_bodies_systems_table_repeats_each_source_table() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |rel: &str| -> Vec<std::collections::HashMap<String, String>> {
        let mut r = csv::Reader::from_path(repo.join(rel)).unwrap();
        let h = r.headers().unwrap().clone();
        r.records()
            .map(|x| {
                let x = x.unwrap();
                h.iter()
                    .zip(x.iter())
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect()
            })
            .collect()
    };
    let by_id = |rows: &[std::collections::HashMap<String, String>], id: &str, key: &str| {
        rows.iter().find(|r| r["id"] == id).map(|r| r[key].clone())
    };
    let systems = read("reports/bodies/systems.csv");
    assert!(systems.len() >= 13, "{}", systems.len());
    let published = read("reports/thickness.csv");
    let refit = read("reports/refit/thickness.csv");
    let sc = read("reports/bodies/self_consistent.csv");
    let mut used = 0;
    for s in &systems {
        let id = s["id"].as_str();
        for (table, pre) in [(&published, "published"), (&refit, "refit")] {
            assert_eq!(
                by_id(table, id, "interval_lo_m").unwrap_or_default(),
                s[&format!("{pre}_lo_m")],
                "{id} {pre}"
            );
        }
        assert_eq!(
            by_id(&sc, id, "t_lo_m").unwrap_or_default(),
            s["self_consistent_lo_m"],
            "{id}"
        );
        for pre in ["body_law", "material_law"] {
            let law = &s[pre];
            if law == "none" {
                assert!(s[&format!("{pre}_lo_m")].is_empty(), "{id} {pre}");
                assert!(!s[&format!("{pre}_note")].is_empty(), "{id} {pre}");
                continue;
            }
            used += 1;
            let dir = law.strip_suffix("/body_law.json").unwrap();
            let t = read(&format!("reports/{dir}/thickness.csv"));
            assert_eq!(by_id(&t, id, "law").as_deref(), Some(law.as_str()), "{id}");
            assert_eq!(
                by_id(&t, id, "interval_lo_m").unwrap(),
                s[&format!("{pre}_lo_m")],
                "{id} {pre}"
            );
            assert_eq!(
                by_id(&t, id, "not_inverted").unwrap(),
                s[&format!("{pre}_note")],
                "{id} {pre}"
            );
        }
    }
    assert!(used >= 4, "{used}");
}
