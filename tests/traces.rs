//! `riedel traces`: both measurements on synthetic maps with known ω and S (with noise), lon/lat
//! on Earth and on spheres, shapefiles, the catalogue round trip into `riedel invert`, and the bad
//! inputs. Every synthetic map is seeded.

use std::fs;
use std::path::Path;
use std::process::Command;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use riedel::traces::Surface;

fn riedel(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_riedel"))
        .args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .unwrap()
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}\nstdout: {}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn err(out: &std::process::Output) -> String {
    assert!(!out.status.success(), "expected a failure");
    assert_eq!(out.status.code(), Some(1));
    String::from_utf8_lossy(&out.stderr).to_string()
}

fn write_lines(path: &Path, lines: &[Vec<[f64; 2]>]) {
    let features: Vec<serde_json::Value> = lines
        .iter()
        .map(|l| {
            serde_json::json!({"type": "Feature", "properties": {},
                "geometry": {"type": "LineString", "coordinates": l}})
        })
        .collect();
    let fc = serde_json::json!({"type": "FeatureCollection", "features": features});
    fs::write(path, serde_json::to_string(&fc).unwrap()).unwrap();
}

/// One CSV file as (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], row: &[String], name: &str) -> f64 {
    let i = h
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"));
    row[i]
        .parse()
        .unwrap_or_else(|_| panic!("{name} = `{}`", row[i]))
}

/// An en-echelon set on a surface: `n` segments of length `l`, centres every `s` metres along a
/// PDZ of azimuth `phi_deg` from `start`, each rotated `omega_deg` clockwise from the PDZ (dextral
/// R for ω > 0), with seeded noise: spacing jitter `ds` [m], angle `da` [deg], vertex `dv` [m]
/// (planar only). Built by geodesic destinations, so on a curved surface it is exact.
#[allow(clippy::too_many_arguments)]
fn echelon_set(
    surface: Surface,
    start: [f64; 2],
    n: usize,
    l: f64,
    s: f64,
    omega_deg: &[f64],
    phi_deg: f64,
    noise: (f64, f64, f64),
    seed: u64,
) -> Vec<Vec<[f64; 2]>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let g = |sd: f64, rng: &mut ChaCha8Rng| {
        if sd > 0.0 {
            Normal::new(0.0, sd).unwrap().sample(rng)
        } else {
            0.0
        }
    };
    let phi = phi_deg.to_radians();
    (0..n)
        .map(|i| {
            let along = i as f64 * s + g(noise.0, &mut rng);
            let c = surface.destination(start, phi, along);
            // the PDZ's local azimuth at c
            let phi_c = surface.azimuth(c, surface.destination(start, phi, along + 100.0));
            let w = omega_deg[i % omega_deg.len()] + g(noise.1, &mut rng);
            let a = phi_c + w.to_radians();
            let p0 = surface.destination(c, a + std::f64::consts::PI, l / 2.0);
            // the segment from p0 through c: 11 vertices
            let az0 = surface.azimuth(p0, c);
            (0..=10)
                .map(|k| {
                    let mut p = surface.destination(p0, az0, l * k as f64 / 10.0);
                    if !surface.is_geographic() {
                        p[0] += g(noise.2, &mut rng);
                        p[1] += g(noise.2, &mut rng);
                    }
                    p
                })
                .collect()
        })
        .collect()
}

#[test]
fn echelon_set_in_metres_gives_back_omega_and_s_with_noise() {
    let d = tempfile::tempdir().unwrap();
    // 8 dextral R segments, ω = 22° ± 1.5°, S = 1000 m ± 50 m, 5 m vertex noise
    let set = echelon_set(
        Surface::Plane,
        [500_000.0, 4_100_000.0],
        8,
        700.0,
        1000.0,
        &[22.0],
        63.0,
        (50.0, 1.5, 5.0),
        11,
    );
    write_lines(&d.path().join("set.geojson"), &set);
    let stdout = ok(&riedel(
        d.path(),
        &[
            "traces",
            "set.geojson",
            "--crs-units",
            "m",
            "--sense",
            "dextral",
            "--out",
            "out",
            "--catalogue-out",
            "row.csv",
            "--quiet",
        ],
    ));
    assert!(stdout.contains("PDZ azimuth"), "{stdout}");
    let (h, rows) = read_csv(&d.path().join("out/summary.csv"));
    let r = &rows[0];
    // tolerances: 3 standard errors (ω: 1.5°/√8 = 0.53°; S: the mean gap's sd ≈ 50·√2/7 = 10 m)
    // plus the PDZ fit's own error
    assert!(
        (col(&h, r, "omega_mean_deg") - 22.0).abs() < 1.6 + 3.0 * col(&h, r, "pdz_azimuth_sd_deg")
    );
    assert!((col(&h, r, "spacing_mean_m") - 1000.0).abs() < 40.0);
    assert!((col(&h, r, "pdz_azimuth_deg") - 63.0).abs() < 1.0);
    assert!(
        (col(&h, r, "length_mean_m") - 700.0).abs() < 5.0,
        "length along the noisy trace"
    );
    assert_eq!(r[h.iter().position(|c| c == "classes").unwrap()], "R:8");
    // per-segment CSV: 8 rows, units in the names, S to the next on all but the last
    let (sh, srows) = read_csv(&d.path().join("out/segments.csv"));
    assert_eq!(srows.len(), 8);
    for c in [
        "omega_deg",
        "length_m",
        "along_pdz_m",
        "spacing_to_next_m",
        "centre_x_m",
    ] {
        assert!(sh.iter().any(|x| x == c), "{c} missing in {sh:?}");
    }
    let last = &srows[7];
    assert_eq!(
        last[sh.iter().position(|c| c == "spacing_to_next_m").unwrap()],
        ""
    );
    // GeoJSON: the 8 segments and the PDZ with their properties
    let gj: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("out/traces.geojson")).unwrap())
            .unwrap();
    let f = gj["features"].as_array().unwrap();
    assert_eq!(f.len(), 9);
    assert_eq!(f[8]["properties"]["kind"], "pdz");
    assert_eq!(f[0]["properties"]["class"], "R");
    assert!(f[0]["properties"]["omega_deg"].as_f64().unwrap() > 15.0);
    assert!(f[0]["properties"]["spacing_to_next_m"].as_f64().unwrap() > 800.0);
    // SVG map
    let svg = fs::read_to_string(d.path().join("out/map.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(svg.matches("<polyline").count(), 9);
    assert!(
        svg.contains(">N</text>") && svg.contains("m</text>"),
        "north arrow, scale bar"
    );
    // the catalogue row: ranges of |ω| and S, read unchanged by riedel invert
    let (ch, crows) = read_csv(&d.path().join("row.csv"));
    let c = &crows[0];
    assert_eq!(
        c[ch.iter().position(|x| x == "spacing_dist").unwrap()],
        "uniform"
    );
    assert!((col(&ch, c, "spacing_lo_m") - col(&h, r, "spacing_min_m")).abs() < 0.11);
    assert!((col(&ch, c, "omega_hi_deg") - col(&h, r, "omega_max_deg")).abs() < 0.0011);
    assert_eq!(c[ch.iter().position(|x| x == "id").unwrap()], "set");
    let inv = ok(&riedel(
        d.path(),
        &[
            "invert",
            "--catalogue",
            "row.csv",
            "--out",
            "inv",
            "--samples",
            "2000",
            "--quiet",
        ],
    ));
    assert!(inv.contains("set "), "{inv}");
    let (th, trows) = read_csv(&d.path().join("inv/thickness.csv"));
    // interval: S ends over f(ω ends) with the published law
    let law = riedel::law::ArctanLaw::PUBLISHED;
    let (slo, shi) = (col(&ch, c, "spacing_lo_m"), col(&ch, c, "spacing_hi_m"));
    let (olo, ohi) = (col(&ch, c, "omega_lo_deg"), col(&ch, c, "omega_hi_deg"));
    let f_lo = law.eval(olo.to_radians()).min(law.eval(ohi.to_radians()));
    let f_hi = law.eval(olo.to_radians()).max(law.eval(ohi.to_radians()));
    assert!((col(&th, &trows[0], "interval_lo_m") - slo / f_hi).abs() < 1.0);
    assert!((col(&th, &trows[0], "interval_hi_m") - shi / f_lo).abs() < 1.0);
}

#[test]
fn sense_signs_omega_and_names_r_rprime_p() {
    let d = tempfile::tempdir().unwrap();
    // a sinistral set: anticlockwise R at −18° (azimuth), one R' at −70°, one P at +12°
    let set = echelon_set(
        Surface::Plane,
        [0.0, 0.0],
        6,
        500.0,
        800.0,
        &[-18.0, -18.0, -70.0, -18.0, 12.0, -18.0],
        0.0,
        (0.0, 0.0, 0.0),
        1,
    );
    write_lines(&d.path().join("sin.geojson"), &set);
    let args = [
        "traces",
        "sin.geojson",
        "--crs-units",
        "m",
        "--sense",
        "sinistral",
        "--pdz-azimuth-deg",
        "0",
        "--out",
        "o",
    ];
    let out = riedel(d.path(), &args);
    let stdout = ok(&out);
    let (h, rows) = read_csv(&d.path().join("o/segments.csv"));
    let classes: Vec<&str> = rows
        .iter()
        .map(|r| r[h.iter().position(|c| c == "class").unwrap()].as_str())
        .collect();
    assert_eq!(classes, ["R", "R", "R'", "R", "P", "R"]);
    let om: Vec<f64> = rows.iter().map(|r| col(&h, r, "omega_deg")).collect();
    for (o, e) in om.iter().zip([18.0, 18.0, 70.0, 18.0, -12.0, 18.0]) {
        assert!((o - e).abs() < 1e-6, "{om:?}");
    }
    for r in &rows[..5] {
        assert!((col(&h, r, "spacing_to_next_m") - 800.0).abs() < 1e-6);
    }
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("warning: segments of several classes"),
        "{stdout}"
    );
    // the same map read as dextral: every R becomes a P, and the sense is questioned
    let mut a = args.to_vec();
    a[5] = "dextral";
    let stdout = ok(&riedel(d.path(), &a));
    assert!(
        stdout.contains("is --sense right?") || stdout.contains("several classes"),
        "{stdout}"
    );
    let (h, rows) = read_csv(&d.path().join("o/segments.csv"));
    assert!((col(&h, &rows[0], "omega_deg") + 18.0).abs() < 1e-6);
}

/// A trace of straight pieces: lengths [m], turns between them [deg, + clockwise].
fn zigzag(start: [f64; 2], lengths: &[f64], turns: &[f64], noise: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nz = Normal::new(0.0, noise.max(1e-12)).unwrap();
    let mut p = start;
    let mut az = 100f64.to_radians();
    let mut v = vec![p];
    for (i, l) in lengths.iter().enumerate() {
        for k in 1..=20 {
            let f = l * k as f64 / 20.0;
            let mut q = [p[0] + f * az.sin(), p[1] + f * az.cos()];
            if k < 20 && noise > 0.0 {
                q[0] += nz.sample(&mut rng);
                q[1] += nz.sample(&mut rng);
            }
            v.push(q);
        }
        p = [p[0] + l * az.sin(), p[1] + l * az.cos()];
        *v.last_mut().unwrap() = p;
        if i < turns.len() {
            az += turns[i].to_radians();
        }
    }
    v
}

#[test]
fn segmented_fault_gives_back_segment_lengths_and_azimuth_changes() {
    let d = tempfile::tempdir().unwrap();
    let lengths = [12e3, 19e3, 8e3, 21e3, 15e3];
    let turns = [18.0, -22.0, 15.0, -20.0];
    // 30 m vertex noise, well under the 300 m tolerance
    write_lines(
        &d.path().join("fault.geojson"),
        &[zigzag([0.0, 0.0], &lengths, &turns, 30.0, 5)],
    );
    let stdout = ok(&riedel(
        d.path(),
        &[
            "traces",
            "fault.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
            "--tolerance-m",
            "300",
            "--out",
            "o",
            "--catalogue-out",
            "row.csv",
            "--quiet",
        ],
    ));
    assert!(stdout.contains("fault"), "{stdout}");
    let (h, rows) = read_csv(&d.path().join("o/segments.csv"));
    assert_eq!(rows.len(), 5, "{rows:?}");
    for (r, l) in rows.iter().zip(lengths) {
        // the noisy trace is a little longer than its straight pieces
        assert!((col(&h, r, "length_m") - l).abs() < 0.01 * l, "{r:?}");
    }
    for (r, t) in rows.iter().zip(turns) {
        assert!(
            (col(&h, r, "azimuth_change_to_next_deg") - t.abs()).abs() < 0.5,
            "{r:?}"
        );
    }
    let (ch, c) = read_csv(&d.path().join("row.csv"));
    let c = &c[0];
    assert_eq!(
        c[ch.iter().position(|x| x == "measured").unwrap()],
        "segment_length"
    );
    assert_eq!(
        c[ch.iter().position(|x| x == "spacing_dist").unwrap()],
        "normal"
    );
    assert_eq!(
        c[ch.iter().position(|x| x == "interval_rule").unwrap()],
        "mean_angle"
    );
    assert!((col(&ch, c, "spacing_mean_m") - 15e3).abs() < 150.0);
    assert!((col(&ch, c, "omega_mean_deg") - 18.75).abs() < 0.5);
    // the longer segments: merging those under 10 km leaves four
    ok(&riedel(
        d.path(),
        &[
            "traces",
            "fault.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
            "--tolerance-m",
            "300",
            "--min-segment-m",
            "10000",
            "--out",
            "o2",
            "--quiet",
        ],
    ));
    let (_, rows) = read_csv(&d.path().join("o2/segments.csv"));
    assert_eq!(rows.len(), 4);
    // given breakpoints: at the true bends
    ok(&riedel(
        d.path(),
        &[
            "traces",
            "fault.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
            "--breaks-m",
            "12000,31000",
            "--out",
            "o3",
            "--quiet",
        ],
    ));
    let (h, rows) = read_csv(&d.path().join("o3/segments.csv"));
    assert_eq!(rows.len(), 3);
    assert!((col(&h, &rows[0], "azimuth_change_to_next_deg") - 18.0).abs() < 0.5);
}

#[test]
fn lon_lat_on_earth_is_geodesic() {
    let d = tempfile::tempdir().unwrap();
    // at 45° N, S = 5 km, ω = 15°, PDZ azimuth 80°, 10 segments: 45 km of PDZ
    let set = echelon_set(
        Surface::Wgs84,
        [100.0, 45.0],
        10,
        4000.0,
        5000.0,
        &[15.0],
        80.0,
        (0.0, 0.0, 0.0),
        1,
    );
    write_lines(&d.path().join("ll.geojson"), &set);
    ok(&riedel(
        d.path(),
        &[
            "traces",
            "ll.geojson",
            "--sense",
            "dextral",
            "--out",
            "o",
            "--catalogue-out",
            "row.csv",
            "--quiet",
        ],
    ));
    let (h, rows) = read_csv(&d.path().join("o/summary.csv"));
    let r = &rows[0];
    // exact construction: ω and S come back to 0.02° and 0.05 %
    assert!((col(&h, r, "omega_mean_deg") - 15.0).abs() < 0.02, "{r:?}");
    assert!((col(&h, r, "omega_max_deg") - col(&h, r, "omega_min_deg")).abs() < 0.02);
    assert!((col(&h, r, "spacing_mean_m") - 5000.0).abs() < 2.5, "{r:?}");
    assert!((col(&h, r, "length_mean_m") - 4000.0).abs() < 0.01);
    assert!((col(&h, r, "centre_lat_deg") - 45.0).abs() < 0.2);
    let (ch, c) = read_csv(&d.path().join("row.csv"));
    assert!(
        (col(&ch, &c[0], "centre_lon_deg") - 100.28).abs() < 0.1,
        "{c:?}"
    );
    // GeoJSON in lon/lat, the PDZ a sampled geodesic
    let gj: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("o/traces.geojson")).unwrap())
            .unwrap();
    let pdz = gj["features"].as_array().unwrap().last().unwrap();
    assert_eq!(pdz["geometry"]["coordinates"].as_array().unwrap().len(), 33);
    // the same file read as metres: degrees taken for metres give absurd lengths
    ok(&riedel(
        d.path(),
        &[
            "traces",
            "ll.geojson",
            "--crs-units",
            "m",
            "--sense",
            "dextral",
            "--out",
            "flat",
            "--quiet",
        ],
    ));
    let (h2, r2) = read_csv(&d.path().join("flat/summary.csv"));
    assert!(
        col(&h2, &r2[0], "spacing_mean_m") < 1.0,
        "degrees taken as metres"
    );
}

#[test]
fn lon_lat_on_a_sphere_uses_the_body_radius() {
    let d = tempfile::tempdir().unwrap();
    let r_mars = 3_389_500.0;
    // Memnonia-like: S = 30 km, ω = 11°, near 14° S 160° W
    let set = echelon_set(
        Surface::Sphere { radius_m: r_mars },
        [-161.0, -13.9],
        6,
        25e3,
        30e3,
        &[11.0],
        75.0,
        (0.0, 0.0, 0.0),
        1,
    );
    write_lines(&d.path().join("mars.geojson"), &set);
    for (args, s_expect) in [
        (vec!["--body", "mars"], 30e3),
        (vec!["--radius-m", "3389500"], 30e3),
        // the same degrees on Earth's ellipsoid: S scales with the radius (≈ 1.88×)
        (vec!["--body", "earth"], 30e3 * 6_371_000.0 / r_mars),
    ] {
        let mut a = vec![
            "traces",
            "mars.geojson",
            "--sense",
            "dextral",
            "--out",
            "o",
            "--quiet",
        ];
        a.extend(args.iter());
        ok(&riedel(d.path(), &a));
        let (h, rows) = read_csv(&d.path().join("o/summary.csv"));
        let s = col(&h, &rows[0], "spacing_mean_m");
        let tol = if args[1] == "earth" { 0.01 } else { 1e-4 };
        assert!((s / s_expect - 1.0).abs() < tol, "{args:?}: S = {s}");
        if args[1] != "earth" {
            assert!((col(&h, &rows[0], "omega_mean_deg") - 11.0).abs() < 0.02);
        }
    }
    // --body goes into the catalogue row; --invert prints T
    let base = [
        "traces",
        "mars.geojson",
        "--sense",
        "dextral",
        "--body",
        "mars",
        "--invert",
        "--samples",
        "2000",
        "--quiet",
    ];
    let mut a = base.to_vec();
    a.extend(["--catalogue-out", "row.csv"]);
    let stdout = ok(&riedel(d.path(), &a));
    assert!(
        stdout.contains("thickness (riedel invert on these rows)"),
        "{stdout}"
    );
    assert!(stdout.contains("mars "), "{stdout}");
    let (ch, c) = read_csv(&d.path().join("row.csv"));
    assert_eq!(c[0][ch.iter().position(|x| x == "body").unwrap()], "mars");

    // --json: the same measurement and thickness as the files and `riedel invert --json` on the
    // row written
    let mut a = base.to_vec();
    a.extend(["--json", "--out", "j"]);
    let v: serde_json::Value = serde_json::from_str(&ok(&riedel(d.path(), &a))).unwrap();
    assert_eq!(v["mode"], "echelon");
    let (h, rows) = read_csv(&d.path().join("j/summary.csv"));
    assert_eq!(
        v["summary"][0]["spacing_mean_m"].as_f64().unwrap(),
        col(&h, &rows[0], "spacing_mean_m")
    );
    assert_eq!(v["summary"][0]["sense"], "dextral");
    assert_eq!(v["segments"].as_array().unwrap().len(), 6);
    assert_eq!(v["catalogue"][0]["body"], "mars");
    let inv: serde_json::Value = serde_json::from_str(&ok(&riedel(
        d.path(),
        &[
            "invert",
            "--catalogue",
            "row.csv",
            "--samples",
            "2000",
            "--json",
            "--out",
            "inv",
            "--quiet",
        ],
    )))
    .unwrap();
    assert_eq!(v["thickness"], inv);

    // the old `--fit FIT.json` (hidden) warns and gives what `--law FIT.json` gives
    ok(&riedel(
        d.path(),
        &[
            "-q",
            "fit",
            "--data",
            "table2",
            "--bootstrap",
            "20",
            "--out",
            "fits",
            "--name",
            "f",
            "--reports",
            "r",
        ],
    ));
    let mut old = base.to_vec();
    old.extend(["--fit", "fits/f.json"]);
    let out_old = riedel(d.path(), &old);
    let stdout_old = ok(&out_old);
    assert!(
        String::from_utf8_lossy(&out_old.stderr)
            .contains("--fit is deprecated: use --law FIT.json"),
        "{}",
        String::from_utf8_lossy(&out_old.stderr)
    );
    let mut new = base.to_vec();
    new.extend(["--law", "fits/f.json"]);
    assert_eq!(stdout_old, ok(&riedel(d.path(), &new)));
}

#[test]
fn shapefile_input_with_and_without_prj() {
    let d = tempfile::tempdir().unwrap();
    let set = echelon_set(
        Surface::Plane,
        [0.0, 0.0],
        4,
        500.0,
        1000.0,
        &[25.0],
        90.0,
        (0.0, 0.0, 0.0),
        1,
    );
    {
        let mut w = shapefile::ShapeWriter::from_path(d.path().join("set.shp")).unwrap();
        for l in &set {
            let pts: Vec<shapefile::Point> = l
                .iter()
                .map(|p| shapefile::Point::new(p[0], p[1]))
                .collect();
            w.write_shape(&shapefile::Polyline::new(pts)).unwrap();
        }
        w.finalize().unwrap();
    }
    let e = err(&riedel(
        d.path(),
        &["traces", "set.shp", "--sense", "dextral"],
    ));
    assert!(e.contains("set.shp: no .prj beside the shapefile"), "{e}");
    fs::write(
        d.path().join("set.prj"),
        "PROJCS[\"WGS_1984_UTM_Zone_11N\",GEOGCS[\"GCS_WGS_1984\"]]",
    )
    .unwrap();
    let stdout = ok(&riedel(
        d.path(),
        &["traces", "set.shp", "--sense", "dextral"],
    ));
    assert!(stdout.contains("S = 1000.0 ± 0.0 m"), "{stdout}");
    assert!(stdout.contains("ω = 25.00 ± 0.00 °"), "{stdout}");
}

#[test]
fn bbox_selects_the_features() {
    let d = tempfile::tempdir().unwrap();
    let mut set = echelon_set(
        Surface::Plane,
        [0.0, 0.0],
        5,
        500.0,
        1000.0,
        &[20.0],
        90.0,
        (0.0, 0.0, 0.0),
        1,
    );
    // an unrelated fault far away
    set.push(vec![[50_000.0, 50_000.0], [60_000.0, 52_000.0]]);
    write_lines(&d.path().join("m.geojson"), &set);
    let stdout = ok(&riedel(
        d.path(),
        &[
            "traces",
            "m.geojson",
            "--crs-units",
            "m",
            "--sense",
            "dextral",
            "--bbox",
            "-1000,-1000,5000,1000",
        ],
    ));
    assert!(
        stdout.contains("n 4)") && stdout.contains("ω = 20.00 ± 0.00 °"),
        "{stdout}"
    );
    let e = err(&riedel(
        d.path(),
        &[
            "traces",
            "m.geojson",
            "--crs-units",
            "m",
            "--sense",
            "dextral",
            "--bbox",
            "-9e5,-9e5,-8e5,-8e5",
        ],
    ));
    assert!(
        e.contains("m.geojson: no line feature overlaps the bounding box"),
        "{e}"
    );
}

#[test]
fn bad_inputs_get_clear_errors_and_write_nothing() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let line = |c: &str| {
        format!(
            r#"{{"type":"Feature","properties":{{}},"geometry":{{"type":"LineString","coordinates":{c}}}}}"#
        )
    };
    let fc = |f: Vec<String>| {
        format!(
            r#"{{"type":"FeatureCollection","features":[{}]}}"#,
            f.join(",")
        )
    };
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        ("empty.geojson", fc(vec![]), vec!["--crs-units", "m"], "empty.geojson: the file holds no feature"),
        (
            "points.geojson",
            fc(vec![line("[[0,0],[1,0]]"), r#"{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[0,0]}}"#.into()]),
            vec!["--crs-units", "m"],
            "points.geojson: feature 1: geometry Point is not a line (LineString or MultiLineString)",
        ),
        (
            "zero.geojson",
            fc(vec![line("[[0,0],[100,50]]"), line("[[1000,0],[1100,50]]"), line("[[2000,0],[2000,0]]")]),
            vec!["--crs-units", "m"],
            "zero.geojson: feature 2: line of zero length (fewer than two distinct vertices)",
        ),
        (
            "loop.geojson",
            fc(vec![line("[[0,0],[100,50]]"), line("[[1000,0],[1100,50],[1000,100],[1000,0]]")]),
            vec!["--crs-units", "m"],
            "loop.geojson: feature 1: segment of zero length end to end",
        ),
        (
            "range.geojson",
            fc(vec![line("[[10,10],[10.1,10.05]]"), line("[[10.2,10],[10.3,10.05],[10.4,95]]")]),
            vec![],
            "range.geojson: feature 1, vertex 2: latitude 95 out of range [-90, 90]",
        ),
        (
            "utm.geojson",
            fc(vec![line("[[500000,4100000],[500100,4100050]]"), line("[[501000,4100000],[501100,4100050]]")]),
            vec!["--crs-units", "deg"],
            "utm.geojson: feature 0, vertex 0: longitude 500000 out of range [-180, 360] (projected metres? use --crs-units m)",
        ),
        (
            "cross.geojson",
            fc(vec![line("[[0,0],[100,50]]"), line("[[1000,0],[1100,50]]"), line("[[1050,-50],[1060,100]]")]),
            vec!["--crs-units", "m"],
            "cross.geojson: features 1 and 2 cross at",
        ),
        ("bad.geojson", "{\"type\": \"Feature".into(), vec!["--crs-units", "m"], "bad.geojson: not valid GeoJSON"),
        (
            "pdzonly.geojson",
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"kind":"pdz"},"geometry":{"type":"LineString","coordinates":[[0,0],[0,1000]]}}]}"#.into(),
            vec!["--crs-units", "m"],
            "pdzonly.geojson: no line feature to measure (1 feature(s), the only line a PDZ)",
        ),
        (
            "one.geojson",
            fc(vec![line("[[0,0],[100,50]]")]),
            vec!["--crs-units", "m"],
            "one.geojson: an en-echelon set needs at least two segments (line features), found 1",
        ),
    ];
    for (name, text, extra, want) in cases {
        fs::write(p.join(name), text).unwrap();
        let mut a = vec![
            "traces",
            name,
            "--sense",
            "dextral",
            "--out",
            "o",
            "--catalogue-out",
            "row.csv",
        ];
        a.extend(extra);
        let e = err(&riedel(p, &a));
        assert!(e.contains(want), "{name}: got `{e}`, want `{want}`");
        assert!(
            !p.join("o").exists() && !p.join("row.csv").exists(),
            "{name}: something was written"
        );
    }
    // a self-crossing fault in segmented mode
    fs::write(
        p.join("self.geojson"),
        fc(vec![line("[[0,0],[1000,0],[1000,1000],[500,-500]]")]),
    )
    .unwrap();
    let e = err(&riedel(
        p,
        &[
            "traces",
            "self.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
            "--tolerance-m",
            "10",
            "--out",
            "o",
        ],
    ));
    assert!(
        e.contains("self.geojson: feature 0 crosses itself at"),
        "{e}"
    );
    assert!(!p.join("o").exists());
    // options that do not fit the mode
    let e = err(&riedel(p, &["traces", "self.geojson", "--crs-units", "m"]));
    assert!(e.contains("needs the sense of slip"), "{e}");
    let e = err(&riedel(
        p,
        &[
            "traces",
            "self.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
        ],
    ));
    assert!(e.contains("needs --tolerance-m"), "{e}");
}

/// The error of the measurements on a curved surface, quoted in docs/traces.md:
/// `cargo test --test traces geodesic_error -- --nocapture`.
#[test]
fn geodesic_error_against_the_exact_geodesic() {
    use geo::{Distance, GeodesicMeasure, HaversineMeasure, Point};
    // 1. the sphere (haversine) against Karney's exact geodesic with zero flattening
    let r = 3_389_500.0;
    let exact = GeodesicMeasure::new(r, 0.0);
    let hav = HaversineMeasure::new(r);
    let mut worst_sphere: f64 = 0.0;
    for (a, b) in [
        ([0.0, 0.0], [0.5, 0.3]),
        ([-161.0, -13.9], [-158.0, -13.0]),
        ([10.0, 80.0], [40.0, 85.0]),
        ([0.0, 0.0], [0.0001, 0.0001]),
    ] {
        let e = exact.distance(Point::new(a[0], a[1]), Point::new(b[0], b[1]));
        let h = hav.distance(Point::new(a[0], a[1]), Point::new(b[0], b[1]));
        worst_sphere = worst_sphere.max((h / e - 1.0).abs());
    }
    println!(
        "sphere (haversine) vs exact geodesic, f = 0: worst relative error {worst_sphere:.1e}"
    );
    assert!(worst_sphere < 1e-9);
    // 2. a sphere for the Earth, against WGS84 (what --radius-m 6371000 would cost on Earth)
    let wgs = Surface::Wgs84;
    let sph = Surface::Sphere {
        radius_m: 6_371_000.0,
    };
    let mut worst_earth: f64 = 0.0;
    for lat in [0.0, 30.0, 45.0, 60.0] {
        for az in [0.0f64, 45.0, 90.0] {
            let a = [0.0, lat];
            let b = wgs.destination(a, az.to_radians(), 50e3);
            worst_earth = worst_earth.max((sph.distance(a, b) / 50e3 - 1.0).abs());
        }
    }
    println!(
        "sphere R = 6371 km for the Earth vs WGS84, 50 km lines: worst {:.2} %",
        100.0 * worst_earth
    );
    assert!(worst_earth > 1e-3 && worst_earth < 6e-3);
    // 3. the local plane (azimuthal equidistant about the set's centre), used for the projection
    // of the centres on the PDZ: S read in the plane against the geodesic distance between the
    // feet of the centres, for centres 0.5 % of the radius off the PDZ, 50 km apart, 100 km out
    let f = riedel::traces::Frame::new(wgs, [100.0, 45.0]);
    let mut worst_plane: f64 = 0.0;
    for off in [-0.005f64, 0.005] {
        let off_m = off * 6_371_000.0;
        let s0 = 100e3;
        // offset perpendicular to the PDZ at each foot (its local azimuth minus 90°)
        let east = 90f64.to_radians();
        let off_at = |s: f64| {
            let foot = wgs.destination(f.origin, east, s);
            let az = wgs.azimuth(foot, wgs.destination(f.origin, east, s + 100.0));
            wgs.destination(foot, az - std::f64::consts::FRAC_PI_2, off_m)
        };
        let (p1, p2) = (off_at(s0), off_at(s0 + 50e3));
        let (q1, q2) = (f.to_local(p1), f.to_local(p2));
        let s_plane = q2[0] - q1[0];
        worst_plane = worst_plane.max((s_plane / 50e3 - 1.0).abs());
    }
    println!(
        "local plane: S between centres 32 km off a PDZ, 100–150 km from the centre: worst {:.1e}",
        worst_plane
    );
    assert!(worst_plane < 1e-4);
}

/// The DEM loop: a crack field with a known en-echelon array, measured by `riedel measure`
/// (a Yade crack file), written as maps with `--geojson`, measured again by `riedel traces`: the
/// same ω (kept fractures) and S (longer fractures, crossings of the fault trace).
#[test]
fn dem_fractures_round_trip_through_traces() {
    use rand::Rng;
    let d = tempfile::tempdir().unwrap();
    let (t, top, omega, spacing) = (100.0f64, 100.0f64, 30f64.to_radians(), 160.0f64);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let across = Normal::new(0.0, 2.0).unwrap();
    let mut text = String::from("iter time p0 p1 p2 type size norm0 norm1 norm2 nrg\n");
    let (ux, uy) = (omega.sin(), omega.cos());
    for k in 0..6 {
        let y0 = k as f64 * spacing;
        for _ in 0..300 {
            let s = rng.random_range(-t..t);
            let dd = across.sample(&mut rng);
            let z = top - rng.random_range(0.0..0.2 * t);
            let (x, y) = (s * ux + dd * uy, y0 + s * uy - dd * ux);
            text.push_str(&format!("100 0.1 {x} {y} {z} 1 5 1 0 0 1\n"));
        }
    }
    for _ in 0..600 {
        let x = rng.random_range(-1.5 * t..1.5 * t);
        let y = rng.random_range(-1.5 * t..5.0 * spacing + 1.5 * t);
        let z = top - rng.random_range(0.0..0.25 * t);
        text.push_str(&format!("50 0.05 {x} {y} {z} 1 5 1 0 0 1\n"));
    }
    fs::write(d.path().join("cracks.txt"), text).unwrap();
    ok(&riedel(
        d.path(),
        &[
            "measure",
            "--yade",
            "cracks.txt",
            "--top-z-m",
            "100",
            "--thickness-m",
            "100",
            "--out",
            "m",
            "--geojson",
            "--quiet",
        ],
    ));
    let mj: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.path().join("m/measure.json")).unwrap())
            .unwrap();
    let dem_omega = mj["measurement"]["omega_mean_deg"].as_f64().unwrap();
    let dem_s = mj["measurement"]["spacing_mean_m"].as_f64().unwrap();
    assert!(
        (dem_omega - 30.0).abs() < 3.0 && (dem_s - spacing).abs() < 20.0,
        "{mj}"
    );
    let traces = |file: &str, out: &str| {
        ok(&riedel(
            d.path(),
            &[
                "traces",
                file,
                "--crs-units",
                "m",
                "--sense",
                "dextral",
                "--spacing-at",
                "crossing",
                "--out",
                out,
                "--quiet",
            ],
        ));
        let (h, r) = read_csv(&d.path().join(out).join("summary.csv"));
        (
            col(&h, &r[0], "omega_mean_deg"),
            col(&h, &r[0], "spacing_mean_m"),
            col(&h, &r[0], "pdz_azimuth_deg"),
        )
    };
    let (om, _, az) = traces("m/fractures.geojson", "t1");
    assert!(
        az.abs() < 1e-9 || (az - 180.0).abs() < 1e-9,
        "the PDZ is the fault trace x = 0"
    );
    assert!(
        (om - dem_omega).abs() < 1e-3,
        "ω: traces {om} vs measure {dem_omega}"
    );
    let (_, s, _) = traces("m/fractures_longer.geojson", "t2");
    assert!((s - dem_s).abs() < 0.05, "S: traces {s} vs measure {dem_s}");
}

/// Real data: the shipped GEM clip, two of Table 3's faults (the figures quoted in the README and
/// docs/traces.md), and the rows go through `riedel invert` unchanged.
#[test]
fn gem_clip_segmented_fault_by_fault() {
    let d = tempfile::tempdir().unwrap();
    let gem = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/gem/table3_faults.geojson");
    let gem = gem.to_str().unwrap();
    let seg = [
        "traces",
        gem,
        "--mode",
        "segmented",
        "--tolerance-m",
        "1000",
        "--min-segment-m",
        "5000",
        "--features",
        "4,8",
        "--id",
        "gem",
        "--quiet",
    ];
    let mut a = seg.to_vec();
    a.extend(["--out", "o", "--catalogue-out", "gem.csv"]);
    let stdout = ok(&riedel(d.path(), &a));
    assert!(
        stdout.contains("gem_f4 ") && stdout.contains("gem_f8 "),
        "{stdout}"
    );
    let (h, rows) = read_csv(&d.path().join("o/summary.csv"));
    assert_eq!(rows.len(), 2);
    let expect = [(51.94e3, 4.0, 12.98e3, 17.2), (27.85e3, 3.0, 9.28e3, 23.9)];
    for (r, (len, n, lmean, dmean)) in rows.iter().zip(expect) {
        assert!((col(&h, r, "trace_length_m") - len).abs() < 10.0, "{r:?}");
        assert_eq!(col(&h, r, "n_segments"), n);
        assert!((col(&h, r, "length_mean_m") - lmean).abs() < 10.0, "{r:?}");
        assert!(
            (col(&h, r, "change_mean_deg") - dmean).abs() < 0.05,
            "{r:?}"
        );
    }
    let inv = ok(&riedel(
        d.path(),
        &[
            "invert",
            "--catalogue",
            "gem.csv",
            "--out",
            "inv",
            "--samples",
            "2000",
            "--quiet",
        ],
    ));
    assert!(
        inv.contains("10.01–23.65") && inv.contains("3.14–7.57"),
        "{inv}"
    );
    // --json in segmented mode: one summary row and one catalogue row per fault, the segments
    // of both, numbers where the files have numbers
    let mut a = seg.to_vec();
    a.push("--json");
    let v: serde_json::Value = serde_json::from_str(&ok(&riedel(d.path(), &a))).unwrap();
    assert_eq!(v["mode"], "segmented");
    let summary = v["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 2);
    for (j, r) in summary.iter().zip(&rows) {
        assert_eq!(j["n_segments"].as_f64().unwrap(), col(&h, r, "n_segments"));
        assert_eq!(
            j["change_mean_deg"].as_f64().unwrap(),
            col(&h, r, "change_mean_deg")
        );
        assert!(j["fault_id"].is_string());
    }
    assert_eq!(v["segments"].as_array().unwrap().len(), 7);
    let ids: Vec<&str> = v["catalogue"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["gem_f4", "gem_f8"]);
    assert!(v.get("thickness").is_none());
    // a feature index past the end
    let e = err(&riedel(
        d.path(),
        &[
            "traces",
            gem,
            "--mode",
            "segmented",
            "--tolerance-m",
            "1000",
            "--features",
            "99",
        ],
    ));
    assert!(
        e.contains("feature 99 does not exist (the file has 32 features, 0 to 31)"),
        "{e}"
    );
}

/// A run that fails leaves the previous outputs as they were; parts of a MultiLineString are
/// segments; the vertex fit of the PDZ and normal (sd) rows are there when asked for.
#[test]
fn failed_run_keeps_earlier_outputs_and_options_work() {
    let d = tempfile::tempdir().unwrap();
    let set = echelon_set(
        Surface::Plane,
        [0.0, 0.0],
        5,
        1000.0,
        1000.0,
        &[30.0],
        90.0,
        (0.0, 0.3, 0.0),
        2,
    );
    // one MultiLineString feature holding all five segments
    let fc = serde_json::json!({"type": "FeatureCollection", "features": [{"type": "Feature",
        "properties": {"name": "array"}, "geometry": {"type": "MultiLineString", "coordinates": set}}]});
    fs::write(d.path().join("multi.geojson"), fc.to_string()).unwrap();
    let base = [
        "traces",
        "multi.geojson",
        "--crs-units",
        "m",
        "--sense",
        "dextral",
    ];
    let run = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend(extra);
        riedel(d.path(), &a)
    };
    ok(&run(&[
        "--out",
        "o",
        "--row-dist",
        "sd",
        "--catalogue-out",
        "row.csv",
    ]));
    let (h, rows) = read_csv(&d.path().join("o/segments.csv"));
    assert_eq!(rows.len(), 5, "five parts, five segments");
    assert_eq!(
        rows[0][h.iter().position(|c| c == "name").unwrap()],
        "array"
    );
    let (ch, c) = read_csv(&d.path().join("row.csv"));
    assert_eq!(
        c[0][ch.iter().position(|x| x == "omega_dist").unwrap()],
        "normal"
    );
    assert!(col(&ch, &c[0], "omega_sd_deg") > 0.0);
    // the vertex fit is tilted toward the segments (11 vertices each, L = S, ω = 30°)
    ok(&run(&["--pdz-fit", "vertices", "--out", "v"]));
    let (vh, vr) = read_csv(&d.path().join("v/summary.csv"));
    let tilt = col(&vh, &vr[0], "pdz_azimuth_deg") - 90.0;
    assert!(tilt > 0.5 && tilt < 2.0, "vertex-fit tilt {tilt}°");
    // a failing run (its catalogue path is a directory) writes nothing and keeps o/ as it was
    let before = fs::read_to_string(d.path().join("o/summary.csv")).unwrap();
    let e = err(&run(&[
        "--pdz-azimuth-deg",
        "80",
        "--out",
        "o",
        "--catalogue-out",
        "o",
    ]));
    assert!(e.contains("o is a directory"), "{e}");
    assert_eq!(
        fs::read_to_string(d.path().join("o/summary.csv")).unwrap(),
        before
    );
    let left: Vec<_> = fs::read_dir(d.path().join("o"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    // the four outputs and the set's manifest, no temporary or staging file
    assert_eq!(left.len(), 5, "no temporary left: {left:?}");
    assert!(
        left.iter().any(|f| f == "manifest_traces.json")
            && !left.iter().any(|f| f.to_string_lossy().starts_with('.')),
        "{left:?}"
    );
}

/// A fault mapped in two pieces, given out of order and one reversed: `--one-fault` orders and
/// orients them and measures the bend between the pieces as one more azimuth change.
#[test]
fn one_fault_from_pieces() {
    let d = tempfile::tempdir().unwrap();
    let lengths = [12e3, 19e3, 8e3, 21e3, 15e3];
    let turns = [18.0, -22.0, 15.0, -20.0];
    let v = zigzag([0.0, 0.0], &lengths, &turns, 0.0, 1);
    // split at the end of the second straight piece (20 vertices per piece)
    let a: Vec<[f64; 2]> = v[..=40].to_vec();
    let mut b: Vec<[f64; 2]> = v[40..].to_vec();
    b.reverse();
    write_lines(&d.path().join("pieces.geojson"), &[b, a]);
    ok(&riedel(
        d.path(),
        &[
            "traces",
            "pieces.geojson",
            "--mode",
            "segmented",
            "--crs-units",
            "m",
            "--tolerance-m",
            "300",
            "--one-fault",
            "--out",
            "o",
            "--quiet",
        ],
    ));
    let (h, rows) = read_csv(&d.path().join("o/segments.csv"));
    assert_eq!(rows.len(), 5);
    for ((r, l), t) in rows.iter().zip(lengths).zip(turns.iter().chain([&0.0])) {
        assert!((col(&h, r, "length_m") - l).abs() < 1e-3, "{r:?}");
        if *t != 0.0 {
            assert!(
                (col(&h, r, "azimuth_change_to_next_deg") - t.abs()).abs() < 1e-6,
                "{r:?}"
            );
        }
    }
    let (sh, s) = read_csv(&d.path().join("o/summary.csv"));
    assert_eq!(s.len(), 1);
    assert!((col(&sh, &s[0], "trace_length_m") - 75e3).abs() < 1e-3);
}
