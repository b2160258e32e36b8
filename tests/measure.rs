//! ω and S measured on synthetic crack fields with known answers.
//!
//! Tolerances: ω within ±2° of the drawn angle, S within ±5 % of the drawn spacing (the fields
//! have Gaussian scatter across each segment and 25–75 % uniform background cracks). The tests
//! of DBSCAN specifics set `method = dbscan`; the spectral ones are at the end.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use riedel::dem::measure::{
    DEFAULT_LINK_FACTORS, Layer, MeasureMethod, MeasureOptions, measure, measure_stability,
};
use riedel::dem::{CrackEvent, CrackKind};
use riedel::rng::stream;

const T: f64 = 100.0; // layer thickness [m]
const TOP: f64 = 100.0; // top surface z [m]
const SIZE: f64 = 5.0; // crack size ½(Ra + Rb): 10 diameters across T [m]

fn crack(x: f64, y: f64, z: f64, kind: CrackKind, step: u64) -> CrackEvent {
    CrackEvent {
        step,
        time_s: step as f64 * 1e-3,
        x_m: x,
        y_m: y,
        z_m: z,
        kind,
        size_m: SIZE,
        nx: 1.0,
        ny: 0.0,
        nz: 0.0,
        energy_j: 1.0,
        i: 0,
        j: 1,
    }
}

/// `n_seg` segments at `omega_deg`, crossing x = 0 at y = k·spacing, 2T long, σ = 2 m across,
/// 300 cracks each in the top 0.2 T; 25 % uniform background in the slab; a dense fault-parallel
/// line of cracks below the slab that must be ignored.
fn field(seed: u64, omega_deg: f64, spacing: f64, n_seg: usize) -> Vec<CrackEvent> {
    field_bg(seed, omega_deg, spacing, n_seg, 1.0 / 3.0)
}

/// [`field`] with `bg` background cracks per segment crack (1/3 → 25 % of the slab cracks).
fn field_bg(seed: u64, omega_deg: f64, spacing: f64, n_seg: usize, bg: f64) -> Vec<CrackEvent> {
    let mut rng = stream(seed, 0);
    let across = Normal::new(0.0, 2.0).unwrap();
    let w = omega_deg.to_radians();
    let (ux, uy) = (w.sin(), w.cos());
    let mut v = Vec::new();
    for k in 0..n_seg {
        let y0 = k as f64 * spacing;
        for _ in 0..300 {
            let s = rng.random_range(-T..T);
            let d = across.sample(&mut rng);
            let z = TOP - rng.random_range(0.0..0.2 * T);
            let kind = if rng.random_bool(0.9) {
                CrackKind::Tensile
            } else {
                CrackKind::Shear
            };
            v.push(crack(s * ux + d * uy, y0 + s * uy - d * ux, z, kind, 100));
        }
    }
    let n_bg = (v.len() as f64 * bg).round() as usize;
    let (ylo, yhi) = (-1.5 * T, (n_seg - 1) as f64 * spacing + 1.5 * T);
    for _ in 0..n_bg {
        let x = rng.random_range(-1.5 * T..1.5 * T);
        let y = rng.random_range(ylo..yhi);
        let z = TOP - rng.random_range(0.0..0.25 * T);
        v.push(crack(x, y, z, CrackKind::Tensile, 50));
    }
    // Deep damage along the notch: a fault-parallel band, 0.3 T to 1 T below the surface.
    for _ in 0..3000 {
        let y = rng.random_range(ylo..yhi);
        let x = rng.random_range(-3.0..3.0);
        let z = TOP - rng.random_range(0.3 * T..T);
        v.push(crack(x, y, z, CrackKind::Shear, 10));
    }
    v
}

/// The DBSCAN method with every other option at its default.
fn dbscan() -> MeasureOptions {
    MeasureOptions {
        method: MeasureMethod::Dbscan,
        ..Default::default()
    }
}

fn layer() -> Layer {
    Layer::new(TOP, T)
}

#[test]
fn dextral_field_gives_omega_and_spacing() {
    let cracks = field(1, 35.0, 3.0 * T, 4);
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    let w = m.omega_mean_deg.unwrap();
    let s = m.spacing_mean_m.unwrap();
    eprintln!(
        "dextral: ω = {w:.2} ± {:?}, S = {s:.1} ± {:?}, clusters {}, noise {}",
        m.omega_sd_deg, m.spacing_sd_m, m.n_clusters, m.n_noise
    );
    assert_eq!(m.n_fractures, 4, "{m:#?}");
    assert_eq!((m.n_positive, m.n_negative), (4, 0));
    assert!((w - 35.0).abs() <= 2.0, "ω = {w}");
    assert!((s / (3.0 * T) - 1.0).abs() <= 0.05, "S = {s}");
    assert_eq!(m.n_spacings, 3);
    assert!((m.s_over_t_mean.unwrap() - 3.0).abs() <= 0.15);
    assert!(m.omega_sd_deg.unwrap() < 2.0);
    // The deep cracks are not used; the link is 2 × the median size.
    assert!(m.n_cracks_used < cracks.len() - 2900);
    assert_eq!(m.link_m, Some(2.0 * SIZE));
    for f in m.kept() {
        assert!(f.longer);
        assert!(f.length_m > 1.5 * T && f.length_m < 2.3 * T, "{f:?}");
        assert!(f.width_m > 1.0 && f.width_m < 4.0, "{f:?}");
        assert!(f.n_tensile > f.n_cracks / 2);
    }
}

#[test]
fn sinistral_field_gives_negative_omega() {
    let cracks = field(2, -30.0, 2.5 * T, 5);
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    let w = m.omega_mean_deg.unwrap();
    assert!((w + 30.0).abs() <= 2.0, "ω = {w}");
    assert_eq!((m.n_positive, m.n_negative), (0, 5));
    let s = m.spacing_mean_m.unwrap();
    assert!((s / (2.5 * T) - 1.0).abs() <= 0.05, "S = {s}");
}

#[test]
fn deep_cracks_would_spoil_the_measurement_without_the_slab() {
    // With the slab opened to the whole layer the fault-parallel deep band becomes a fracture
    // at ω ≈ 0: the slab is what keeps it out.
    let cracks = field(3, 35.0, 3.0 * T, 4);
    let opts = MeasureOptions {
        slab_m: Some(T),
        ..dbscan()
    };
    let m = measure(&cracks, &layer(), &opts).unwrap();
    assert!(m.kept().any(|f| f.omega_deg.abs() < 5.0), "{m:#?}");
}

#[test]
fn empty_and_sparse_fields_give_none() {
    let m = measure(&[], &layer(), &dbscan()).unwrap();
    assert_eq!((m.n_cracks_used, m.n_clusters, m.n_fractures), (0, 0, 0));
    assert_eq!(m.link_m, None);
    assert_eq!(m.omega_mean_deg, None);
    assert_eq!(m.spacing_mean_m, None);
    assert_eq!(m.s_over_t_mean, None);

    // One fracture: ω but no sd, no spacing.
    let cracks = field(4, 35.0, 3.0 * T, 1);
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    assert_eq!(m.n_fractures, 1);
    assert!(m.omega_mean_deg.is_some());
    assert_eq!(m.omega_sd_deg, None);
    assert_eq!((m.spacing_mean_m, m.n_spacings), (None, 0));

    // Two fractures: one spacing, no sd.
    let cracks = field(5, 35.0, 3.0 * T, 2);
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    assert_eq!(m.n_spacings, 1);
    assert!(m.spacing_mean_m.is_some());
    assert_eq!(m.spacing_sd_m, None);

    // A handful of cracks: no cluster reaches min_cracks.
    let few: Vec<_> = (0..5)
        .map(|k| crack(k as f64, k as f64, TOP, CrackKind::Tensile, 1))
        .collect();
    let m = measure(&few, &layer(), &dbscan()).unwrap();
    assert_eq!(m.n_fractures, 0);
    assert_eq!(m.omega_mean_deg, None);
}

#[test]
fn max_step_filters_cracks() {
    let cracks = field(6, 35.0, 3.0 * T, 4);
    let opts = MeasureOptions {
        max_step: Some(60), // only the background (step 50) and the deep cracks (step 10)
        ..dbscan()
    };
    let m = measure(&cracks, &layer(), &opts).unwrap();
    assert_eq!(m.n_cracks_used, 400);
    assert_eq!(m.n_fractures, 0);
}

#[test]
fn stability_on_the_synthetic_field_is_small() {
    let cracks = field(7, 35.0, 3.0 * T, 4);
    let st = measure_stability(&cracks, &layer(), &dbscan(), &DEFAULT_LINK_FACTORS).unwrap();
    assert_eq!(st.rows.len(), 3);
    assert_eq!(st.rows[0].measurement.link_m, Some(1.5 * SIZE));
    let (a, b) = (st.omega_rel_spread.unwrap(), st.spacing_rel_spread.unwrap());
    eprintln!("stability: {a:.4} {b:.4}");
    assert!(a < 0.03 && b < 0.03, "{a} {b}");
    assert_eq!(st.n_fractures_range, 0);
    assert!(st.is_stable(0.05));
}

#[test]
fn options_are_validated_and_read_from_toml() {
    let o: MeasureOptions = toml::from_str("link_m = 12.0\nmin_cracks = 20").unwrap();
    assert_eq!((o.link_m, o.min_cracks, o.min_points), (Some(12.0), 20, 4));
    let e = toml::from_str::<MeasureOptions>("link = 12.0").unwrap_err();
    assert!(e.to_string().contains("unknown field `link`"), "{e}");
    let bad = MeasureOptions {
        link_m: Some(-1.0),
        ..dbscan()
    };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "measure.link_m = -1 must be finite and > 0"
    );
    let bad = MeasureOptions {
        slab_m: Some(f64::NAN),
        ..dbscan()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("measure.slab_m = NaN")
    );
    let bad = MeasureOptions {
        longer_fraction: 1.5,
        ..dbscan()
    };
    assert!(measure(&[], &layer(), &bad).is_err());
    let inf = MeasureOptions {
        band_m: Some(f64::INFINITY),
        ..dbscan()
    };
    assert!(inf.validate().is_ok());
    assert!(
        measure_stability(&[], &layer(), &dbscan(), &[0.0])
            .unwrap_err()
            .to_string()
            .contains("factors = 0")
    );
    let bad_layer = Layer::new(0.0, 0.0);
    assert!(measure(&[], &bad_layer, &dbscan()).is_err());
}

#[test]
fn large_field_clusters_quickly() {
    // 10⁵ cracks: the grid DBSCAN must stay O(n) (an O(n²) pass would take minutes here).
    let mut cracks = Vec::new();
    for s in 0..25 {
        cracks.extend(field(100 + s, 35.0, 3.0 * T, 10));
    }
    let cracks: Vec<_> = cracks
        .into_iter()
        .filter(|c| c.z_m >= TOP - 0.25 * T)
        .take(100_000)
        .collect();
    assert!(cracks.len() >= 99_000);
    let t0 = std::time::Instant::now();
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    assert!(t0.elapsed().as_secs_f64() < 20.0, "{:?}", t0.elapsed());
    assert!(m.n_cracks_used > 90_000);
}

#[test]
fn short_arrested_fractures_and_blobs_do_not_set_the_spacing() {
    // Between the 4 long segments, 3 short ones (0.7 T, as arrested by their neighbours) at
    // half spacing, and a dense round blob: S is the spacing of the longer ones, and the blob
    // fails the elongation criterion.
    let mut cracks = field(8, 35.0, 3.0 * T, 4);
    let mut rng = stream(8, 1);
    let w = 35f64.to_radians();
    for k in 0..3 {
        let y0 = (k as f64 + 0.5) * 3.0 * T;
        for _ in 0..120 {
            let s = rng.random_range(-0.35 * T..0.35 * T);
            let d = rng.random_range(-2.0..2.0);
            cracks.push(crack(
                s * w.sin() + d * w.cos(),
                y0 + s * w.cos() - d * w.sin(),
                TOP,
                CrackKind::Tensile,
                100,
            ));
        }
    }
    for _ in 0..300 {
        let r = 0.3 * T * rng.random::<f64>().sqrt();
        let a = rng.random_range(0.0..std::f64::consts::TAU);
        cracks.push(crack(
            -1.2 * T + r * a.cos(),
            4.0 * T + r * a.sin(),
            TOP,
            CrackKind::Shear,
            100,
        ));
    }
    let m = measure(&cracks, &layer(), &dbscan()).unwrap();
    assert_eq!(m.n_fractures, 7, "{m:#?}");
    assert_eq!(m.n_longer, 4);
    let s = m.spacing_mean_m.unwrap();
    assert!((s / (3.0 * T) - 1.0).abs() <= 0.05, "S = {s}");
    let blob = m
        .fractures
        .iter()
        .find(|f| (f.centroid_x_m + 1.2 * T).abs() < 0.1 * T)
        .expect("the blob is a cluster");
    assert!(!blob.kept && blob.elongation < 2.0, "{blob:?}");
    // With every kept fracture counted, the spacing halves.
    let all = MeasureOptions {
        longer_fraction: 0.0,
        ..dbscan()
    };
    let m = measure(&cracks, &layer(), &all).unwrap();
    assert!((m.spacing_mean_m.unwrap() / (1.5 * T) - 1.0).abs() <= 0.05);
}

#[test]
fn stability_check_flags_a_percolating_background() {
    // 75 % background: at the larger link distances the background alone makes core points,
    // DBSCAN merges the segments and the background, and the check must say so.
    let cracks = field_bg(50, 35.0, 3.0 * T, 4, 3.0);
    let st = measure_stability(&cracks, &layer(), &dbscan(), &DEFAULT_LINK_FACTORS).unwrap();
    assert!(
        !st.is_stable(0.1),
        "{:?} {:?}",
        st.omega_rel_spread,
        st.spacing_rel_spread
    );
    // The diagnostic says why: several uniform-background neighbours per link disc.
    let m = &st.rows[2].measurement;
    assert!(
        m.uniform_neighbours.unwrap() > 5.0,
        "{:?}",
        m.uniform_neighbours
    );
    // The clean field's diagnostic is below min_points (4), though it counts the segments'
    // cracks as background too.
    let m = measure(&field(1, 35.0, 3.0 * T, 4), &layer(), &dbscan()).unwrap();
    assert!(
        m.uniform_neighbours.unwrap() < 3.0,
        "{:?}",
        m.uniform_neighbours
    );
}

// ---------------------------------------------------------------------------------------------
// The spectral method (the default).

/// ω and S of the spectral method on `cracks`, with its stability check; panics on failure.
fn spectral_ok(cracks: &[CrackEvent], omega: f64, spacing: f64, n_seg: usize, what: &str) {
    let opts = MeasureOptions::default();
    assert_eq!(opts.method, MeasureMethod::Spectral);
    let m = measure(cracks, &layer(), &opts).unwrap();
    let p = m.spectral.as_ref().expect("a peak");
    let (w, s) = (m.omega_mean_deg.unwrap(), m.spacing_mean_m.unwrap());
    eprintln!(
        "{what}: peak ω = {:.2}, S = {:.1}, P = {:.1}, p = {:.1e}, k = {}; fractures {} ω = {w:.2} ± {:?}, S = {s:.1} ± {:?}",
        p.omega_deg,
        p.spacing_m,
        p.power_norm,
        p.false_alarm,
        p.harmonic,
        m.n_fractures,
        m.omega_sd_deg,
        m.spacing_sd_m
    );
    assert!(
        p.significant && !p.on_edge && p.false_alarm < 1e-6,
        "{what}: {p:?}"
    );
    assert!((p.omega_deg - omega).abs() <= 2.0, "{what}: {p:?}");
    assert!((p.spacing_m / spacing - 1.0).abs() <= 0.05, "{what}: {p:?}");
    assert_eq!(m.n_fractures, n_seg, "{what}");
    assert!((w - omega).abs() <= 2.0, "{what}: ω = {w}");
    assert!((s / spacing - 1.0).abs() <= 0.05, "{what}: S = {s}");
    let st = measure_stability(cracks, &layer(), &opts, &DEFAULT_LINK_FACTORS).unwrap();
    assert_eq!(st.rows.len(), 5);
    eprintln!(
        "{what}: stability ω {:?} S {:?}",
        st.omega_rel_spread, st.spacing_rel_spread
    );
    assert!(st.is_stable(0.05), "{what}");
}

#[test]
fn spectral_recovers_dextral_and_sinistral_fields_in_heavy_background() {
    // bg = 1 → 50 % of the slab cracks are background, bg = 3 → 75 % (where DBSCAN percolates).
    for (seed, bg) in [(11, 1.0), (12, 1.0), (13, 3.0), (14, 3.0)] {
        let n = 4 + (seed as usize % 3);
        let c = field_bg(seed, 35.0, 3.0 * T, n, bg);
        spectral_ok(
            &c,
            35.0,
            3.0 * T,
            n,
            &format!("dextral seed {seed} bg {bg}"),
        );
        let c = field_bg(seed + 100, -30.0, 2.5 * T, 5, bg);
        let what = format!("sinistral seed {seed} bg {bg}");
        spectral_ok(&c, -30.0, 2.5 * T, 5, &what);
    }
}

/// `n` uniform cracks over the box |x| ≤ 1.5 T, |y| ≤ 4 T, in the slab.
fn background(seed: u64, n: usize) -> Vec<CrackEvent> {
    let mut rng = stream(seed, 0);
    (0..n)
        .map(|_| {
            let x = rng.random_range(-1.5 * T..1.5 * T);
            let y = rng.random_range(-4.0 * T..4.0 * T);
            crack(
                x,
                y,
                TOP - rng.random_range(0.0..0.2 * T),
                CrackKind::Tensile,
                1,
            )
        })
        .collect()
}

#[test]
fn spectral_finds_no_peak_in_pure_background() {
    // 40 uniform fields: at the default max_false_alarm = 0.01 a calibrated test flags 0.4 of
    // them on average; ≤ 2 is asserted (P(≥ 3) = 0.8 % if calibrated). The median power is
    // ≈ Exp(1)'s, and the false-alarm probabilities are spread over (0, 1].
    let mut flagged = 0;
    let mut ps = Vec::new();
    for seed in 0..40 {
        let c = background(200 + seed, 3000);
        let m = measure(&c, &layer(), &MeasureOptions::default()).unwrap();
        let p = m.spectral.as_ref().unwrap();
        ps.push(p.false_alarm);
        if p.significant {
            flagged += 1;
        } else {
            assert_eq!(
                (m.n_fractures, m.omega_mean_deg, m.spacing_mean_m),
                (0, None, None)
            );
        }
        // Independent uniform cracks: the noise median is Exp(1)'s, ± the scatter of a median over
        // strongly correlated (oversampled) cells.
        let r = p.noise_median / std::f64::consts::LN_2;
        assert!((0.8..1.2).contains(&r), "{p:?}");
    }
    ps.sort_by(f64::total_cmp);
    eprintln!("background: {flagged} of 40 flagged; false-alarm p sorted {ps:.2?}");
    assert!(flagged <= 2, "{flagged}");
    // Calibrated (TRIALS_CALIBRATION): the median false-alarm probability is near 0.5.
    assert!((0.3..0.8).contains(&ps[20]), "median p {}", ps[20]);
    // An empty field: no peak at all.
    let m = measure(&[], &layer(), &MeasureOptions::default()).unwrap();
    assert!(m.spectral.is_none() && m.omega_mean_deg.is_none());
}

#[test]
fn spectral_returns_the_fundamental_not_a_harmonic() {
    // Narrow, regular fractures: S/2 and S/3 have peaks of nearly the same power.
    for seed in 0..3 {
        let mut rng = stream(300 + seed, 0);
        let across = Normal::new(0.0, 0.5).unwrap();
        let w = 40f64.to_radians();
        let mut c = Vec::new();
        for k in 0..6 {
            for _ in 0..200 {
                let s = rng.random_range(-T..T);
                let d = across.sample(&mut rng);
                c.push(crack(
                    s * w.sin() + d * w.cos(),
                    k as f64 * 2.0 * T + s * w.cos() - d * w.sin(),
                    TOP,
                    CrackKind::Tensile,
                    1,
                ));
            }
        }
        let m = measure(&c, &layer(), &MeasureOptions::default()).unwrap();
        let p = m.spectral.as_ref().unwrap();
        eprintln!(
            "harmonic {seed}: S = {:.1}, k = {}",
            p.spacing_m, p.harmonic
        );
        assert!((p.spacing_m / (2.0 * T) - 1.0).abs() <= 0.05, "{p:?}");
        assert!((m.spacing_mean_m.unwrap() / (2.0 * T) - 1.0).abs() <= 0.05);
        assert_eq!(m.n_fractures, 6, "{m:#?}");
    }
}

#[test]
fn spectral_is_deterministic_across_thread_counts() {
    let c = field_bg(21, 35.0, 3.0 * T, 5, 1.0);
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| measure(&c, &layer(), &MeasureOptions::default()).unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn spectral_is_fast_on_a_large_field() {
    // 20 000 slab cracks over 8 segments: well under a second expected (dev profile,
    // opt-level 2); asserted loosely because the test machine is shared.
    let c: Vec<_> = field_bg(31, 35.0, 1.0 * T, 8, 3.0)
        .into_iter()
        .filter(|c| c.z_m >= TOP - 0.25 * T)
        .collect();
    let c: Vec<_> = c.iter().cycle().take(20_000).copied().collect();
    let t0 = std::time::Instant::now();
    let m = measure(&c, &layer(), &MeasureOptions::default()).unwrap();
    let dt = t0.elapsed().as_secs_f64();
    eprintln!("20 000 cracks: {dt:.3} s");
    assert!(dt < 3.0, "{dt}");
    assert!(m.spectral.unwrap().significant);
}

#[test]
fn method_is_read_from_toml() {
    let o: MeasureOptions = toml::from_str("method = \"dbscan\"").unwrap();
    assert_eq!(o.method, MeasureMethod::Dbscan);
    let o: MeasureOptions = toml::from_str("max_false_alarm = 0.001").unwrap();
    assert_eq!(o.method, MeasureMethod::Spectral);
    assert!(toml::from_str::<MeasureOptions>("method = \"radon\"").is_err());
    let bad = MeasureOptions {
        max_false_alarm: 0.0,
        ..Default::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "measure.max_false_alarm = 0 must be in (0, 1]"
    );
    let bad = MeasureOptions {
        s_min_m: Some(50.0),
        s_max_m: Some(40.0),
        ..Default::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("measure.s_max_m = 40")
    );
}
