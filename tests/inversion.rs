//! Issue 3: the thickness inversion — interval mode against the paper's printed ranges, band
//! mode (analytic cases, thread-count independence, monotonicity, bootstrap ensembles), bad
//! catalogue input, and the `riedel thickness` / `riedel invert` command lines.

mod common;

use common::riedel;

use std::path::Path;

use riedel::fit::{Bootstrap, FitResult, PerParam, Replicate, Resampling};
use riedel::inversion::band::{band, band_samples};
use riedel::inversion::{
    BandOptions, Catalogue, Dist, InversionError, LawSource, SystemResult, invert_catalogue,
};
use riedel::law::ArctanLaw;

fn paper_results(n: usize) -> Vec<SystemResult> {
    let opts = BandOptions::new(n, 11).unwrap();
    invert_catalogue(&Catalogue::paper(), &LawSource::Published, &opts).unwrap()
}

fn find<'a>(rs: &'a [SystemResult], id: &str) -> &'a SystemResult {
    rs.iter()
        .find(|r| r.system.id == id)
        .unwrap_or_else(|| panic!("no system {id}"))
}

/// Interval mode against every range the paper prints. `ours` are the values with the published
/// law (MODEL-NOTES), checked to 1 m; `reproduced` is the verdict under the tolerance of
/// `riedel::inversion::interval` (max of half a printed unit and 1 %).
#[test]
fn interval_mode_reproduces_the_printed_ranges() {
    let rs = paper_results(64);
    // id, paper lo, hi [m], ours lo, hi [m], reproduced
    let cases: [(&str, f64, f64, f64, f64, bool); 13] = [
        ("greendale_east", 6250.0, 9200.0, 6205.2, 9202.5, true),
        ("greendale_west", 2360.0, 3400.0, 2359.5, 3401.6, true),
        (
            "johnson_homestead_valleys",
            12700.0,
            14600.0,
            12741.7,
            14008.9,
            false,
        ),
        ("hector_mine", 6770.0, 11630.0, 6767.5, 11632.2, true),
        ("superstition_hills", 7700.0, 8960.0, 7718.9, 8975.4, true),
        ("zirkhu", 24170.0, 44900.0, 24171.7, 44890.2, true),
        ("luzon", 36410.0, 60350.0, 36416.5, 60354.6, true),
        ("gobi_altay", 14000.0, 29000.0, 14052.2, 29087.3, true),
        ("memnonia", 72000.0, 101000.0, 56025.3, 138740.9, false),
        (
            "enceladus_tiger_stripes",
            11000.0,
            14000.0,
            10980.6,
            14117.9,
            true,
        ),
        (
            "ganymede_transitional",
            2100.0,
            2800.0,
            2111.9,
            2815.8,
            true,
        ),
        (
            "ganymede_anshar_sulcus",
            1800.0,
            2200.0,
            1813.5,
            2176.2,
            true,
        ),
        ("europa", 2200.0, 3600.0, 1449.3, 3644.3, false),
    ];
    assert_eq!(rs.len(), cases.len());
    for (id, plo, phi, lo, hi, ok) in cases {
        let r = find(&rs, id);
        let p = r.system.paper.as_ref().unwrap();
        assert_eq!((p.lo_m, p.hi_m), (plo, phi), "{id}: paper range");
        assert!(
            (r.interval.lo_m - lo).abs() < 1.0,
            "{id}: lo {} vs {lo}",
            r.interval.lo_m
        );
        assert!(
            (r.interval.hi_m - hi).abs() < 1.0,
            "{id}: hi {} vs {hi}",
            r.interval.hi_m
        );
        let rep = r.reproduction.as_ref().unwrap();
        assert_eq!(rep.reproduced(), ok, "{id}: {rep:?}");
        assert_eq!(rep.discrepancy().is_empty(), ok, "{id}");
    }
    // The flags carry both numbers.
    let jhv = find(&rs, "johnson_homestead_valleys")
        .reproduction
        .as_ref()
        .unwrap();
    assert!(jhv.lo.reproduced && !jhv.hi.reproduced);
    assert_eq!(
        jhv.discrepancy(),
        "upper bound: ours 14009 m, paper 14600 m (-4.0 %)"
    );
    let eu = find(&rs, "europa").reproduction.as_ref().unwrap();
    assert!(
        !eu.lo.reproduced && eu.hi.reproduced,
        "Europa: only the lower bound differs"
    );
    assert!(eu.discrepancy().contains("ours 1449 m, paper 2200 m"));
    let mem = find(&rs, "memnonia").reproduction.as_ref().unwrap();
    assert!(!mem.lo.reproduced && !mem.hi.reproduced);
}

#[test]
fn europa_printed_range_is_the_21_degree_column() {
    // MODEL-NOTES: the printed 2.2–3.6 km is ω = 21° alone.
    let (lo, hi) = riedel::inversion::interval::thickness_interval(
        &ArctanLaw::PUBLISHED,
        (2760.0, 4600.0),
        (21f64.to_radians(), 21f64.to_radians()),
    )
    .unwrap();
    assert!(
        (lo - 2186.6).abs() < 1.0 && (hi - 3644.3).abs() < 1.0,
        "{lo} {hi}"
    );
}

/// ω fixed, S uniform on [a, b] → T uniform on [a/f, b/f]; quantiles within 5 Monte-Carlo sd.
#[test]
fn band_of_uniform_spacing_at_fixed_angle_is_uniform() {
    let w = 20f64.to_radians();
    let f = ArctanLaw::PUBLISHED.eval(w);
    let (a, b) = (1000.0, 3000.0);
    let n = 200_000;
    let opts = BandOptions::new(n, 5).unwrap();
    let bd = band(
        &Dist::Uniform { lo: a, hi: b },
        &Dist::Uniform { lo: w, hi: w },
        &LawSource::Published,
        &opts,
        0,
        "uniform",
    )
    .unwrap();
    assert_eq!(bd.n_rejected, 0);
    for (p, q) in riedel::inversion::QUANTILE_LEVELS
        .iter()
        .zip(bd.quantiles.to_array())
    {
        let exact = (a + p * (b - a)) / f;
        let sd = (b - a) / f * (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (q - exact).abs() < 5.0 * sd,
            "p = {p}: {q} vs {exact} (sd {sd})"
        );
    }
}

/// ω fixed, S normal → T normal with mean μ/f and sd σ/f.
#[test]
fn band_of_normal_spacing_at_fixed_angle_is_normal() {
    let w = 30f64.to_radians();
    let f = ArctanLaw::PUBLISHED.eval(w);
    let (mu, sigma) = (10_000.0, 1_000.0);
    let n = 200_000;
    let opts = BandOptions::new(n, 9).unwrap();
    let bd = band(
        &Dist::Normal {
            mean: mu,
            sd: sigma,
        },
        &Dist::Normal { mean: w, sd: 0.0 },
        &LawSource::Published,
        &opts,
        3,
        "normal",
    )
    .unwrap();
    let z = [-1.959964, -0.994458, 0.0, 0.994458, 1.959964];
    let phi = |z: f64| (-(z * z) / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
    for ((p, zq), q) in riedel::inversion::QUANTILE_LEVELS
        .iter()
        .zip(z)
        .zip(bd.quantiles.to_array())
    {
        let exact = (mu + zq * sigma) / f;
        // sd of a sample quantile: sqrt(p(1−p)/n) / density
        let sd = (p * (1.0 - p) / n as f64).sqrt() * sigma / f / phi(zq);
        assert!(
            (q - exact).abs() < 5.0 * sd,
            "p = {p}: {q} vs {exact} (sd {sd})"
        );
    }
}

#[test]
fn band_is_monotone_in_spacing() {
    let omega = Dist::Normal {
        mean: 18f64.to_radians(),
        sd: 1f64.to_radians(),
    };
    let opts = BandOptions::new(10_000, 2).unwrap();
    let mut prev: Option<[f64; 5]> = None;
    for k in 0..6 {
        let s0 = 1000.0 + 250.0 * k as f64;
        let q = band(
            &Dist::Uniform {
                lo: s0,
                hi: s0 + 500.0,
            },
            &omega,
            &LawSource::Published,
            &opts,
            0,
            "m",
        )
        .unwrap()
        .quantiles
        .to_array();
        if let Some(p) = prev {
            assert!(q.iter().zip(p).all(|(a, b)| *a > b), "{q:?} vs {p:?}");
        }
        assert!(
            q.windows(2).all(|w| w[0] <= w[1]),
            "quantiles out of order: {q:?}"
        );
        prev = Some(q);
    }
}

fn replicate(index: usize, params: ArctanLaw, converged: bool) -> Replicate {
    Replicate {
        index,
        params,
        converged,
        at_edge: false,
        rss: Some(0.1),
        iterations: 10,
    }
}

/// A hand-made fit with a bootstrap ensemble around the published law.
fn fit_with_ensemble(n: usize, converged: bool) -> FitResult {
    let p = ArctanLaw::PUBLISHED;
    let samples = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64 - 0.5;
            replicate(
                i,
                ArctanLaw {
                    a: p.a * (1.0 + 0.2 * t),
                    b: p.b * (1.0 - 0.1 * t),
                    ..p
                },
                converged,
            )
        })
        .collect();
    FitResult {
        params: p,
        stderr: PerParam::default(),
        free: PerParam {
            a: true,
            b: true,
            c: true,
            d: true,
        },
        rss: 1.0,
        rmse: 0.1,
        r2: 0.9,
        n_points: 40,
        converged: true,
        at_edge: false,
        iterations: 12,
        termination: "converged".into(),
        weighted: false,
        datasets: vec!["test".into()],
        omega_range_deg: None,
        warnings: vec![],
        bootstrap: Some(Bootstrap {
            replicates: n,
            failed: if converged { 0 } else { n },
            at_edge: 0,
            seed: 1,
            method: Resampling::Case,
            ci95: PerParam::default(),
            band: vec![],
            samples,
        }),
        form: None,
    }
}

#[test]
fn band_is_bit_identical_for_one_and_two_threads() {
    let law = LawSource::from_fit(&fit_with_ensemble(50, true), "ens").unwrap();
    let cat = Catalogue::paper();
    // Enough samples for several chunks per system.
    let opts = BandOptions::new(3 * riedel::inversion::band::CHUNK + 17, 42).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| invert_catalogue(&cat, &law, &opts).unwrap())
    };
    let bits = |rs: &[SystemResult]| -> Vec<u64> {
        rs.iter()
            .flat_map(|r| {
                r.band
                    .quantiles
                    .to_array()
                    .into_iter()
                    .chain([r.band.n_rejected as f64])
            })
            .map(f64::to_bits)
            .collect()
    };
    assert_eq!(bits(&run(1)), bits(&run(2)));
    // And the raw samples too.
    let s = Dist::Normal {
        mean: 5000.0,
        sd: 2000.0,
    };
    let w = Dist::Uniform { lo: 0.2, hi: 0.4 };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one.install(|| band_samples(&s, &w, &law, &opts, 1, "x").unwrap());
    let b = two.install(|| band_samples(&s, &w, &law, &opts, 1, "x").unwrap());
    assert_eq!(a.1, b.1);
    assert!(
        a.0.iter()
            .zip(&b.0)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
}

#[test]
fn a_bootstrap_ensemble_widens_the_band() {
    let opts = BandOptions::new(50_000, 4).unwrap();
    let s = Dist::Uniform {
        lo: 3000.0,
        hi: 3000.0,
    };
    let w = Dist::Uniform {
        lo: 22f64.to_radians(),
        hi: 22f64.to_radians(),
    };
    let fixed = band(&s, &w, &LawSource::Published, &opts, 0, "g")
        .unwrap()
        .quantiles;
    assert_eq!(fixed.p2_5, fixed.p97_5, "no spread without an ensemble");
    let law = LawSource::from_fit(&fit_with_ensemble(40, true), "ens").unwrap();
    assert!(law.has_ensemble());
    let wide = band(&s, &w, &law, &opts, 0, "g").unwrap().quantiles;
    assert!(wide.p2_5 < fixed.p50 && wide.p97_5 > fixed.p50, "{wide:?}");
    // Without a converged replicate there is nothing to draw from.
    let err = LawSource::from_fit(&fit_with_ensemble(5, false), "bad.json").unwrap_err();
    assert!(err.to_string().contains("bad.json"), "{err}");
    // A fit without bootstrap uses its best fit alone.
    let mut nob = fit_with_ensemble(3, true);
    nob.bootstrap = None;
    let single = LawSource::from_fit_unchecked(&nob, "nob").unwrap();
    assert_eq!(single.ensemble().len(), 1);
    // ... but only when asked: without a bootstrap the reliability rule is untested, and the
    // checked constructor refuses it (issue 28).
    let e = LawSource::from_fit(&nob, "nob").unwrap_err().to_string();
    assert!(
        e.contains("fails the reliability rule") && e.contains("no bootstrap"),
        "{e}"
    );
}

#[test]
fn a_law_with_no_positive_thickness_is_an_error_not_a_negative_value() {
    // d shifted down: f(ω) < 0 at small angles.
    let law = LawSource::Fit {
        label: "shifted".into(),
        point: ArctanLaw {
            d: 0.0,
            ..ArctanLaw::PUBLISHED
        },
        ensemble: vec![],
        omega_range_deg: None,
        at_edge: false,
        converged: true,
    };
    let err =
        invert_catalogue(&Catalogue::paper(), &law, &BandOptions::new(10, 1).unwrap()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, InversionError::Law { .. }), "{msg}");
    assert!(
        msg.contains("greendale_east") && msg.contains("≤ 0"),
        "{msg}"
    );
    // Band mode on its own rejects the draws and gives up with a clear error.
    let e = band(
        &Dist::Uniform { lo: 1.0, hi: 2.0 },
        &Dist::Uniform { lo: 0.1, hi: 0.2 },
        &law,
        &BandOptions::new(10, 1).unwrap(),
        0,
        "sys",
    )
    .unwrap_err();
    assert!(matches!(e, InversionError::TooManyRejections { .. }), "{e}");
}

const HEADER: &str = "id,body,name,measured,spacing_dist,spacing_lo_m,spacing_hi_m,spacing_mean_m,spacing_sd_m,omega_dist,omega_lo_deg,omega_hi_deg,omega_mean_deg,omega_sd_deg,source";

fn one_row(row: &str) -> Result<Catalogue, InversionError> {
    let good = "ok,earth,Good,riedel_spacing,uniform,100,200,,,uniform,20,25,,,me";
    Catalogue::parse(&format!("{HEADER}\n{good}\n{row}\n"), "my.csv")
}

#[test]
fn bad_catalogue_rows_are_clear_errors() {
    let cases: [(&str, &str, &str); 9] = [
        (
            "x,earth,X,riedel_spacing,uniform,100,200,,,uniform,0,25,,,me",
            "omega_lo_deg",
            "`0`",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,100,200,,,uniform,20,95,,,me",
            "omega_hi_deg",
            "`95`",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,-5,200,,,uniform,20,25,,,me",
            "spacing_lo_m",
            "`-5`",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,0,200,,,uniform,20,25,,,me",
            "spacing_lo_m",
            "`0`",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,300,200,,,uniform,20,25,,,me",
            "spacing_lo_m",
            "reversed",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,100,200,,,uniform,30,25,,,me",
            "omega_lo_deg",
            "reversed",
        ),
        (
            "x,vulcan,X,riedel_spacing,uniform,100,200,,,uniform,20,25,,,me",
            "body",
            "`vulcan`",
        ),
        (
            "x,earth,X,riedel_spacing,uniform,NaN,200,,,uniform,20,25,,,me",
            "spacing_lo_m",
            "`NaN`",
        ),
        (
            "x,earth,X,riedel_spacing,normal,,,1000,,normal,,,20,1,me",
            "spacing_sd_m",
            "empty",
        ),
    ];
    for (row, col, what) in cases {
        let e = one_row(row).unwrap_err().to_string();
        assert!(e.starts_with("my.csv, row 2 (line 3)"), "{e}");
        assert!(e.contains(&format!("column `{col}`")), "{row}: {e}");
        assert!(e.contains(what), "{row}: {e}");
    }
    let e = Catalogue::parse("id,body,name\nx,earth,X\n", "short.csv").unwrap_err();
    assert_eq!(e.to_string(), "short.csv: missing column `measured`");
    let e =
        one_row("ok,earth,Dup,riedel_spacing,uniform,100,200,,,uniform,20,25,,,me").unwrap_err();
    assert!(e.to_string().contains("duplicate id"), "{e}");
    // Estimates keyed by an unknown system.
    let e = Catalogue::paper()
        .with_estimates(
            "system_id,quantity,lo_m,hi_m\nnowhere,seismogenic_depth,1,2\n",
            "est.csv",
        )
        .unwrap_err();
    assert!(
        e.to_string().contains("est.csv, row 1") && e.to_string().contains("`nowhere`"),
        "{e}"
    );
}

#[test]
fn the_built_in_catalogue_is_the_dataset_file() {
    let on_disk = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/catalogue.csv"),
    )
    .unwrap();
    assert_eq!(on_disk, riedel::inversion::catalogue::PAPER_CATALOGUE_CSV);
    let c = Catalogue::paper();
    assert!(
        c.systems
            .iter()
            .all(|s| !s.section.is_empty() && !s.source.is_empty())
    );
    assert_eq!(
        c.systems
            .iter()
            .filter(|s| s.section.contains("Table 3"))
            .count(),
        6
    );
}

// ---- command line ----

#[test]
fn cli_thickness_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = riedel(
        dir.path(),
        &[
            "thickness",
            "--spacing-m",
            "5330",
            "--omega-deg",
            "15:18",
            "--json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["thickness_min"].as_f64().unwrap() - 6205.15).abs() < 0.01);
    assert!((v["thickness_max"].as_f64().unwrap() - 9202.50).abs() < 0.01);
    assert!(v.get("quantiles").is_none());

    // km in, km out.
    let out = riedel(
        dir.path(),
        &[
            "thickness",
            "--spacing-km",
            "3:4",
            "--omega-deg",
            "22",
            "--json",
        ],
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["thickness_min"].as_f64().unwrap() - 2.1119).abs() < 1e-4);
    assert_eq!(v["unit"], "km");

    // The old form (--spacing with --unit) still works for one release, says so on stderr, and
    // prints the same; both spacing flags at once are a usage error.
    let old = riedel(
        dir.path(),
        &[
            "thickness",
            "--spacing",
            "3:4",
            "--unit",
            "km",
            "--omega-deg",
            "22",
            "--json",
        ],
    );
    assert!(old.status.success());
    assert_eq!(old.stdout, out.stdout);
    assert!(String::from_utf8_lossy(&old.stderr).contains("deprecated"));
    let both = riedel(
        dir.path(),
        &[
            "thickness",
            "--spacing-m",
            "3",
            "--spacing-km",
            "3",
            "--omega-deg",
            "22",
        ],
    );
    assert_eq!(both.status.code(), Some(2));

    // A fit with a bootstrap adds quantiles.
    let fit = dir.path().join("fit.json");
    std::fs::write(
        &fit,
        serde_json::to_string(&fit_with_ensemble(30, true)).unwrap(),
    )
    .unwrap();
    let out = riedel(
        dir.path(),
        &[
            "thickness",
            "--spacing-m",
            "3000",
            "--omega-deg",
            "22",
            "--law",
            "fit.json",
            "--json",
            "--samples",
            "2000",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let q = &v["quantiles"];
    assert!(q["p2_5"].as_f64().unwrap() < q["p50"].as_f64().unwrap());
    assert!(q["p50"].as_f64().unwrap() < q["p97_5"].as_f64().unwrap());
}

#[test]
fn cli_thickness_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    for (args, msg) in [
        (
            ["--spacing-m", "5330", "--omega-deg", "95"],
            "95° is outside (0°, 90°)",
        ),
        (
            ["--spacing-m", "5330", "--omega-deg", "0:10"],
            "0° is outside (0°, 90°)",
        ),
        (
            ["--spacing-m", "0", "--omega-deg", "10"],
            "spacing must be > 0",
        ),
        (
            ["--spacing-m", "5:3", "--omega-deg", "10"],
            "reversed range",
        ),
        (
            ["--spacing-m", "abc", "--omega-deg", "10"],
            "`abc` is not a number",
        ),
    ] {
        let mut a = vec!["thickness"];
        a.extend(args);
        let out = riedel(dir.path(), &a);
        assert_eq!(out.status.code(), Some(1), "{a:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(msg), "{a:?}: {err}");
    }
}

#[test]
fn cli_invert_writes_the_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = riedel(
        dir.path(),
        &["-q", "invert", "--samples", "4000", "--seed", "3"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("not reproduced: johnson_homestead_valleys"),
        "{stdout}"
    );
    let reports = dir.path().join("reports");

    let mut rdr = csv::Reader::from_path(reports.join("thickness.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let rows: Vec<csv::StringRecord> = rdr.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 13);
    let flagged: Vec<&str> = rows
        .iter()
        .filter(|r| &r[col("reproduced")] == "false")
        .map(|r| r.get(0).unwrap())
        .collect();
    assert_eq!(flagged, ["johnson_homestead_valleys", "memnonia", "europa"]);
    let mem = rows.iter().find(|r| &r[0] == "memnonia").unwrap();
    assert!(
        mem[col("discrepancy")].contains("ours 56025 m, paper 72000 m"),
        "{mem:?}"
    );
    assert_eq!(&mem[col("interval_lo_m")], "56025.3");
    // The independent estimates are a table of their own (one row per estimate).
    let est = std::fs::read_to_string(reports.join("thickness_estimates.csv")).unwrap();
    assert!(est.starts_with("system_id,quantity,lo_m,hi_m,source,overlaps_band95\n"));
    let mem_est: Vec<&str> = est.lines().filter(|l| l.starts_with("memnonia,")).collect();
    assert!(!mem_est.is_empty() && mem_est.iter().any(|l| l.contains("Andrews-Hanna")));
    let n_est: usize = rows
        .iter()
        .map(|r| r[col("n_estimates")].parse::<usize>().unwrap())
        .sum();
    assert_eq!(est.lines().count() - 1, n_est);
    for r in &rows {
        let lo: f64 = r[col("band_p2_5_m")].parse().unwrap();
        let hi: f64 = r[col("band_p97_5_m")].parse().unwrap();
        assert!(lo > 0.0 && lo <= hi && hi.is_finite(), "{r:?}");
    }

    let t3 = std::fs::read_to_string(reports.join("table3_reproduction.csv")).unwrap();
    assert_eq!(t3.lines().count(), 7, "{t3}");
    // Metres, like every length of the reports; the paper's printed km kept as text.
    assert!(
        t3.starts_with("fault,segment_length_mean_m,segment_length_sd_m,"),
        "{t3}"
    );
    let hector = t3
        .lines()
        .find(|l| l.starts_with("Hector Mine,10250,2710,20,6.77-11.63 km,"))
        .unwrap_or_else(|| panic!("{t3}"));
    let f: Vec<f64> = hector
        .split(',')
        .skip(5)
        .take(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (f[0] - 6767.0).abs() < 1.0 && (f[1] - 11632.0).abs() < 1.0,
        "{hector}"
    );

    let svg = std::fs::read_to_string(reports.join("thickness_bands.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect();
    for label in [
        "Earth",
        "Mars",
        "Enceladus",
        "Ganymede",
        "Europa",
        "Hector Mine",
        "Anshar Sulcus",
    ] {
        assert!(texts.iter().any(|t| t.contains(label)), "no label {label}");
    }
    assert!(texts.iter().any(|t| t.contains("log scale")));

    // Same seed, same files.
    let again = riedel(
        dir.path(),
        &[
            "-q",
            "invert",
            "--samples",
            "4000",
            "--seed",
            "3",
            "--out",
            "again",
        ],
    );
    assert!(again.status.success());
    assert_eq!(
        std::fs::read(reports.join("thickness.csv")).unwrap(),
        std::fs::read(dir.path().join("again/thickness.csv")).unwrap()
    );
    // --out-dir is the old name of --out (hidden); --json prints the rows of thickness.csv.
    let json = riedel(
        dir.path(),
        &[
            "-q",
            "invert",
            "--samples",
            "4000",
            "--seed",
            "3",
            "--out-dir",
            "old",
            "--json",
        ],
    );
    assert!(json.status.success());
    assert_eq!(
        std::fs::read(reports.join("thickness.csv")).unwrap(),
        std::fs::read(dir.path().join("old/thickness.csv")).unwrap()
    );
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let rows = v.as_array().unwrap();
    let csv = std::fs::read_to_string(reports.join("thickness.csv")).unwrap();
    assert_eq!(rows.len(), csv.lines().count() - 1);
    let ge = rows.iter().find(|r| r["id"] == "greendale_east").unwrap();
    assert!(
        (ge["interval_lo_m"].as_f64().unwrap() - 6205.15).abs() < 0.01,
        "{ge}"
    );
    assert!(ge["band_p2_5_m"].as_f64().unwrap() < ge["band_p97_5_m"].as_f64().unwrap());
}

#[test]
fn cli_invert_user_catalogue() {
    let dir = tempfile::tempdir().unwrap();
    let cat = format!(
        "{HEADER},paper_lo_m,paper_hi_m,paper_printed\nmine,mars,My fault,riedel_spacing,uniform,2000,3000,,,uniform,20,24,,,field notes,,,\n"
    );
    std::fs::write(dir.path().join("mine.csv"), &cat).unwrap();
    std::fs::write(
        dir.path().join("est.csv"),
        "system_id,quantity,lo_m,hi_m,method,source,section,notes\nmine,seismogenic_depth,1500,2500,,me,,\n",
    )
    .unwrap();
    let out = riedel(
        dir.path(),
        &[
            "-q",
            "invert",
            "--catalogue",
            "mine.csv",
            "--estimates",
            "est.csv",
            "--samples",
            "1000",
            "--out",
            "o",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("o/thickness.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2);
    assert!(csv.contains("mine,mars,My fault"));
    // No Table 3 rows: a header alone.
    let t3 = std::fs::read_to_string(dir.path().join("o/table3_reproduction.csv")).unwrap();
    assert_eq!(t3.lines().count(), 1);

    // A bad row names the file, row, column and value; exit status 1.
    std::fs::write(
        dir.path().join("bad.csv"),
        format!("{HEADER}\nbad,earth,Bad,riedel_spacing,uniform,2000,3000,,,uniform,20,95,,,me\n"),
    )
    .unwrap();
    let out = riedel(dir.path(), &["invert", "--catalogue", "bad.csv"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv, row 1 (line 2), column `omega_hi_deg`, value `95`"),
        "{err}"
    );
    // --fit and --law conflict (usage error, exit 2).
    let out = riedel(dir.path(), &["invert", "--fit", "f.json", "--law", "paper"]);
    assert_eq!(out.status.code(), Some(2));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
    /// For uniform S and ω the band lies inside the box interval (its corners are the extremes
    /// of T because f is monotone), and the quantiles are ordered.
    #[test]
    fn band_lies_inside_the_box_interval(
        s_lo in 10.0f64..1e5, s_w in 0.0f64..2.0,
        w_lo in 0.5f64..80.0, w_w in 0.0f64..9.0,
        seed in 0u64..1000,
    ) {
        let s = (s_lo, s_lo * (1.0 + s_w));
        let w = (w_lo.to_radians(), (w_lo + w_w).to_radians());
        let (lo, hi) = riedel::inversion::interval::thickness_interval(&ArctanLaw::PUBLISHED, s, w).unwrap();
        let q = band(
            &Dist::Uniform { lo: s.0, hi: s.1 },
            &Dist::Uniform { lo: w.0, hi: w.1 },
            &LawSource::Published,
            &BandOptions::new(500, seed).unwrap(),
            0,
            "p",
        ).unwrap();
        let a = q.quantiles.to_array();
        proptest::prop_assert_eq!(q.n_rejected, 0);
        proptest::prop_assert!(a.windows(2).all(|x| x[0] <= x[1]), "{:?}", a);
        proptest::prop_assert!(a[0] >= lo * (1.0 - 1e-12) && a[4] <= hi * (1.0 + 1e-12), "{:?} vs {} {}", a, lo, hi);
    }
}

/// A law that goes negative at small ω (as a refit to conflicting points can) fails exactly the
/// systems whose angles reach below its zero, with the system named once in the message, and
/// inverts the others.
#[test]
fn invert_each_keeps_the_systems_a_bad_law_can_invert() {
    // S/T = atan((4ω − 1.2)π) + 0.5 is ≤ 0 below ω ≈ 14.7°
    let bad = ArctanLaw {
        a: 1.0,
        b: 4.0,
        c: 1.2,
        d: 0.5,
    };
    let law = LawSource::Fit {
        label: "bad".into(),
        point: bad,
        ensemble: vec![],
        omega_range_deg: None,
        at_edge: false,
        converged: true,
    };
    let cat = Catalogue::paper();
    let opts = BandOptions::new(2000, 1).unwrap();
    let each = riedel::inversion::invert_each(&cat, &law, &opts);
    assert_eq!(each.len(), cat.systems.len());
    let zero_deg = ((0.5f64 / -1.0).tan() / std::f64::consts::PI + 1.2) / 4.0;
    let zero_deg = zero_deg.to_degrees();
    for (s, r) in cat.systems.iter().zip(&each) {
        let lo = s.omega.ends().0.to_degrees();
        match r {
            Ok(_) => {}
            Err(e) => {
                assert!(lo < zero_deg, "{} failed with ω ≥ {lo}°", s.id);
                let m = e.to_string();
                assert_eq!(m.matches(&format!("system `{}`", s.id)).count(), 1, "{m}");
                assert_eq!(m.matches("no positive thickness").count(), 1, "{m}");
            }
        }
    }
    assert!(each.iter().any(|r| r.is_ok()) && each.iter().any(|r| r.is_err()));
}

/// A fit that did not converge warns wherever it is used to invert (issue 10, item 7: a
/// degenerate law never silently drives an inversion table); a converged one inside its data's
/// range does not.
#[test]
fn a_fit_that_did_not_converge_warns_on_every_inversion() {
    let law = |converged| LawSource::Fit {
        label: "fits/x.json".into(),
        point: ArctanLaw::PUBLISHED,
        ensemble: vec![],
        omega_range_deg: Some([10.0, 50.0]),
        at_edge: false,
        converged,
    };
    let (lo, hi) = (20f64.to_radians(), 30f64.to_radians());
    let w = law(false).warnings(lo, hi);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("fits/x.json") && w[0].contains("did not converge"),
        "{w:?}"
    );
    assert!(law(true).warnings(lo, hi).is_empty());
}

/// Issue 24: a law fitted where its data cover a narrow ω range only (a body's DEM points) is
/// used where its data are. A system wholly outside that range, or one the law cannot invert,
/// comes back NotInverted with the reason; one inside, or partly inside, is inverted, with the
/// same numbers as `invert_each` gives it; the thickness table keeps every system, in
/// catalogue order, the skipped ones with no numbers and their reason.
#[test]
fn a_law_is_used_only_where_its_data_are() {
    use riedel::inversion::{Outcome, invert_each, invert_within_data};
    let csv = format!(
        "{HEADER}\n\
         inside,ganymede,Inside,riedel_spacing,uniform,5000,6000,,,uniform,33,35,,,me\n\
         below,earth,Below,riedel_spacing,uniform,5000,6000,,,uniform,15,18,,,me\n\
         partly,earth,Partly,riedel_spacing,uniform,5000,6000,,,uniform,28,31,,,me\n\
         above,enceladus,Above,riedel_spacing,uniform,5000,6000,,,uniform,55,55,,,me\n"
    );
    let cat = Catalogue::parse(&csv, "bodies.csv").unwrap();
    let law = |point| LawSource::Fit {
        label: "bodies/x/body_law.json".into(),
        point,
        ensemble: vec![],
        omega_range_deg: Some([30.0, 40.0]),
        at_edge: false,
        converged: true,
    };
    let opts = BandOptions::new(500, 3).unwrap();
    let good = law(ArctanLaw::PUBLISHED);
    let out = invert_within_data(&cat, &good, &opts);
    let ids: Vec<&str> = out.iter().map(|o| o.system().id.as_str()).collect();
    assert_eq!(ids, ["inside", "below", "partly", "above"]);
    let each = invert_each(&cat, &good, &opts);
    for (o, e) in out.iter().zip(&each) {
        match (o, o.system().id.as_str()) {
            (Outcome::Inverted(r), "inside" | "partly") => {
                assert_eq!(**r, *e.as_ref().unwrap(), "same numbers as invert_each");
            }
            (Outcome::NotInverted { reason, law, .. }, "below" | "above") => {
                assert_eq!(law, "bodies/x/body_law.json");
                assert!(
                    reason.contains("wholly outside") && reason.contains("30.0000–40.0000°"),
                    "{reason}"
                );
            }
            (o, id) => panic!("{id}: {o:?}"),
        }
    }
    // Partly outside: inverted, and it warns.
    let partly = out[2].result().unwrap();
    assert!(partly.warnings.iter().any(|w| w.contains("extrapolated")));
    // A law with no data range of its own (the published law, an old fit file) inverts all.
    let no_range = LawSource::Fit {
        label: "fits/old.json".into(),
        point: ArctanLaw::PUBLISHED,
        ensemble: vec![],
        omega_range_deg: None,
        at_edge: false,
        converged: true,
    };
    for l in [&LawSource::Published, &no_range] {
        let all = invert_within_data(&cat, l, &opts);
        assert!(all.iter().all(|o| o.result().is_some()), "{all:?}");
    }

    // A law that cannot invert a system inside its data range says so in the same way.
    // S/T = atan((4ω − 1.2)π) + 0.5 is ≤ 0 below ω ≈ 14.7°; with data 10–40° the `below`
    // system (15–18°) is inverted and a system at 11–12° is not.
    let bad = LawSource::Fit {
        label: "bodies/x/body_law.json".into(),
        point: ArctanLaw {
            a: 1.0,
            b: 4.0,
            c: 1.2,
            d: 0.5,
        },
        ensemble: vec![],
        omega_range_deg: Some([10.0, 40.0]),
        at_edge: false,
        converged: true,
    };
    let csv =
        format!("{HEADER}\nlow,mars,Low,riedel_spacing,uniform,5000,6000,,,uniform,11,12,,,me\n");
    let low = Catalogue::parse(&csv, "low.csv").unwrap();
    let o = invert_within_data(&low, &bad, &opts);
    let Outcome::NotInverted { reason, .. } = &o[0] else {
        panic!("{o:?}")
    };
    assert!(
        reason.contains("cannot invert") && reason.contains("no positive thickness"),
        "{reason}"
    );

    // The table: a row per system; the skipped ones keep the catalogue's fields, have empty
    // numbers and give their reason; the inverted ones have an empty `not_inverted`.
    let text = riedel::report::thickness::outcomes_csv(&out).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let skipped = matches!(&r[col("id")], "below" | "above");
        assert_eq!(r[col("interval_lo_m")].is_empty(), skipped, "{r:?}");
        assert_eq!(r[col("band_p50_m")].is_empty(), skipped, "{r:?}");
        assert_eq!(r[col("not_inverted")].is_empty(), !skipped, "{r:?}");
        assert_eq!(&r[col("law")], "bodies/x/body_law.json");
    }
}
