//! Progress for batch logs (issue 14, item 3): with stderr not a terminal, `riedel sim` writes a
//! plain line every `--progress-every-s` seconds (step, offset, cracks, elapsed, ETA) and one line
//! per stage while it generates a packing; `--quiet` silences both.

mod common;

use std::fs;

use common::{TINY_BOX, ok, riedel};

#[test]
fn a_batch_log_gets_plain_progress_lines_and_packing_stages() {
    let d = tempfile::tempdir().unwrap();
    fs::write(
        d.path().join("box.toml"),
        TINY_BOX.replace("offset_m = 0.2", "offset_m = 0.6"),
    )
    .unwrap();
    let (_, e) = ok(riedel(
        d.path(),
        &[
            "sim",
            "box.toml",
            "--out",
            "a",
            "--no-dataset",
            "--progress-every-s",
            "0.05",
        ],
    ));
    let lines: Vec<&str> = e.lines().filter(|l| l.contains(": step ")).collect();
    assert!(!lines.is_empty(), "no progress line:\n{e}");
    for l in &lines {
        assert!(
            l.contains("offset") && l.contains("cracks") && l.contains("eta"),
            "{l}"
        );
    }
    assert!(
        e.contains("packing stage 1 of"),
        "no packing progress:\n{e}"
    );
    // A second run reads the cached packing: no stage lines; --quiet: no progress at all.
    let (_, e) = ok(riedel(
        d.path(),
        &[
            "sim",
            "box.toml",
            "--out",
            "b",
            "--progress-every-s",
            "0.05",
            "--quiet",
        ],
    ));
    assert!(
        !e.contains(": step ") && !e.contains("packing stage"),
        "{e}"
    );
    // No dataset is written unless --add-to-dataset asks for it.
    assert!(
        !d.path().join("datasets").exists(),
        "a dataset was written unasked"
    );
    let bad = riedel(d.path(), &["sim", "box.toml", "--progress-every-s=-1"]);
    assert_eq!(bad.status.code(), Some(2));
}
