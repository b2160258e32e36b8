//! Helpers shared by the integration tests that drive the `riedel` binary.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A shear box of a few thousand spheres that runs in seconds (5 diameters across T).
pub const TINY_BOX: &str = r#"
[packing.shear_box]
length_m = 300.0
width_over_length = 0.5
t_ref_over_length = 0.2
diameters_across_t = 5
seed = 3
[experiment]
kind = "shear_box"
mode = "pss"
offset_m = 0.2
settle_steps = 200
progress_every_m = 0.05
"#;

/// The binary, with the environment that could change its behaviour removed.
pub fn command(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_riedel"));
    c.args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .env_remove("SLURM_ARRAY_JOB_ID")
        .env_remove("SLURM_ARRAY_TASK_ID");
    c
}

/// Run the binary in `dir` and wait.
pub fn riedel(dir: &Path, args: &[&str]) -> Output {
    command(dir, args).output().unwrap()
}

/// Assert success; (stdout, stderr).
pub fn ok(out: Output) -> (String, String) {
    let (o, e) = (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    );
    assert!(out.status.success(), "{o}\n{e}");
    (o, e)
}

/// Assert exit status 1 (an error, not a panic or an abort); stderr.
pub fn fails(out: Output) -> String {
    let e = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}\n{e}",
        String::from_utf8_lossy(&out.stdout)
    );
    e
}

/// Run the binary in `dir` with its stdout a pipe whose reader is gone before the first write
/// (as `riedel … | true`); the exit code and stderr.
pub fn closed_stdout(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let mut child = command(dir, args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// Every file under `dir` (relative path → bytes), sorted.
pub fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = fs::read_dir(&d) else { continue };
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(rel, fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// The files present in one of two file sets and not the same in the other (names only),
/// sorted and without repeats.
pub fn differing<'a, V: PartialEq>(
    a: &'a BTreeMap<String, V>,
    b: &'a BTreeMap<String, V>,
) -> Vec<&'a String> {
    let mut v: Vec<&String> = a
        .keys()
        .chain(b.keys())
        .filter(|k| a.get(*k) != b.get(*k))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Every SVG under `dir`: no two texts overlap and none leaves the canvas
/// (`riedel::report::svg::text_problems`); the number of figures checked.
pub fn assert_figures_readable(dir: &Path) -> usize {
    let mut n = 0;
    let mut problems = Vec::new();
    for (rel, bytes) in files(dir) {
        if !rel.ends_with(".svg") {
            continue;
        }
        n += 1;
        let svg = String::from_utf8(bytes).unwrap();
        for p in riedel::report::svg::text_problems(&svg) {
            problems.push(format!("{rel}: {p}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    n
}

/// Every SVG under `dir` passes every check a referee makes
/// (`riedel::report::svg::figure_problems`: no overlap, nothing off the canvas, no duplicate or
/// touching tick labels, no all-".0" axis, no label cut without "…" and its brackets closed, no
/// unit in parentheses); the number of figures checked. For figures this build wrote (the
/// shipped `reports/` may predate a check: see [`assert_figures_readable`]).
pub fn assert_figures_pass(dir: &Path) -> usize {
    let mut n = 0;
    let mut problems = Vec::new();
    for (rel, bytes) in files(dir) {
        if !rel.ends_with(".svg") {
            continue;
        }
        n += 1;
        let svg = String::from_utf8(bytes).unwrap();
        for p in riedel::report::svg::figure_problems(&svg) {
            problems.push(format!("{rel}: {p}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    n
}

/// One figure passes `figure_problems`, and, with `panels` > 1, carries the panel letters
/// (a), (b), … once each; kept under `$RIEDEL_FIGURES_OUT/name` when that variable is set (to
/// look at what the tests draw: `rsvg-convert -w 1400 X.svg -o X.png`).
pub fn assert_figure_passes(name: &str, svg: &str, panels: usize) {
    keep_figure(name, svg);
    let mut p = riedel::report::svg::figure_problems(svg);
    if panels > 1 {
        p.extend(riedel::report::svg::panel_letter_problems(svg, panels));
    }
    assert!(p.is_empty(), "{name}:\n{}", p.join("\n"));
}

/// Write `svg` to `$RIEDEL_FIGURES_OUT/name` when that variable is set.
pub fn keep_figure(name: &str, svg: &str) {
    if let Some(dir) = std::env::var_os("RIEDEL_FIGURES_OUT") {
        let dir = PathBuf::from(dir);
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join(name), svg).unwrap();
    }
}
