//! Checkpoint and resume of `riedel sim` (issue 12, item 5): a run stopped by Ctrl-C (exit 130)
//! or killed with SIGKILL continues with `--resume` and ends with the files of the run that was
//! never interrupted, byte for byte (summary.json's timing fields aside), whatever the thread
//! counts before and after; a checkpoint of another config, a damaged one, or none at all is
//! refused with a message that says which.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

use common::{TINY_BOX, command, differing, files, ok, riedel};

/// The tiny box driven further, so that a run lasts long enough to be interrupted.
fn config(offset_m: f64) -> String {
    TINY_BOX.replace("offset_m = 0.2", &format!("offset_m = {offset_m}"))
}

fn project(offset_m: f64) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("box.toml"), config(offset_m)).unwrap();
    d
}

/// The run's files as a reader compares them: summary.json without the fields that time the
/// run (wall and CPU time, threads), no manifest (it records the command line), no checkpoint.
fn comparable(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut f = files(out);
    f.remove("manifest_sim.json");
    assert!(
        !f.contains_key("checkpoint.bin"),
        "checkpoint left after the end"
    );
    let s = f.get_mut("summary.json").expect("summary.json");
    let mut v: serde_json::Value = serde_json::from_slice(s).unwrap();
    let stats = v.as_object_mut().unwrap(); // the run's figures are flattened into the top level
    for k in [
        "wall_s",
        "cpu_s",
        "ns_per_bond_step",
        "cpu_ns_per_bond_step",
        "threads",
        "stage_s",
    ] {
        assert!(stats.remove(k).is_some(), "no {k} in summary.json");
    }
    *s = serde_json::to_vec_pretty(&v).unwrap();
    f
}

/// The two file sets are equal; else name the files that differ (not their bytes).
fn same(got: &BTreeMap<String, Vec<u8>>, want: &BTreeMap<String, Vec<u8>>, what: &str) {
    let differ = differing(got, want);
    assert!(
        differ.is_empty(),
        "{what}: files differ from the uninterrupted run: {differ:?}"
    );
}

/// Send `sig` (`-INT`, `-TERM`) to a running child with kill(1).
fn signal(child: &std::process::Child, sig: &str) {
    let pid = child.id().to_string();
    let ok = std::process::Command::new("kill")
        .args([sig, &pid])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} {pid}");
}

fn no_staging_left(dir: &Path) {
    for e in fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !name.starts_with(".riedel-") && !name.contains(".tmp"),
            "{name} left in {}",
            dir.display()
        );
    }
}

/// Start `riedel sim` on box.toml into `out`, checkpointing every `every` steps; wait until a
/// checkpoint exists, and then `extra` longer.
fn start_and_wait_for_checkpoint(
    d: &Path,
    out: &str,
    threads: &str,
    every: &str,
    extra: Duration,
) -> std::process::Child {
    let mut child = command(
        d,
        &[
            "sim",
            "box.toml",
            "--out",
            out,
            "--no-dataset",
            "--threads",
            threads,
            "--checkpoint-every-steps",
            every,
            "--quiet",
        ],
    )
    .stderr(std::process::Stdio::piped())
    .spawn()
    .unwrap();
    wait_for_checkpoint(&mut child, &d.join(out).join("checkpoint.bin"));
    std::thread::sleep(extra);
    child
}

/// Wait until `ck` exists; fail if the child ends first or after 300 s.
fn wait_for_checkpoint(child: &mut std::process::Child, ck: &Path) {
    let t0 = Instant::now();
    while !ck.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(t0.elapsed() < Duration::from_secs(300), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn ctrl_c_checkpoints_exits_130_and_resume_matches_the_uninterrupted_run() {
    let d = project(0.6);
    ok(riedel(
        d.path(),
        &[
            "sim",
            "box.toml",
            "--out",
            "a",
            "--no-dataset",
            "--threads",
            "1",
            "--quiet",
        ],
    ));
    let child = start_and_wait_for_checkpoint(d.path(), "b", "2", "40", Duration::ZERO);
    signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("--resume") && err.contains("checkpoint"),
        "{err}"
    );
    // Interrupted: no result files, only the checkpoint, no staging.
    let left: Vec<String> = files(&d.path().join("b")).into_keys().collect();
    assert_eq!(left, ["checkpoint.bin"], "after Ctrl-C");
    no_staging_left(&d.path().join("b"));
    let (_, e) = ok(riedel(
        d.path(),
        &[
            "sim",
            "box.toml",
            "--out",
            "b",
            "--no-dataset",
            "--threads",
            "1",
            "--resume",
        ],
    ));
    assert!(e.contains("continuing from"), "{e}");
    same(
        &comparable(&d.path().join("b")),
        &comparable(&d.path().join("a")),
        "resumed after Ctrl-C",
    );
    no_staging_left(&d.path().join("b"));
}

#[test]
fn sigkill_at_random_moments_then_resume_matches_at_1_and_2_threads() {
    let d = project(0.4);
    ok(riedel(
        d.path(),
        &[
            "sim",
            "box.toml",
            "--out",
            "a",
            "--no-dataset",
            "--threads",
            "2",
            "--quiet",
        ],
    ));
    let reference = comparable(&d.path().join("a"));
    // Kill after the first checkpoint plus 0, 40 and 90 ms; resume at the other thread count.
    for (k, (extra_ms, before, after)) in [(0, "1", "2"), (40, "2", "1"), (90, "1", "1")]
        .into_iter()
        .enumerate()
    {
        let out = format!("k{k}");
        let mut child = start_and_wait_for_checkpoint(
            d.path(),
            &out,
            before,
            "25",
            Duration::from_millis(extra_ms),
        );
        child.kill().unwrap();
        let status = child.wait().unwrap();
        let dir = d.path().join(&out);
        if status.success() {
            // Finished before the kill: nothing to resume, but the result must still be right.
            same(
                &comparable(&dir),
                &reference,
                &format!("kill {k}: finished run"),
            );
            continue;
        }
        assert!(
            !dir.join("summary.json").exists(),
            "kill {k}: a result appeared before the run's end"
        );
        ok(riedel(
            d.path(),
            &[
                "sim",
                "box.toml",
                "--out",
                &out,
                "--no-dataset",
                "--threads",
                after,
                "--resume",
                "--quiet",
            ],
        ));
        same(
            &comparable(&dir),
            &reference,
            &format!("kill {k}: resumed run"),
        );
        no_staging_left(&dir);
    }
}

#[test]
fn resume_refuses_another_config_a_damaged_checkpoint_and_none() {
    let d = project(0.6);
    let e = riedel(
        d.path(),
        &["sim", "box.toml", "--out", "b", "--no-dataset", "--resume"],
    );
    assert_eq!(e.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&e.stderr).contains("no checkpoint"));
    let mut child = start_and_wait_for_checkpoint(d.path(), "b", "2", "40", Duration::ZERO);
    child.kill().unwrap();
    child.wait().unwrap();
    let ck = d.path().join("b/checkpoint.bin");
    assert!(ck.exists());
    // Another config (a longer offset): refused, the checkpoint kept.
    fs::write(d.path().join("box.toml"), config(0.7)).unwrap();
    let e = riedel(
        d.path(),
        &["sim", "box.toml", "--out", "b", "--no-dataset", "--resume"],
    );
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(1), "{err}");
    assert!(
        err.contains("another run") && err.contains("checkpoint.bin"),
        "{err}"
    );
    assert!(ck.exists());
    // Damaged (cut in half): refused, naming the file.
    fs::write(d.path().join("box.toml"), config(0.6)).unwrap();
    let bytes = fs::read(&ck).unwrap();
    fs::write(&ck, &bytes[..bytes.len() / 2]).unwrap();
    let e = riedel(
        d.path(),
        &["sim", "box.toml", "--out", "b", "--no-dataset", "--resume"],
    );
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(1), "{err}");
    assert!(
        err.contains("corrupt checkpoint") && err.contains("checkpoint.bin"),
        "{err}"
    );
    // Not a checkpoint at all.
    fs::write(&ck, b"hello").unwrap();
    let e = riedel(
        d.path(),
        &["sim", "box.toml", "--out", "b", "--no-dataset", "--resume"],
    );
    assert!(String::from_utf8_lossy(&e.stderr).contains("not a riedel checkpoint"));
}

#[test]
fn sigterm_checkpoints_and_exits_143() {
    let d = project(0.6);
    let child = start_and_wait_for_checkpoint(d.path(), "b", "2", "40", Duration::ZERO);
    signal(&child, "-TERM");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(err.contains("SIGTERM") && err.contains("--resume"), "{err}");
    assert!(d.path().join("b/checkpoint.bin").exists());
}

#[test]
fn a_sweep_run_again_continues_a_killed_run_from_its_checkpoint() {
    let d = project(0.4);
    let sweep = |root: &str, extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "box.toml",
            "--seeds",
            "1",
            "--out",
            root,
            "--reports",
            "rep",
            "--no-dataset",
            "--threads",
            "2",
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let args_of = |v: &[String]| v.to_vec();
    let reference = args_of(&sweep("ref", &["--quiet"]));
    ok(riedel(
        d.path(),
        &reference.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let killed = sweep("runs", &["--checkpoint-every-steps", "25", "--quiet"]);
    let mut child = command(
        d.path(),
        &killed.iter().map(String::as_str).collect::<Vec<_>>(),
    )
    .spawn()
    .unwrap();
    let ck = d.path().join("runs/box/seed1/checkpoint.bin");
    wait_for_checkpoint(&mut child, &ck);
    child.kill().unwrap();
    child.wait().unwrap();
    let again = sweep("runs", &[]);
    let (_, e) = ok(riedel(
        d.path(),
        &again.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    assert!(e.contains("continuing from"), "{e}");
    same(
        &comparable(&d.path().join("runs/box/seed1")),
        &comparable(&d.path().join("ref/box/seed1")),
        "the sweep's resumed run",
    );
}

/// Issue 27: a checkpoint carries the SHA-256 of its payload. Before, 7 of 12 single-bit flips
/// resumed with exit 0 and different cracks and one panicked; now every flip (12 bits spread
/// over the file) is refused with exit 1, by `sim --resume` and by a sweep (which only starts
/// again from step 0 for a checkpoint of another run), and the file is kept as it was.
#[test]
fn every_flipped_bit_of_a_checkpoint_is_refused_and_the_file_kept() {
    let d = project(0.6);
    let child = start_and_wait_for_checkpoint(d.path(), "b", "2", "40", Duration::ZERO);
    signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let ck = d.path().join("b/checkpoint.bin");
    let good = fs::read(&ck).unwrap();
    for k in 0..12usize {
        let at = k * (good.len() - 1) / 11;
        let mut bad = good.clone();
        bad[at] ^= 1 << (k % 8);
        fs::write(&ck, &bad).unwrap();
        let e = riedel(
            d.path(),
            &["sim", "box.toml", "--out", "b", "--no-dataset", "--resume"],
        );
        let err = String::from_utf8_lossy(&e.stderr);
        assert_eq!(e.status.code(), Some(1), "bit {k} at byte {at}: {err}");
        assert!(
            err.contains("corrupt checkpoint") && err.contains("checkpoint.bin"),
            "bit {k} at byte {at}: {err}"
        );
        assert_eq!(
            fs::read(&ck).unwrap(),
            bad,
            "bit {k}: the file was not kept"
        );
    }
    // A sweep meets the same refusal (its run folder is OUT/<stem>/seed<N>).
    let run = d.path().join("sw/box/seed1");
    fs::create_dir_all(&run).unwrap();
    let mut bad = good.clone();
    bad[good.len() / 2] ^= 4;
    fs::write(run.join("checkpoint.bin"), &bad).unwrap();
    let e = riedel(
        d.path(),
        &[
            "sweep",
            "box.toml",
            "--seeds",
            "1",
            "--out",
            "sw",
            "--reports",
            "rep",
            "--quiet",
        ],
    );
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(1), "{err}");
    assert!(err.contains("corrupt checkpoint"), "{err}");
    assert_eq!(fs::read(run.join("checkpoint.bin")).unwrap(), bad);
}

/// Issue 27: SIGINT or SIGTERM during the measurement after the last step was ignored. Now the
/// run stops with 130/143, its last step's checkpoint on disk and nothing else in place, and
/// `--resume` measures it without stepping again: the same files as a run never interrupted.
#[test]
fn a_signal_during_the_measurement_stops_the_run_and_resume_finishes_it() {
    use std::io::BufRead as _;
    // A fine strike grid makes the measurement last seconds on the tiny box.
    let slow = format!("{}\n[measure]\nomega_step_deg = 0.02\n", config(0.2));
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("box.toml"), &slow).unwrap();
    let run = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "sim",
            "box.toml",
            "--out",
            out,
            "--no-dataset",
            "--threads",
            "2",
        ];
        a.extend_from_slice(extra);
        riedel(d.path(), &a)
    };
    ok(run("a", &["--quiet"]));
    for (sig, code) in [("-INT", 130), ("-TERM", 143)] {
        let out = format!("b{code}");
        let mut child = command(
            d.path(),
            &[
                "sim",
                "box.toml",
                "--out",
                &out,
                "--no-dataset",
                "--threads",
                "2",
            ],
        )
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
        // Wait for the line the run prints when it starts measuring.
        let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
        let mut seen = String::new();
        loop {
            let mut line = String::new();
            assert!(err.read_line(&mut line).unwrap() > 0, "ended: {seen}");
            seen += &line;
            if line.contains("stepped to the end") {
                break;
            }
        }
        signal(&child, sig);
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "{seen}{rest}");
        assert!(rest.contains("--resume"), "{rest}");
        // (a staging folder of the uncommitted set may be left: the next start removes it)
        let left: Vec<String> = files(&d.path().join(&out))
            .into_keys()
            .filter(|k| !k.starts_with(".riedel-"))
            .collect();
        assert_eq!(left, ["checkpoint.bin"], "after {sig} while measuring");
        let (_, e) = ok(run(&out, &["--resume"]));
        assert!(e.contains("continuing from"), "{e}");
        same(
            &comparable(&d.path().join(&out)),
            &comparable(&d.path().join("a")),
            &format!("resumed after {sig} while measuring"),
        );
    }
}
