//! The fractures followed through the offset (`dem::measure::track`) and the wall margins, on
//! synthetic series with a known hierarchy.
//!
//! The field: a box |x| ≤ 2 T, |y| ≤ 9.5 T; long fractures every 3 T crossing the fault at
//! 35°, with a short one halfway between each pair that arrests at 0.7 T while the long ones
//! grow to 2.4 T; uniform background in the slab (50 % or 75 % of the slab cracks at the last
//! offset), deep fault-parallel damage below the slab, oblique damage at both driven end walls
//! and fault-parallel damage along both side walls. A crack's time is the offset at which it
//! formed (drive start 0, speed ½: offset = time).

use rand::Rng;
use rand_distr::{Distribution, Normal};
use riedel::dem::experiment::shear_box::{Series, measure_series};
use riedel::dem::measure::{BoxExtent, Layer, MeasureOptions};
use riedel::dem::{CrackEvent, CrackKind};
use riedel::rng::{Rng as StdRng, stream};

/// Every tolerance of this file.
mod tol {
    /// ω of a set within this of the drawn angle [deg].
    pub const OMEGA_DEG: f64 = 2.0;
    /// S of a set within this fraction of the drawn spacing [-].
    pub const SPACING_REL: f64 = 0.05;
    /// An unsaturated test field (the hierarchy with 50 % or 75 % background) leaves at least
    /// this fraction of the band's T/10 cells intact at every offset: well above the
    /// saturation threshold of 5 % [-].
    pub const INTACT_UNSATURATED_MIN: f64 = 0.25;
}

const T: f64 = 100.0; // layer thickness [m]
const TOP: f64 = 100.0; // top surface z [m]
const SIZE: f64 = 5.0; // crack size ½(Ra + Rb): 10 diameters across T [m]
const HALF_W: f64 = 2.0 * T; // box half-width [m]
const HALF_L: f64 = 9.5 * T; // box half-length [m]
const OMEGA: f64 = 35.0; // strike of the fractures [deg]
const LONG_S: f64 = 3.0 * T; // spacing of the long fractures [m]
/// Offsets of the series [m] (the crack times).
const OFFSETS: [f64; 8] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
/// Length of the long fractures at each offset [T].
const LONG_LEN: [f64; 8] = [0.7, 1.0, 1.8, 2.2, 2.4, 2.4, 2.4, 2.4];
/// Length of the short ones (arrested from the first offset) [T].
const SHORT_LEN: f64 = 0.7;
/// Cracks per metre of trace [1/m].
const PER_M: f64 = 1.5;
/// Marks of the cracks, in `energy_j`, to tell them apart in the assertions.
const MARK_END: f64 = 7.0;
const MARK_SIDE: f64 = 8.0;
const MARK_P: f64 = 9.0;

fn crack(x: f64, y: f64, z: f64, kind: CrackKind, time_s: f64, mark: f64) -> CrackEvent {
    CrackEvent {
        step: (time_s * 1000.0) as u64,
        time_s,
        x_m: x,
        y_m: y,
        z_m: z,
        kind,
        size_m: SIZE,
        nx: 1.0,
        ny: 0.0,
        nz: 0.0,
        energy_j: mark,
        i: 0,
        j: 1,
    }
}

fn layer() -> Layer {
    Layer::new(TOP, T).with_extent(BoxExtent {
        x_min_m: -HALF_W,
        x_max_m: HALF_W,
        y_min_m: -HALF_L,
        y_max_m: HALF_L,
    })
}

/// A straight fracture at `omega_deg` crossing x = 0 at `y0`, whose half-length grows as
/// `len_t(k)`·T/2 at offset k: a crack at distance s from the centre forms at the first
/// offset whose half-length reaches |s|. σ = 2 m across, in the top 0.2 T.
fn grow(
    rng: &mut StdRng,
    v: &mut Vec<CrackEvent>,
    y0: f64,
    omega_deg: f64,
    len_t: &dyn Fn(usize) -> f64,
    mark: f64,
) {
    let across = Normal::new(0.0, 2.0).unwrap();
    let w = omega_deg.to_radians();
    let (ux, uy) = (w.sin(), w.cos());
    let full = len_t(OFFSETS.len() - 1) * T;
    let n = (full * PER_M).round() as usize;
    for _ in 0..n {
        let s: f64 = rng.random_range(-0.5 * full..0.5 * full);
        let Some(k) = (0..OFFSETS.len()).find(|&k| 0.5 * len_t(k) * T >= s.abs()) else {
            continue;
        };
        let d = across.sample(rng);
        let z = TOP - rng.random_range(0.0..0.2 * T);
        v.push(crack(
            s * ux + d * uy,
            y0 + s * uy - d * ux,
            z,
            CrackKind::Tensile,
            OFFSETS[k],
            0.0,
        ));
        v.last_mut().unwrap().energy_j = mark;
    }
}

/// What goes into a field.
#[derive(Clone, Copy)]
struct Spec {
    seed: u64,
    /// Background cracks per fracture crack at the last offset (1 → 50 %, 3 → 75 %).
    bg: f64,
    /// Short arrested fractures between the long ones.
    short: bool,
    /// Damage at the end and side walls.
    walls: bool,
    /// A P-shear linking the fractures at y = 0 and y = 3 T from this offset index on.
    p_shear_at: Option<usize>,
}

fn field(sp: Spec) -> Vec<CrackEvent> {
    let mut rng = stream(sp.seed, 0);
    let mut v = Vec::new();
    let long = |k: usize| LONG_LEN[k];
    for i in -2..=2 {
        grow(&mut rng, &mut v, i as f64 * LONG_S, OMEGA, &long, 0.0);
    }
    if sp.short {
        for i in -2..2 {
            let y0 = (i as f64 + 0.5) * LONG_S;
            grow(&mut rng, &mut v, y0, OMEGA, &|_| SHORT_LEN, 0.0);
        }
    }
    if let Some(k0) = sp.p_shear_at {
        // From (0.3 T, 0.43 T) on the fracture at y = 0, at −10° from +y, to the one at 3 T.
        let th = (-10f64).to_radians();
        let (dx, dy) = (th.sin(), th.cos());
        let across = Normal::new(0.0, 2.0).unwrap();
        let (x0, y0) = (0.3 * T, 0.3 * T / OMEGA.to_radians().tan());
        let r_end = 2.45 * T;
        for _ in 0..(r_end * 1.0) as usize {
            let r = rng.random_range(0.0..r_end);
            let d = across.sample(&mut rng);
            // it forms at once: a through-going shear between the two Riedels
            let k = k0;
            v.push(crack(
                x0 + r * dx + d * dy,
                y0 + r * dy - d * dx,
                TOP - rng.random_range(0.0..0.2 * T),
                CrackKind::Shear,
                OFFSETS[k],
                MARK_P,
            ));
        }
    }
    let n_slab = v.len();
    if sp.walls {
        // Oblique damage at both end walls, within 0.8 T of them, on the fractures' comb
        // (crossing x = 0 at ±9 T): without the margin it is taken for fractures.
        for y0 in [-9.0 * T, 9.0 * T] {
            let before = v.len();
            grow(
                &mut rng,
                &mut v,
                y0,
                40.0,
                &|k| [0.6, 0.8][k.min(1)],
                MARK_END,
            );
            for c in &mut v[before..] {
                c.y_m = c.y_m.clamp(-HALF_L, HALF_L);
            }
            // and a dense patch of cracks at the wall itself, from the first offset
            for _ in 0..600 {
                let x = rng.random_range(-1.5 * T..1.5 * T);
                let y = y0.signum() * (HALF_L - rng.random_range(0.0..0.3 * T));
                v.push(crack(
                    x,
                    y,
                    TOP - rng.random_range(0.0..0.2 * T),
                    CrackKind::Tensile,
                    OFFSETS[0],
                    MARK_END,
                ));
            }
        }
        // Fault-parallel damage along both side walls.
        for xs in [-1.0, 1.0] {
            for _ in 0..1500 {
                let x = xs * (HALF_W - rng.random_range(0.0..0.3 * T));
                let y = rng.random_range(-HALF_L..HALF_L);
                let k = rng.random_range(0..OFFSETS.len());
                v.push(crack(
                    x,
                    y,
                    TOP - rng.random_range(0.0..0.2 * T),
                    CrackKind::Tensile,
                    OFFSETS[k],
                    MARK_SIDE,
                ));
            }
        }
    }
    // Uniform background in the slab, times spread over the offsets.
    let n_bg = (n_slab as f64 * sp.bg).round() as usize;
    for _ in 0..n_bg {
        let x = rng.random_range(-HALF_W..HALF_W);
        let y = rng.random_range(-HALF_L..HALF_L);
        let k = rng.random_range(0..OFFSETS.len());
        v.push(crack(
            x,
            y,
            TOP - rng.random_range(0.0..0.25 * T),
            CrackKind::Tensile,
            OFFSETS[k],
            0.0,
        ));
    }
    // Deep damage along the notch, below the slab.
    for _ in 0..3000 {
        let y = rng.random_range(-HALF_L..HALF_L);
        let x = rng.random_range(-3.0..3.0);
        let k = rng.random_range(0..OFFSETS.len());
        v.push(crack(
            x,
            y,
            TOP - rng.random_range(0.3 * T..T),
            CrackKind::Shear,
            OFFSETS[k],
            0.0,
        ));
    }
    // The engine appends cracks in time order.
    v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    v
}

fn series(cracks: &[CrackEvent], opts: &MeasureOptions) -> Series {
    measure_series(cracks, layer(), 0.0, 0.5, &OFFSETS, opts).unwrap()
}

fn near(got: Option<f64>, want: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: none"));
    assert!(
        (g / want - 1.0).abs() <= tol::SPACING_REL,
        "{what}: {g} for {want}"
    );
}

fn near_deg(got: Option<f64>, want: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: none"));
    assert!((g - want).abs() <= tol::OMEGA_DEG, "{what}: {g} for {want}");
}

fn print(s: &Series, what: &str) {
    for (r, o) in s.rows.iter().zip(&s.tracking.offsets) {
        eprintln!(
            "{what} offset {}: first gen n {} S {:?} k {:?}; all n {} S {:?}; longer n {} S {:?} ω {:?} tracks {:?}; arrested {} between {:?} ({:?}); P links {}",
            r.offset_m,
            r.n_fractures,
            r.spacing_mean_m.map(|x| x.round()),
            r.harmonic,
            r.n_all,
            r.s_all_m.map(|x| x.round()),
            r.n_longer,
            r.s_longer_m.map(|x| x.round()),
            r.omega_longer_deg.map(|x| (10.0 * x).round() / 10.0),
            o.longer_tracks,
            r.n_arrested,
            r.between_mean,
            r.between_arrested_fraction,
            r.n_p_links
        );
    }
}

#[test]
fn a_real_selection_every_other_fracture_arrests() {
    for (seed, bg) in [(1, 1.0), (2, 1.0), (3, 3.0), (4, 3.0)] {
        let what = format!("seed {seed} bg {bg}");
        let c = field(Spec {
            seed,
            bg,
            short: true,
            walls: true,
            p_shear_at: None,
        });
        let s = series(&c, &MeasureOptions::default());
        print(&s, &what);
        let last = s.rows.last().unwrap();
        // All: the 5 long and the 4 short, 1.5 T apart; longer: the 5 long, 3 T apart.
        assert_eq!(last.n_all, 9, "{what}");
        near(last.s_all_m, 0.5 * LONG_S, &what);
        near_deg(last.omega_all_deg, OMEGA, &what);
        assert_eq!(last.n_longer, 5, "{what}");
        near(last.s_longer_m, LONG_S, &what);
        near_deg(last.omega_longer_deg, OMEGA, &what);
        // One fracture between successive longer ones, every one of them arrested.
        assert_eq!(last.between_mean, Some(1.0), "{what}");
        assert_eq!(last.between_arrested_fraction, Some(1.0), "{what}");
        assert_eq!(last.n_arrested, 4, "{what}");
        // Before the long ones reach twice the short ones' length every fracture is "longer";
        // from the third offset (long 1.8 T, short 0.7 T) the set is the long ones, and stays.
        assert_eq!(s.rows[0].n_longer, 9, "{what}");
        assert_eq!(s.tracking.mature_index, Some(2), "{what}");
        assert!(s.rows[2].longer_mature_here);
        let sum = s.tracking.summary(T).unwrap();
        assert!(sum.mature);
        assert_eq!(sum.at_offset_m, OFFSETS[2]);
        assert_eq!(sum.longer.n, 5);
        near(sum.longer.spacing_mean_m, LONG_S, &what);
        // Tracks: the 9 fractures keep their identity through the series.
        assert_eq!(s.tracking.n_tracks, 9, "{what}");
        let mut ids: Vec<u32> = s.tracking.offsets[2].longer_tracks.clone();
        ids.dedup();
        assert_eq!(ids.len(), 5);
        // The long ones grow, the short ones do not.
        for x in &s.tracking.offsets.last().unwrap().fractures {
            let l = x.fracture.trace_length_m / T;
            if x.longer {
                assert!(l > 2.0, "{what}: {x:?}");
            } else {
                assert!(l < 0.9 && x.arrested, "{what}: {x:?}");
            }
        }
        assert_eq!(s.tracking.p_link_index, None, "{what}");
    }
}

#[test]
fn the_harmonic_rule_picking_2s_is_no_selection() {
    // Similar fractures every 1.5 T, all growing. A harmonic ratio low enough that the rule
    // takes 2S: the first-generation S doubles, but every fracture is still in the longer
    // set, none between the longer ones, S_longer = S_all = 1.5 T.
    let c = field(Spec {
        seed: 5,
        bg: 1.0,
        short: false,
        walls: false,
        p_shear_at: None,
    });
    // the same comb at 1.5 T as long fractures
    let mut c2 = c.clone();
    let mut rng = stream(55, 0);
    for i in -2..2 {
        let y0 = (i as f64 + 0.5) * LONG_S;
        let mut v = Vec::new();
        grow(&mut rng, &mut v, y0, OMEGA, &|k| LONG_LEN[k], 0.0);
        // half the crack density: the alternation gives power at 2S
        c2.extend(v.into_iter().step_by(2));
    }
    c2.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let opts = MeasureOptions {
        harmonic_ratio: 0.05,
        ..Default::default()
    };
    let s = series(&c2, &opts);
    print(&s, "harmonic");
    let last = s.rows.last().unwrap();
    assert!(last.harmonic.unwrap() >= 2, "{last:?}");
    assert!(
        last.spacing_mean_m.unwrap() > 1.9 * 0.5 * LONG_S,
        "the first generation takes 2S: {last:?}"
    );
    assert_eq!(last.n_all, 9);
    near(last.s_all_m, 0.5 * LONG_S, "all");
    assert_eq!(last.n_longer, 9);
    near(last.s_longer_m, 0.5 * LONG_S, "longer");
    assert_eq!(last.between_mean, Some(0.0));
    assert_eq!(last.n_arrested, 0);
}

#[test]
fn wall_damage_never_enters_a_measurement() {
    let spec = Spec {
        seed: 6,
        bg: 1.0,
        short: true,
        walls: true,
        p_shear_at: None,
    };
    let c = field(spec);
    let wall = |c: &CrackEvent| c.energy_j == MARK_END || c.energy_j == MARK_SIDE;
    // Band wide open: only the side margin keeps the side damage out.
    for band in [None, Some(f64::INFINITY)] {
        let opts = MeasureOptions {
            band_m: band,
            ..Default::default()
        };
        let s = series(&c, &opts);
        for (k, m) in s.measurements.iter().enumerate() {
            for mem in &m.all_members {
                assert!(!mem.iter().any(|&i| wall(&c[i])), "offset {k}");
            }
            let r = m.region;
            assert!(r.y_min_m >= -HALF_L + T - 1e-9 && r.y_max_m <= HALF_L - T + 1e-9);
            assert!(r.x_min_m >= -HALF_W + 0.5 * T - 1e-9 && r.x_max_m <= HALF_W - 0.5 * T + 1e-9);
            for f in m.kept().chain(&m.all_fractures) {
                assert!(f.centroid_y_m.abs() < HALF_L - T, "{f:?}");
            }
        }
        let used = s.rows.last().unwrap().n_cracks_used;
        let clean = series(
            &field(Spec {
                walls: false,
                ..spec
            }),
            &opts,
        );
        // the same field without the wall damage (but other random draws): as many cracks
        // used within the background's scatter
        let u0 = clean.rows.last().unwrap().n_cracks_used as f64;
        assert!((used as f64 / u0 - 1.0).abs() < 0.05, "{used} vs {u0}");
    }
    // Without the margins the end-wall damage is taken for fractures: the test field holds the
    // artefact the margins remove.
    let open = MeasureOptions {
        end_margin_m: Some(0.0),
        side_margin_m: Some(0.0),
        ..Default::default()
    };
    let s = series(&c, &open);
    let m = s.measurements.last().unwrap();
    let n_wall: usize = m
        .all_members
        .iter()
        .filter(|mem| mem.iter().filter(|&&i| wall(&c[i])).count() * 2 > mem.len())
        .count();
    assert!(n_wall >= 1, "{:#?}", m.all_fractures);
}

#[test]
fn p_shears_linking_two_riedels_are_flagged_when_they_form() {
    for (seed, bg) in [(7, 1.0), (8, 3.0)] {
        let c = field(Spec {
            seed,
            bg,
            short: false,
            walls: true,
            p_shear_at: Some(5),
        });
        let s = series(&c, &MeasureOptions::default());
        print(&s, "P");
        assert_eq!(s.tracking.p_link_index, Some(5), "seed {seed}");
        assert_eq!(s.rows[5].n_p_links, 1);
        let sum = s.tracking.summary(T).unwrap();
        assert_eq!(sum.p_link_offset_m, Some(OFFSETS[5]));
    }
}

#[test]
fn tracking_is_the_same_with_1_and_2_threads() {
    let c = field(Spec {
        seed: 9,
        bg: 1.0,
        short: true,
        walls: true,
        p_shear_at: Some(4),
    });
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| series(&c, &MeasureOptions::default()))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    assert_eq!(a.tracking.rows(), b.tracking.rows());
}

#[test]
fn tracking_options_are_validated() {
    let o: MeasureOptions =
        toml::from_str("end_margin_m = 150.0\nmaturity_offsets = 2\ntrack_min_overlap = 0.5")
            .unwrap();
    assert_eq!(o.end_margin_m, Some(150.0));
    assert_eq!(o.maturity_offsets, 2);
    for (bad, msg) in [
        (
            MeasureOptions {
                track_min_overlap: 0.0,
                ..Default::default()
            },
            "measure.track_min_overlap = 0 must be in (0, 1]",
        ),
        (
            MeasureOptions {
                maturity_offsets: 0,
                ..Default::default()
            },
            "measure.maturity_offsets = 0 must be >= 1",
        ),
        (
            MeasureOptions {
                saturation_intact_fraction: 1.0,
                ..Default::default()
            },
            "measure.saturation_intact_fraction = 1 must be in [0, 1)",
        ),
        (
            MeasureOptions {
                end_margin_m: Some(-1.0),
                ..Default::default()
            },
            "measure.end_margin_m = -1 must be finite and >= 0",
        ),
    ] {
        assert_eq!(bad.validate().unwrap_err().to_string(), msg);
    }
}

#[test]
fn top_view_marks_the_longer_fractures_apart_and_shades_the_excluded_zones() {
    use riedel::report::topview::{
        EXCLUDED_RGB, FRACTURE_RGB, LONGER_RGB, Overlay, TopView, topview_overlay_svg,
    };
    let c = field(Spec {
        seed: 10,
        bg: 1.0,
        short: true,
        walls: true,
        p_shear_at: None,
    });
    let s = series(&c, &MeasureOptions::default());
    print(&s, "top view");
    let k = s.tracking.chosen_index().unwrap();
    let sets = &s.tracking.offsets[k];
    let view = TopView::of_box((-HALF_W, HALF_W), (-HALF_L, HALF_L), TOP, 0.25 * T, T)
        .with_measured(s.measurements[k].region);
    let svg = topview_overlay_svg(&c, &view, Overlay::Tracked(sets, T), "tracked").unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    let hex = |c: (u8, u8, u8)| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
    let lines = |c: (u8, u8, u8)| {
        doc.descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(&hex(c)))
            .count()
    };
    let n_longer = sets.fractures.iter().filter(|x| x.longer).count();
    assert_eq!(n_longer, sets.longer.n);
    // one per longer fracture, and the legend's sample drawn as the plot draws them
    assert_eq!(lines(LONGER_RGB), n_longer + 1, "{:?}", sets.longer_tracks);
    // the 4 arrested ones dashed: each dash is a polyline of the fracture colour
    assert!(lines(FRACTURE_RGB) >= 4);
    let shaded = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some(&hex(EXCLUDED_RGB)))
        .count();
    // left, right, both ends, and the legend's swatch
    assert_eq!(shaded, 5, "{svg:.2000}");
    assert!(svg.contains("longer: 5 fractures"));
    // the saturation test's fraction, as the tracking computed it (the SVG escapes ')
    let intact = format!(
        "intact: {:.1} % of the band&apos;s T/10 cells",
        100.0 * sets.intact_fraction.unwrap()
    );
    assert!(
        svg.contains(&intact) && !svg.contains("SATURATED"),
        "{intact}"
    );
}

/// A uniform carpet of `n` cracks in the slab over the measured region (|x| ≤ 1.5 T,
/// |y| ≤ 8.5 T), formed at offset index `k0`: the band is cracked all over.
fn carpet(c: &mut Vec<CrackEvent>, seed: u64, k0: usize, n: usize) {
    let mut rng = stream(seed, 1);
    for _ in 0..n {
        c.push(crack(
            rng.random_range(-1.5 * T..1.5 * T),
            rng.random_range(-8.5 * T..8.5 * T),
            TOP - rng.random_range(0.0..0.2 * T),
            CrackKind::Tensile,
            OFFSETS[k0],
            0.0,
        ));
    }
    c.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
}

#[test]
fn the_intact_fraction_counts_the_cells_without_a_measured_crack() {
    use riedel::dem::measure::track::{SATURATION_CELL_FRACTION, Snapshot, intact_fractions};
    // The measured region: |x| ≤ 1.5 T (the band; the side margin leaves 1.5 T), |y| ≤ 8.5 T
    // (1 T from the end walls): 30 × 170 cells of T/10.
    let cell = SATURATION_CELL_FRACTION * T;
    let (nx, ny) = (30usize, 170usize);
    let mut c = Vec::new();
    // one crack at the centre of every 100th cell ...
    for k in (0..nx * ny).step_by(100) {
        let (ix, iy) = (k % nx, k / nx);
        let x = -1.5 * T + (ix as f64 + 0.5) * cell;
        let y = -8.5 * T + (iy as f64 + 0.5) * cell;
        c.push(crack(x, y, TOP - 1.0, CrackKind::Tensile, 1.0, 0.0));
        // a second one in the same cell counts once
        c.push(crack(
            x + 1.0,
            y - 1.0,
            TOP - 2.0,
            CrackKind::Tensile,
            1.0,
            0.0,
        ));
    }
    let hit = c.len() / 2;
    // ... and cracks that are not measured: below the slab, in the end margin, in the side
    // margin
    c.push(crack(0.0, 0.0, TOP - 0.5 * T, CrackKind::Shear, 1.0, 0.0));
    c.push(crack(
        0.0,
        HALF_L - 0.5 * T,
        TOP - 1.0,
        CrackKind::Tensile,
        1.0,
        0.0,
    ));
    c.push(crack(
        HALF_W - 0.2 * T,
        0.0,
        TOP - 1.0,
        CrackKind::Tensile,
        1.0,
        0.0,
    ));
    // the last crack alone at a second offset
    c.push(crack(
        -1.45 * T,
        8.45 * T,
        TOP - 1.0,
        CrackKind::Tensile,
        2.0,
        0.0,
    ));
    let m = riedel::dem::measure::measure(&[], &layer(), &MeasureOptions::default()).unwrap();
    let snap = |idx: Vec<usize>, o: f64| Snapshot {
        offset_m: o,
        crack_idx: idx,
        measurement: m.clone(),
    };
    let n = c.len();
    let snaps = [
        snap((0..n - 1).collect(), 1.0),
        snap((0..n).collect(), 2.0),
        snap(vec![], 0.5),
    ];
    let f = intact_fractions(&c, &snaps, &layer(), &MeasureOptions::default());
    let cells = (nx * ny) as f64;
    assert_eq!(f[0], Some(1.0 - hit as f64 / cells));
    assert_eq!(f[1], Some(1.0 - (hit + 1) as f64 / cells));
    assert_eq!(f[2], Some(1.0));
}

#[test]
fn no_longer_set_is_taken_on_a_saturated_field() {
    let opts = MeasureOptions::default();
    // The hierarchy alone, with 50 % and 75 % background: never saturated.
    for (seed, bg) in [(11, 1.0), (12, 3.0)] {
        let c = field(Spec {
            seed,
            bg,
            short: true,
            walls: true,
            p_shear_at: None,
        });
        let s = series(&c, &opts);
        assert_eq!(s.tracking.saturated_index, None, "bg {bg}");
        for r in &s.rows {
            let f = r.intact_fraction.unwrap();
            assert!(
                f > tol::INTACT_UNSATURATED_MIN && !r.saturated,
                "bg {bg}: {f} at {}",
                r.offset_m
            );
        }
        assert_eq!(s.tracking.mature_index, Some(2), "bg {bg}");
    }
    // The band cracked all over from the sixth offset (≈ 5 cracks per T/10 cell): the set
    // matures before (offsets 2–4), and the summary says from where the field is saturated.
    let base = field(Spec {
        seed: 13,
        bg: 1.0,
        short: true,
        walls: true,
        p_shear_at: None,
    });
    let mut c = base.clone();
    carpet(&mut c, 13, 5, 25_000);
    let s = series(&c, &opts);
    print(&s, "saturated from 5");
    assert_eq!(s.tracking.saturated_index, Some(5));
    for (k, r) in s.rows.iter().enumerate() {
        assert_eq!(r.saturated, k >= 5, "offset {k}");
        if k >= 5 {
            assert!(r.intact_fraction.unwrap() < opts.saturation_intact_fraction);
        }
    }
    assert_eq!(s.tracking.mature_index, Some(2));
    assert_eq!(s.tracking.mature_until_index, Some(4));
    let sum = s.tracking.summary(T).unwrap();
    assert!(sum.mature);
    assert_eq!(sum.at_offset_m, OFFSETS[2]);
    assert_eq!(sum.longer.n, 5);
    near(sum.longer.spacing_mean_m, LONG_S, "before saturation");
    assert_eq!(sum.saturated_from_offset_m, Some(OFFSETS[5]));
    assert!(sum.intact_fraction.unwrap() > opts.saturation_intact_fraction);
    // Saturated from the second offset, before the set could mature: no mature set, and the
    // summary's (not mature) set is the first offset's, the only one before saturation.
    let mut c = base;
    carpet(&mut c, 14, 1, 25_000);
    let s = series(&c, &opts);
    assert_eq!(s.tracking.saturated_index, Some(1));
    assert_eq!(s.tracking.mature_index, None);
    assert!(s.rows.iter().all(|r| !r.longer_mature_here));
    let sum = s.tracking.summary(T).unwrap();
    assert!(!sum.mature);
    assert_eq!(sum.at_offset_m, OFFSETS[0]);
    // With the test off (threshold 0) the same field is never saturated.
    let off = MeasureOptions {
        saturation_intact_fraction: 0.0,
        ..Default::default()
    };
    let s = series(&c, &off);
    assert_eq!(s.tracking.saturated_index, None);
    assert!(s.rows.iter().all(|r| !r.saturated));
}
