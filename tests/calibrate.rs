//! `riedel calibrate` on a small prism (issue 24: "calibrated materials hit their targets within
//! 2 %, a test on a small prism for one material"). The prism has 5 diameters across (260
//! spheres), so that each evaluation takes about a second.

mod common;

use std::path::Path;

use common::{ok, riedel};

const PRISM: &str = "[prism]\ndiameters_across = 5\nseed = 1\n";

fn calibrate(dir: &Path, name: &str, spec: &str) -> serde_json::Value {
    run(dir, name, spec, false)
}

/// `--measure-only`: the start material measured once.
fn measure(dir: &Path, name: &str, spec: &str) -> serde_json::Value {
    run(dir, name, spec, true)
}

fn run(dir: &Path, name: &str, spec: &str, measure_only: bool) -> serde_json::Value {
    let f = dir.join(format!("{name}.toml"));
    std::fs::write(&f, spec).unwrap();
    let out = dir.join(name);
    let mut args = vec![
        "calibrate",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    if measure_only {
        args.push("--measure-only");
    }
    ok(riedel(dir, &args));
    serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap()).unwrap()
}

fn measured(c: &serde_json::Value, key: &str) -> f64 {
    c["measured"][key].as_f64().unwrap()
}

#[test]
fn a_calibrated_material_hits_its_targets_and_measures_the_same_again() {
    let tmp = tempfile::tempdir().unwrap();
    // The start material's own macro properties on this prism, then targets a few % away.
    let base = measure(
        tmp.path(),
        "base",
        &format!(
            "[target]\nyoungs_modulus_pa = 1e10\ntensile_strength_pa = 3e6\nucs_pa = 2e7\n{PRISM}"
        ),
    );
    let (e0, s0, u0) = (
        measured(&base, "youngs_modulus_pa"),
        measured(&base, "tensile_strength_pa"),
        measured(&base, "ucs_pa"),
    );
    let (e, s, u) = (0.9 * e0, 1.06 * s0, 1.05 * u0);
    let c = calibrate(
        tmp.path(),
        "target",
        &format!(
            "[target]\nyoungs_modulus_pa = {e}\ntensile_strength_pa = {s}\nucs_pa = {u}\n{PRISM}"
        ),
    );
    assert_eq!(c["converged"], true, "{c}");
    for (k, t) in [
        ("youngs_modulus_pa", e),
        ("tensile_strength_pa", s),
        ("ucs_pa", u),
    ] {
        let m = measured(&c, k);
        assert!((m / t - 1.0).abs() <= 0.02, "{k}: {m} against {t}");
    }
    // The material it wrote, measured again from scratch, gives what it says it hit.
    let mat = std::fs::read_to_string(tmp.path().join("target/material.toml")).unwrap();
    let table = &mat[mat.find("[material]").unwrap() + "[material]".len()..];
    let again = measure(
        tmp.path(),
        "again",
        &format!(
            "[target]\nyoungs_modulus_pa = {e}\ntensile_strength_pa = {s}\nucs_pa = {u}\n{PRISM}[start]{table}"
        ),
    );
    for k in ["youngs_modulus_pa", "tensile_strength_pa", "ucs_pa"] {
        assert_eq!(measured(&again, k), measured(&c, k), "{k}");
    }
}

#[test]
fn without_a_ucs_target_ks_over_kn_is_held_and_the_ucs_reported() {
    let tmp = tempfile::tempdir().unwrap();
    // A UCS/σ_t of 17, out of the model's reach: E and σ_t are hit, the UCS is reported.
    let c = calibrate(
        tmp.path(),
        "no_ucs",
        &format!(
            "fit_ucs = false\n[target]\nyoungs_modulus_pa = 9.5e9\ntensile_strength_pa = 3.6e6\nucs_pa = 6e7\n{PRISM}[start]\nks_over_kn = 0.3\n"
        ),
    );
    assert_eq!(c["converged"], true, "{c}");
    assert_eq!(c["material"]["ks_over_kn"].as_f64(), Some(0.3));
    assert!((measured(&c, "youngs_modulus_pa") / 9.5e9 - 1.0).abs() <= 0.02);
    assert!((measured(&c, "tensile_strength_pa") / 3.6e6 - 1.0).abs() <= 0.02);
    let ucs_err = c["rel_error"][2].as_f64().unwrap();
    assert!(
        ucs_err < -0.3,
        "the UCS misfit is reported, not hidden: {ucs_err}"
    );
    let mat = std::fs::read_to_string(tmp.path().join("no_ucs/material.toml")).unwrap();
    assert!(mat.contains("not a target"), "{mat}");
}

#[test]
fn a_cohesion_tied_to_the_tensile_strength_lifts_the_cap_on_the_ucs() {
    // A strong rock (t 17 MPa) with ks/kn 0.6: with the cohesion held at Table 1's 45 MPa
    // (c/t 2.6) its bonds fail in shear under compression and the UCS is capped; with c = 10·t
    // (Table 1's ratio) it is not (the granite prism: UCS/σ_t 8.2 against 14.1, docs/bodies.md).
    // Then a calibration with `cohesion_over_tensile = 10` from a start a few % off converges
    // on that UCS and writes c = 10·t.
    let tmp = tempfile::tempdir().unwrap();
    let start = |c: f64| {
        format!(
            "[start]\nyoung_modulus_pa = 4.88e10\ntensile_strength_pa = 1.7e7\nks_over_kn = 0.6\ncohesion_pa = {c}\n"
        )
    };
    let targets =
        "[target]\nyoungs_modulus_pa = 3.5e10\ntensile_strength_pa = 1.3e7\nucs_pa = 1.6e8\n";
    let tied = measure(
        tmp.path(),
        "tied",
        &format!("{targets}{PRISM}{}", start(1.7e8)),
    );
    let held = measure(
        tmp.path(),
        "held",
        &format!("{targets}{PRISM}{}", start(45e6)),
    );
    let (u_tied, u_held) = (measured(&tied, "ucs_pa"), measured(&held, "ucs_pa"));
    assert!(
        u_held < 0.8 * u_tied,
        "UCS with c = 45 MPa {u_held:e} against c = 10·t {u_tied:e}"
    );
    let (e, s) = (
        measured(&tied, "youngs_modulus_pa"),
        measured(&tied, "tensile_strength_pa"),
    );
    let c = calibrate(
        tmp.path(),
        "calibrated",
        &format!(
            "cohesion_over_tensile = 10.0\n[target]\nyoungs_modulus_pa = {e}\ntensile_strength_pa = {s}\nucs_pa = {u_tied}\n{PRISM}[start]\nyoung_modulus_pa = 5.1e10\ntensile_strength_pa = 1.62e7\nks_over_kn = 0.55\n"
        ),
    );
    assert_eq!(c["converged"], true, "{c}");
    assert!((measured(&c, "ucs_pa") / u_tied - 1.0).abs() <= 0.02, "{c}");
    let m = &c["material"];
    let (t, coh) = (
        m["tensile_strength_pa"].as_f64().unwrap(),
        m["cohesion_pa"].as_f64().unwrap(),
    );
    assert!((coh / (10.0 * t) - 1.0).abs() < 1e-12, "c {coh} t {t}");
}
