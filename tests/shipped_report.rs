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
