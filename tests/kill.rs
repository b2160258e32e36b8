//! All-or-nothing output sets (issue 12, item 4): `fit`, `report` and `sim` are killed with
//! SIGKILL at many moments while they replace an earlier result; after the next start's
//! clean-up ([`riedel::io::recover`], which every command runs on its output folders) each
//! output set is either the old one or the new one, whole, and no staging or temporary file
//! remains.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

use common::{TINY_BOX, command, differing, files, ok, riedel};

/// A small deterministic generator for the kill moments (the test is reproducible).
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn copy_tree(from: &Path, to: &Path) {
    for (rel, bytes) in files(from) {
        let p = to.join(rel);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(p, bytes).unwrap();
    }
}

fn leftovers(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if name.starts_with(".riedel-") || name.contains(".tmp") {
                out.push(p.display().to_string());
            }
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out
}

/// Kill `args` (run in a copy of `base`'s state `old`) at `n` moments spread over its
/// uninterrupted duration (0 to 1.5 times it); after each, recover `root` and require the folders `watched` to
/// hold exactly `old` or exactly `new` (both maps over `watched`), or `old` beside a new
/// checkpoint from which the same command (`--resume` for `sim`) ends with exactly `new`.
fn kill_many(
    name: &str,
    setup: &dyn Fn(&Path),
    args: &[&str],
    watched: &[&str],
    n: usize,
    seed: u64,
) {
    let snapshot = |d: &Path| -> BTreeMap<String, Vec<u8>> {
        let mut all = BTreeMap::new();
        for w in watched {
            for (k, v) in files(&d.join(w)) {
                all.insert(format!("{w}/{k}"), v);
            }
        }
        check_manifests(d, &all);
        normalise(all)
    };
    // The old state: `setup`. The new: `setup` then the command, uninterrupted (timed).
    let base = tempfile::tempdir().unwrap();
    setup(base.path());
    let old = snapshot(base.path());
    let fresh = tempfile::tempdir().unwrap();
    setup(fresh.path());
    let t0 = Instant::now();
    ok(riedel(fresh.path(), args));
    let full = t0.elapsed();
    let new = snapshot(fresh.path());
    assert_ne!(old, new, "{name}: the command must change its outputs");
    let mut rng = Lcg(seed);
    let (mut saw_old, mut saw_new, mut saw_resumed) = (0, 0, 0);
    for k in 0..n {
        let d = tempfile::tempdir().unwrap();
        copy_tree(base.path(), d.path());
        let at = full.mul_f64(1.5 * rng.unit());
        let mut child = command(d.path(), args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(at);
        let _ = child.kill();
        child.wait().unwrap();
        // The next start's clean-up, on every folder a command writes under.
        riedel::io::recover(d.path()).unwrap();
        for w in watched {
            riedel::io::recover(&d.path().join(w)).unwrap();
        }
        // A sim's start also clears the packing cache of a killed writer's temporary file.
        riedel::io::remove_stale_temporaries(&d.path().join("sims/cache"));
        let left = leftovers(d.path());
        assert!(left.is_empty(), "{name}, kill {k} at {at:?}: left {left:?}");
        let now = snapshot(d.path());
        // Killed while measuring: the run's set is still the old one, beside the last step's
        // checkpoint (written before the measurement, by design). Running the command again
        // continues from it and must end with the new set.
        let ck: Vec<String> = now
            .keys()
            .filter(|k| k.ends_with("/checkpoint.bin") && !old.contains_key(*k))
            .cloned()
            .collect();
        let without_ck: BTreeMap<_, _> = now
            .iter()
            .filter(|(k, _)| !ck.contains(k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        if !ck.is_empty() && without_ck == old {
            let mut again: Vec<&str> = args.to_vec();
            if args[0] == "sim" {
                again.push("--resume");
            }
            ok(riedel(d.path(), &again));
            // the manifests differ only in the command line they record (`--resume`)
            let (now, new) = (without_args(snapshot(d.path())), without_args(new.clone()));
            let diff = differing(&now, &new);
            assert!(
                diff.is_empty(),
                "{name}, kill {k} at {at:?}: resuming did not end with the new set: {diff:?}"
            );
            saw_resumed += 1;
        } else if now == old {
            saw_old += 1;
        } else if now == new {
            saw_new += 1;
        } else {
            let diff: Vec<_> = now
                .keys()
                .chain(new.keys())
                .filter(|f| now.get(*f) != new.get(*f) && now.get(*f) != old.get(*f))
                .collect();
            panic!("{name}, kill {k} at {at:?} (of {full:?}): a mixed set; {diff:?}");
        }
    }
    eprintln!(
        "{name}: {n} kills, {saw_old} left the old set, {saw_new} the new, {saw_resumed} a checkpoint that resumed into the new"
    );
}

/// Every manifest lists files that are there with the size and sha256 it gives: a set is whole.
fn check_manifests(root: &Path, all: &BTreeMap<String, Vec<u8>>) {
    use sha2::Digest;
    for (name, bytes) in all {
        if !name.rsplit('/').next().unwrap().starts_with("manifest_") {
            continue;
        }
        let m: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        let dir = root.join(name).parent().unwrap().to_path_buf();
        for f in m["files"].as_array().unwrap() {
            let p = dir.join(f["path"].as_str().unwrap());
            let got =
                fs::read(&p).unwrap_or_else(|_| panic!("{name} lists {} (missing)", p.display()));
            let sha: String = sha2::Sha256::digest(&got)
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            assert_eq!(
                sha,
                f["sha256"].as_str().unwrap(),
                "{name}: {} differs",
                p.display()
            );
        }
    }
}

/// What two runs of the same command share: summary.json without its timings (wall and CPU
/// time differ between any two runs), manifests without the sizes and hashes of such files.
/// `all` with the command line (`args`) left out of every manifest.
fn without_args(mut all: BTreeMap<String, Vec<u8>>) -> BTreeMap<String, Vec<u8>> {
    for (name, bytes) in all.iter_mut() {
        if name.rsplit('/').next().unwrap().starts_with("manifest_") {
            let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            v.as_object_mut().unwrap().remove("args");
            *bytes = serde_json::to_vec(&v).unwrap();
        }
    }
    all
}

fn normalise(mut all: BTreeMap<String, Vec<u8>>) -> BTreeMap<String, Vec<u8>> {
    for (name, bytes) in all.iter_mut() {
        let file = name.rsplit('/').next().unwrap();
        if file == "summary.json" {
            let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            let o = v.as_object_mut().unwrap();
            for k in [
                "wall_s",
                "cpu_s",
                "ns_per_bond_step",
                "cpu_ns_per_bond_step",
                "stage_s",
            ] {
                o.remove(k);
            }
            *bytes = serde_json::to_vec(&v).unwrap();
        } else if file.starts_with("manifest_") {
            let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            for f in v["files"].as_array_mut().unwrap() {
                if f["path"].as_str().unwrap().ends_with("summary.json") {
                    f["sha256"] = serde_json::Value::Null;
                    f["bytes"] = serde_json::Value::Null;
                }
            }
            *bytes = serde_json::to_vec(&v).unwrap();
        }
    }
    all
}

fn with_datasets(d: &Path) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    copy_tree(&src, &d.join("datasets"));
}

#[test]
fn fit_killed_anywhere_leaves_the_old_set_or_the_new() {
    let setup = |d: &Path| {
        with_datasets(d);
        let args = [
            "fit",
            "--data",
            "table2",
            "--bootstrap",
            "300",
            "--seed",
            "1",
            "--out",
            "fits",
            "--name",
            "x",
            "--reports",
            "reports",
            "--quiet",
        ];
        ok(riedel(d, &args));
    };
    kill_many(
        "fit",
        &setup,
        &[
            "fit",
            "--data",
            "table2",
            "--bootstrap",
            "3000",
            "--seed",
            "2",
            "--out",
            "fits",
            "--name",
            "x",
            "--reports",
            "reports",
            "--quiet",
        ],
        &["fits", "reports"],
        10,
        7,
    );
}

#[test]
fn sim_killed_anywhere_leaves_the_old_set_or_the_new() {
    let setup = |d: &Path| {
        fs::write(d.join("box.toml"), TINY_BOX).unwrap();
        ok(riedel(
            d,
            &["sim", "box.toml", "--out", "run", "--no-dataset", "--quiet"],
        ));
        // The new run: another packing seed.
        fs::write(d.join("box.toml"), TINY_BOX.replace("seed = 3", "seed = 4")).unwrap();
    };
    kill_many(
        "sim",
        &setup,
        &["sim", "box.toml", "--out", "run", "--no-dataset", "--quiet"],
        &["run"],
        8,
        11,
    );
}

#[test]
fn report_killed_anywhere_leaves_the_old_set_or_the_new() {
    let setup = |d: &Path| {
        with_datasets(d);
        ok(riedel(
            d,
            &[
                "report",
                "--no-dem",
                "--bootstrap",
                "200",
                "--samples",
                "300",
                "--seed",
                "1",
                "--quiet",
            ],
        ));
    };
    kill_many(
        "report",
        &setup,
        &[
            "report",
            "--no-dem",
            "--bootstrap",
            "400",
            "--samples",
            "600",
            "--seed",
            "2",
            "--quiet",
        ],
        &["fits", "reports"],
        8,
        13,
    );
}

#[test]
fn an_unwritable_output_folder_fails_before_any_work() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("box.toml"), TINY_BOX).unwrap();
    // A plain file where the output folder should be.
    fs::write(d.path().join("taken"), "not a folder").unwrap();
    let t0 = Instant::now();
    let e = riedel(
        d.path(),
        &["sim", "box.toml", "--out", "taken/run", "--no-dataset"],
    );
    assert_eq!(e.status.code(), Some(1));
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(err.contains("taken"), "{err}");
    assert!(
        !err.contains("spheres from"),
        "the packing was made before the folder was checked: {err}"
    );
    assert!(t0.elapsed() < Duration::from_secs(60));
}

#[test]
fn a_fit_whose_reports_folder_cannot_be_written_leaves_the_old_fit() {
    let d = tempfile::tempdir().unwrap();
    let args = |reports: &str, seed: &str| {
        vec![
            "fit".to_string(),
            "--data".into(),
            "table2".into(),
            "--bootstrap".into(),
            "200".into(),
            "--seed".into(),
            seed.into(),
            "--out".into(),
            "fits/x.json".into(),
            "--reports".into(),
            reports.into(),
            "--quiet".into(),
        ]
    };
    let a1 = args("reports", "1");
    ok(riedel(
        d.path(),
        &a1.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let before = files(&d.path().join("fits"));
    // A plain file where the reports folder of the second fit should be.
    fs::write(d.path().join("blocked"), "a file").unwrap();
    let a2 = args("blocked/reports", "2");
    let e = riedel(d.path(), &a2.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(e.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&e.stderr).contains("blocked"));
    assert_eq!(
        files(&d.path().join("fits")),
        before,
        "the old fit was touched"
    );
    assert!(leftovers(d.path()).is_empty(), "{:?}", leftovers(d.path()));
}
