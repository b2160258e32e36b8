//! The figures a referee passes.
//!
//! * The figures shipped in `reports/` (written by `riedel report` and the sweeps the README
//!   names) are readable: no two texts overlap and no text leaves the canvas. The text boxes are
//!   estimated from DejaVu Sans advance widths (`riedel::report::svg::text_width_px`).
//! * Each check of `riedel::report::svg` catches the defect it is for, on a small SVG made to
//!   have it (a cut label, a tick label drawn twice, touching tick labels, "8.0, 7.0", a unit in
//!   parentheses, a missing panel letter).
//! * Every figure this build draws passes every check (`figure_problems`) at several input
//!   sizes: fig8 without a fit, with one and with thirty series; fig8a and fig7 with a few points
//!   and with many; top views of a short box, the paper's, a box 24 T long and a wide one, with a
//!   measurement and with the tracked sets; the resolution figure. Set `RIEDEL_FIGURES_OUT=DIR`
//!   to keep what the tests draw.
//!
//! Figures written by the binary in a temporary project are checked in `tests/cli.rs`
//! (`riedel report`, `riedel sweep`).

mod common;

use std::path::Path;

use rand::Rng;
use riedel::dataset::{EchelonSet, Material, Method, Mode, Record};
use riedel::dem::experiment::shear_box::measure_series;
use riedel::dem::measure::{BoxExtent, Layer, MeasureOptions};
use riedel::dem::{CrackEvent, CrackKind};
use riedel::fit::{BootstrapOptions, FitOptions, FitResult, bootstrap, fit_set};
use riedel::report::fig7::{Fig7Point, fig7_svg};
use riedel::report::fig8::fig8_svg;
use riedel::report::fig8a::{Fig8aPoint, Fig8aSet, fig8a_svg, table2_points};
use riedel::report::svg::{
    figure_problems, label_problems, panel_letter_problems, text_boxes, tick_axes, tick_problems,
};
use riedel::report::topview::{Overlay, TopView, topview_overlay_svg, topview_svg};

use common::assert_figure_passes;

#[test]
fn every_shipped_figure_is_readable() {
    let reports = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    let n = common::assert_figures_readable(&reports);
    assert!(n >= 10, "only {n} figures under reports/");
}

/// The shipped figures this build draws again (`riedel report`'s, the sweeps' tables and
/// figures taken from their records, the ladder, the bodies') pass every referee check. The top
/// views under `*/dem_standard/` are copies from runs whose folders are gone (drawn by older
/// builds): only readable, above.
#[test]
fn the_shipped_figures_this_build_draws_pass_every_check() {
    let reports = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    let mut problems = Vec::new();
    let mut n = 0;
    let mut dirs: Vec<String> = ["", "refit", "dem_resolution", "dem_box_length", "bodies"]
        .map(String::from)
        .to_vec();
    // every body's and pooled material's folder (`bodies/<body>/`, `bodies/ice_ih/`, …)
    for e in std::fs::read_dir(reports.join("bodies")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() && name != "dem_standard" {
            dirs.push(format!("bodies/{name}"));
        }
    }
    assert!(dirs.iter().any(|d| d == "bodies/ice_ih"), "{dirs:?}");
    for dir in &dirs {
        let Ok(entries) = std::fs::read_dir(reports.join(dir)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "svg") {
                n += 1;
                let svg = std::fs::read_to_string(&p).unwrap();
                for q in figure_problems(&svg) {
                    problems.push(format!("{}: {q}", p.display()));
                }
            }
        }
    }
    assert!(n >= 10, "only {n} figures");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_check_finds_an_overlap_and_a_text_off_the_canvas() {
    let svg = "<svg width=\"200\" height=\"100\" viewBox=\"0 0 200 100\">\n\
        <text x=\"10\" y=\"20\" dy=\"0.5ex\" font-size=\"12\">\nPSS_Tref\n</text>\n\
        <text x=\"30\" y=\"24\" dy=\"0.5ex\" font-size=\"12\">\nTT_20\n</text>\n\
        <text x=\"190\" y=\"60\" dy=\"0.5ex\" font-size=\"12\">\nfar right\n</text>\n</svg>\n";
    let p = riedel::report::svg::text_problems(svg);
    assert!(
        p.iter().any(|m| m.contains("`PSS_Tref` overlaps `TT_20`")),
        "{p:?}"
    );
    assert!(
        p.iter()
            .any(|m| m.contains("`far right` leaves the canvas")),
        "{p:?}"
    );
    assert_eq!(p.len(), 2, "{p:?}");
}

/// An SVG of x tick labels (centred, top-anchored, as plotters writes them) at `xs` [px].
fn x_ticks(labels: &[(&str, f64)]) -> String {
    let mut s = String::from("<svg width=\"900\" height=\"100\" viewBox=\"0 0 900 100\">\n");
    for (t, x) in labels {
        s.push_str(&format!(
            "<text x=\"{x}\" y=\"50\" dy=\"0.76em\" text-anchor=\"middle\" font-size=\"10\">\n{t}\n</text>\n"
        ));
    }
    s + "</svg>\n"
}

/// An SVG of y tick labels (right-aligned, as plotters writes them) at `ys` [px].
fn y_ticks(labels: &[(&str, f64)]) -> String {
    let mut s = String::from("<svg width=\"100\" height=\"900\" viewBox=\"0 0 100 900\">\n");
    for (t, y) in labels {
        s.push_str(&format!(
            "<text x=\"60\" y=\"{y}\" dy=\"0.5ex\" text-anchor=\"end\" font-size=\"10\">\n{t}\n</text>\n"
        ));
    }
    s + "</svg>\n"
}

#[test]
fn the_tick_check_finds_a_label_drawn_twice_touching_labels_and_zero_decimals() {
    // the log axis of a two-system catalogue: "10" twice
    let twice = x_ticks(&[("1", 100.0), ("10", 300.0), ("10", 330.0), ("20", 500.0)]);
    let p = tick_problems(&twice);
    assert!(p.iter().any(|m| m.contains("`10` is drawn twice")), "{p:?}");
    // the top view of a box 24 T long: "-150-100-50 0 50 100150"
    let crowded: Vec<(String, f64)> = [-150, -100, -50, 0, 50, 100, 150]
        .iter()
        .enumerate()
        .map(|(i, v)| (v.to_string(), 100.0 + 21.0 * i as f64))
        .collect();
    let crowded: Vec<(&str, f64)> = crowded.iter().map(|(t, x)| (t.as_str(), *x)).collect();
    let p = tick_problems(&x_ticks(&crowded));
    assert!(
        p.iter().any(|m| m.contains("`100` and `150` touch")),
        "{p:?}"
    );
    // "8.0, 7.0"
    let zeros: Vec<(String, f64)> = (0..9)
        .map(|k| (format!("{k}.0"), 800.0 - 90.0 * k as f64))
        .collect();
    let zeros: Vec<(&str, f64)> = zeros.iter().map(|(t, y)| (t.as_str(), *y)).collect();
    let p = tick_problems(&y_ticks(&zeros));
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("zero decimals"), "{p:?}");
    // the same labels without the decimals, well apart, pass; so do two panels side by side
    let ok = x_ticks(&[
        ("10", 100.0),
        ("20", 200.0),
        ("30", 300.0),
        ("10", 500.0),
        ("20", 600.0),
    ]);
    assert!(tick_problems(&ok).is_empty(), "{:?}", tick_problems(&ok));
    assert_eq!(tick_axes(&ok).len(), 2, "two panels, two axes");
}

#[test]
fn the_label_check_finds_a_cut_label_and_a_unit_in_parentheses() {
    let svg = "<svg width=\"900\" height=\"100\" viewBox=\"0 0 900 100\">\n\
        <text x=\"10\" y=\"20\" font-size=\"12\">\nJohnson and Homestead Valleys (incl. Landers\n</text>\n\
        <text x=\"10\" y=\"40\" font-size=\"12\">\ntwist angle ω (°)\n</text>\n\
        <text x=\"10\" y=\"60\" font-size=\"12\">\nJohnson and Homestead Valleys (incl. Landers…)\n</text>\n\
        <text x=\"10\" y=\"80\" font-size=\"12\">\ntwist angle ω [°] (6 points)\n</text>\n</svg>\n";
    let p = label_problems(svg);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!(
        p[0].contains("(incl. Landers` has unbalanced brackets"),
        "{p:?}"
    );
    assert!(p[1].contains("gives its unit in parentheses"), "{p:?}");
}

#[test]
fn the_panel_check_wants_each_letter_once() {
    let svg = |texts: &[&str]| {
        let mut s = String::from("<svg width=\"900\" height=\"900\" viewBox=\"0 0 900 900\">\n");
        for (i, t) in texts.iter().enumerate() {
            s.push_str(&format!(
                "<text x=\"10\" y=\"{}\" font-size=\"12\">\n{t}\n</text>\n",
                20 + 20 * i
            ));
        }
        s + "</svg>\n"
    };
    assert!(panel_letter_problems(&svg(&["(a) PSS", "(b) TT", "(c) TP"]), 3).is_empty());
    let p = panel_letter_problems(&svg(&["PSS", "(b) TT", "(c) TP"]), 3);
    assert!(p.iter().any(|m| m.contains("(a) starts 0 texts")), "{p:?}");
    let p = panel_letter_problems(&svg(&["(a) PSS", "(b) TT"]), 1);
    assert!(
        p.iter().any(|m| m.contains("(b) on a figure of 1 panels")),
        "{p:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// fig8

fn fit_with_band(set: &EchelonSet) -> FitResult {
    let o = FitOptions::default();
    let mut fit = fit_set(set, &o).unwrap();
    let b = BootstrapOptions {
        replicates: 80,
        ..Default::default()
    };
    fit.bootstrap = Some(bootstrap(set, &o, &fit, &b, &|| {}).unwrap());
    fit
}

/// A digitised series: `n` points of `material` from `source`, named `name`, along the
/// published law.
fn digitised(name: &str, source: &str, material: Material, mode: Mode, n: usize) -> Vec<Record> {
    let law = riedel::law::ArctanLaw::PUBLISHED;
    (0..n)
        .map(|k| {
            let w = (15.0 + 50.0 * k as f64 / n.max(2) as f64).to_radians();
            Record {
                id: format!("{name}#{}", k + 1),
                source: source.into(),
                material,
                method: Method::Digitised,
                mode,
                mode_angle: if mode == Mode::Pss {
                    0.0
                } else {
                    10f64.to_radians()
                },
                thickness: None,
                spacing: None,
                length_unit: None,
                s_over_t: law.eval(w) * (0.8 + 0.05 * (k % 5) as f64),
                omega: w,
                omega_sd: None,
                s_over_t_sd: None,
                note: String::new(),
                context: Default::default(),
            }
        })
        .collect()
}

fn texts(svg: &str) -> Vec<String> {
    text_boxes(svg).into_iter().map(|t| t.text).collect()
}

#[test]
fn fig8_passes_without_a_fit_with_one_and_with_thirty_series() {
    let t2 = riedel::dataset::table2();
    // the paper's points alone, no refit, a note from the caller
    let note = "refit not drawn: the all-free fit did not converge; 1188 of 2000 replicates failed";
    let svg = fig8_svg(&t2, None, "Figure 8-b, points only", &[note.into()]).unwrap();
    assert_figure_passes("fig8_no_fit.svg", &svg, 1);
    assert!(texts(&svg).iter().any(|t| t == note));

    // with the refit and its bootstrap
    let fit = fit_with_band(&t2);
    let svg = fig8_svg(&t2, Some(&fit), "Equation 8 refit, Table 2 only", &[]).unwrap();
    assert_figure_passes("fig8_table2_fit.svg", &svg, 1);
    let t = texts(&svg);
    assert!(t.iter().any(|x| x.starts_with("refit: a ")), "{t:?}");
    assert!(
        t.iter().any(|x| x.contains("the refit extrapolates")),
        "{t:?}"
    );
    assert!(
        t.iter().any(|x| x.starts_with("refit to 10 points")),
        "{t:?}"
    );

    // thirty series of every material and mode, to 80°, with a long note
    let mut set = t2.clone();
    let materials = [
        Material::Clay,
        Material::Sand,
        Material::Walnut,
        Material::Gypsum,
        Material::Plexiglas,
        Material::Other,
    ];
    let modes = [Mode::Pss, Mode::Transtension, Mode::Transpression];
    for k in 0..29 {
        let m = materials[k % materials.len()];
        let letter = ((b'A' + (k % 26) as u8) as char).to_string();
        let who = format!("Author{}", letter.repeat(k / 26 + 1));
        set.records.extend(digitised(
            &format!("{who} 19{:02}", 70 + k),
            &format!("{}19{:02}", who.to_lowercase(), 70 + k),
            m,
            modes[k % 3],
            3 + k % 5,
        ));
    }
    set.records.last_mut().unwrap().omega = 78f64.to_radians();
    let fit = fit_with_band(&set);
    let long_note = "a caller's note long enough to wrap: ".repeat(6);
    let svg = fig8_svg(&set, Some(&fit), "thirty series", &[long_note]).unwrap();
    assert_figure_passes("fig8_thirty_series.svg", &svg, 1);
    let t = texts(&svg);
    // one legend entry per series, its source named
    assert_eq!(
        t.iter().filter(|x| x.contains(" points)")).count(),
        30,
        "{t:?}"
    );
    assert!(
        t.iter().any(|x| x == "clay, AuthorA 1970 (3 points)"),
        "{t:?}"
    );
    assert!(
        t.iter()
            .any(|x| x.starts_with("29 laboratory series and 10 marker shapes")),
        "{t:?}"
    );
    // the x axis reaches the point at 78°
    let x = tick_axes(&svg)
        .into_iter()
        .find(|a| a.horizontal)
        .unwrap()
        .labels;
    assert!(x.last().unwrap().0 >= 80.0, "{x:?}");
}

#[test]
fn fig8_marks_riedel_dem_by_shape_not_by_hollow_markers() {
    let mut set = riedel::dataset::table2();
    let mut sim = set.records[3].clone();
    sim.source = "riedel_dem".into();
    sim.method = Method::Simulated;
    set.records.push(sim);
    let svg = fig8_svg(&set, None, "t", &[]).unwrap();
    assert_figure_passes("fig8_riedel_dem.svg", &svg, 1);
    // nothing hollow: no white-filled marker under an outline
    assert!(!svg.contains("fill=\"#FFFFFF\" fill-opacity=\"1\" stroke=\"none\" points"));
    let t = texts(&svg);
    assert!(
        t.iter()
            .any(|x| x == "dem, riedel DEM, longer set (1 point)"),
        "{t:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// fig8a and fig7

fn dem_point(id: &str, set: Fig8aSet, mode: Mode, w: f64, st: f64, stable: bool) -> Fig8aPoint {
    Fig8aPoint {
        id: id.into(),
        set,
        mode,
        omega_deg: w,
        omega_sd_deg: Some(3.0),
        s_over_t: st,
        s_over_t_sd: Some(0.4),
        realizations: 4,
        stable,
    }
}

#[test]
fn fig8a_passes_with_a_few_points_and_with_many_and_is_lettered() {
    let t2 = riedel::dataset::table2();
    let mut few = table2_points(&t2);
    few.push(dem_point(
        "PSS_Tref",
        Fig8aSet::FirstGeneration,
        Mode::Pss,
        34.0,
        1.9,
        true,
    ));
    let svg = fig8a_svg(&few, "Figure 8-a, few").unwrap();
    assert_figure_passes("fig8a_few.svg", &svg, 3);

    let mut many = table2_points(&t2);
    let ids = [
        ("PSS_0.66Tref", Mode::Pss),
        ("PSS_Tref", Mode::Pss),
        ("PSS_1.33Tref", Mode::Pss),
        ("PSS_2Tref", Mode::Pss),
        ("TT_10", Mode::Transtension),
        ("TT_20", Mode::Transtension),
        ("TT_30", Mode::Transtension),
        ("TP_10", Mode::Transpression),
        ("TP_20", Mode::Transpression),
        ("TP_30", Mode::Transpression),
    ];
    for (k, (id, mode)) in ids.iter().enumerate() {
        for (j, set) in [Fig8aSet::FirstGeneration, Fig8aSet::LongerSet]
            .into_iter()
            .enumerate()
        {
            many.push(dem_point(
                id,
                set,
                *mode,
                28.0 + 1.5 * k as f64 + 2.0 * j as f64,
                1.5 + 0.2 * k as f64 + 0.6 * j as f64,
                k % 4 != 3,
            ));
        }
    }
    let svg = fig8a_svg(&many, "Figure 8-a, many").unwrap();
    assert_figure_passes("fig8a_many.svg", &svg, 3);
    let t = texts(&svg);
    assert!(t.iter().any(|x| x == "hollow: unstable"), "{t:?}");
}

#[test]
fn fig7_keeps_its_last_tick_off_the_edge_and_names_the_dem_set() {
    let table2 = riedel::dataset::table2();
    let runs: Vec<riedel::report::dem::DemRun> = Vec::new();
    let mut pts = riedel::report::dem::fig7_points(&runs, &table2, 0.25);
    for (k, th) in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 60.0]
        .iter()
        .enumerate()
    {
        pts.push(Fig7Point::new(
            &format!("TT_{th}"),
            riedel::report::dem::DEM_FIRST_GENERATION,
            *th,
            20.0 + k as f64,
            Some(2.0),
            0.25,
        ));
    }
    for (name, p) in [("fig7_paper.svg", &pts[..3]), ("fig7_many.svg", &pts[..])] {
        let svg = fig7_svg(p, 0.25).unwrap();
        assert_figure_passes(name, &svg, 1);
        let width: f64 = riedel::report::svg::canvas(&svg).unwrap().x1;
        let x = tick_axes(&svg)
            .into_iter()
            .find(|a| a.horizontal)
            .unwrap()
            .labels;
        let last = &x.last().unwrap().1.rect;
        assert!(width - last.x1 >= 15.0, "{name}: {last:?} of {width}");
    }
    let svg = fig7_svg(&pts, 0.25).unwrap();
    assert!(
        texts(&svg)
            .iter()
            .any(|t| t.starts_with("riedel DEM (first generation): 8 transtension runs")),
        "{:?}",
        texts(&svg)
    );
}

// ---------------------------------------------------------------------------------------------
// thickness_bands

#[test]
fn thickness_bands_pass_with_one_two_and_thirty_systems_and_an_axis_too_wide_to_draw() {
    use riedel::inversion::{BandOptions, Catalogue, LawSource, invert_catalogue};
    use riedel::report::thickness::thickness_bands_svg;
    let paper = invert_catalogue(
        &Catalogue::paper(),
        &LawSource::Published,
        &BandOptions::new(2000, 1).unwrap(),
    )
    .unwrap();
    let mut thirty = Vec::new();
    for k in 0..30 {
        let mut r = paper[k % paper.len()].clone();
        r.system.id = format!("{}_{k}", r.system.id);
        thirty.push(r);
    }
    let mut wide = paper[..2].to_vec();
    wide[1].band.quantiles.p2_5 = 1e-247;
    wide[1].band.quantiles.p97_5 = 1e253;
    for (name, results, warned) in [
        ("thickness_bands_1.svg", paper[..1].to_vec(), false),
        ("thickness_bands_2.svg", paper[..2].to_vec(), false),
        ("thickness_bands_30.svg", thirty, false),
        ("thickness_bands_500_decades.svg", wide, true),
    ] {
        let fig = thickness_bands_svg(&results).unwrap();
        assert_figure_passes(name, &fig.svg, 1);
        assert_eq!(
            !fig.warnings.is_empty(),
            warned,
            "{name}: {:?}",
            fig.warnings
        );
        let x = tick_axes(&fig.svg)
            .into_iter()
            .find(|a| a.horizontal)
            .unwrap()
            .labels;
        assert!(x.len() >= 2, "{name}: {x:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Top views

const T: f64 = 100.0;
const TOP: f64 = 100.0;
const OFFSETS: [f64; 6] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];

fn crack(x: f64, y: f64, z: f64, time_s: f64, kind: CrackKind) -> CrackEvent {
    CrackEvent {
        step: (time_s * 1000.0) as u64,
        time_s,
        x_m: x,
        y_m: y,
        z_m: z,
        kind,
        size_m: 5.0,
        nx: 1.0,
        ny: 0.0,
        nz: 0.0,
        energy_j: 0.0,
        i: 0,
        j: 1,
    }
}

/// A box |x| ≤ half_w, |y| ≤ half_l [m] with fractures at 35° every 3 T along the fault, the
/// long ones growing to 2 T, a short one arrested at 0.6 T between each pair, and uniform
/// background in the slab. A crack's time is its offset (drive start 0, speed ½).
fn field(half_w: f64, half_l: f64, seed: u64) -> Vec<CrackEvent> {
    let mut rng = riedel::rng::stream(seed, 0);
    let mut v = Vec::new();
    let w = 35f64.to_radians();
    let (ux, uy) = (w.sin(), w.cos());
    let n_long = ((half_l - T) / (3.0 * T)).floor() as i32;
    for i in -n_long..=n_long {
        for (y0, len) in [
            (i as f64 * 3.0 * T, 2.0 * T),
            ((i as f64 + 0.5) * 3.0 * T, 0.6 * T),
        ] {
            if y0.abs() > half_l - T {
                continue;
            }
            for _ in 0..(len * 1.2) as usize {
                let s: f64 = rng.random_range(-0.5 * len..0.5 * len);
                let k = ((s.abs() / (0.5 * len)) * (OFFSETS.len() - 1) as f64) as usize;
                let d: f64 = rng.random_range(-3.0..3.0);
                let (x, y) = (s * ux + d * uy, y0 + s * uy - d * ux);
                if x.abs() < half_w && y.abs() < half_l {
                    let z = TOP - rng.random_range(0.0..0.2 * T);
                    v.push(crack(x, y, z, OFFSETS[k.min(5)], CrackKind::Tensile));
                }
            }
        }
    }
    for _ in 0..(v.len() / 3) {
        let x = rng.random_range(-half_w..half_w);
        let y = rng.random_range(-half_l..half_l);
        let k = rng.random_range(0..OFFSETS.len());
        let kind = if k % 3 == 0 {
            CrackKind::Shear
        } else {
            CrackKind::Tensile
        };
        v.push(crack(
            x,
            y,
            TOP - rng.random_range(0.0..0.25 * T),
            OFFSETS[k],
            kind,
        ));
    }
    v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    v
}

/// The top views of a box: a measurement (marked unstable when `stable` is false) and, when the
/// tracking chose an offset, the tracked sets.
fn top_views(name: &str, half_w: f64, half_l: f64, stable: bool) -> Vec<(String, String)> {
    let cracks = field(half_w, half_l, 7);
    let layer = Layer::new(TOP, T).with_extent(BoxExtent {
        x_min_m: -half_w,
        x_max_m: half_w,
        y_min_m: -half_l,
        y_max_m: half_l,
    });
    let opts = MeasureOptions::default();
    let series = measure_series(&cracks, layer, 0.0, 0.5, &OFFSETS, &opts).unwrap();
    let k = series.tracking.chosen_index().unwrap_or(OFFSETS.len() - 1);
    let m = &series.measurements[k];
    let view = TopView::of_box((-half_w, half_w), (-half_l, half_l), TOP, m.slab_m, T)
        .with_measured(m.region)
        .with_stability(stable);
    let title = format!("{name}: cracks up to offset {} m, top slab", OFFSETS[k]);
    let mut out = vec![(
        format!("topview_{name}.svg"),
        topview_svg(&cracks, &view, Some(m), &title).unwrap(),
    )];
    if let Some(k) = series.tracking.chosen_index() {
        let sets = &series.tracking.offsets[k];
        out.push((
            format!("topview_longer_{name}.svg"),
            topview_overlay_svg(
                &cracks,
                &view,
                Overlay::Tracked(sets, T),
                &format!("{name}: the tracked sets at offset {} m", OFFSETS[k]),
            )
            .unwrap(),
        ));
    }
    out
}

#[test]
fn top_views_pass_for_a_short_box_the_papers_a_long_one_and_a_wide_one() {
    let mut longer = 0;
    for (name, half_w, half_l) in [
        ("short_4T", 2.0 * T, 2.0 * T),
        // the ends of a generated box are not round (±201.53827 m)
        ("paper_12T", 2.015_382_7 * T, 6.0 * T),
        ("long_24T", 2.0 * T, 12.0 * T),
        ("wide_12Tx6T", 6.0 * T, 3.0 * T),
    ] {
        for (file, svg) in top_views(name, half_w, half_l, false) {
            assert_figure_passes(&file, &svg, 1);
            let t = texts(&svg);
            // the x ticks of the narrow plot: at least two, none touching (checked above)
            let x = tick_axes(&svg)
                .into_iter()
                .find(|a| a.horizontal)
                .unwrap_or_else(|| panic!("{file}: no x ticks"));
            assert!(x.labels.len() >= 2, "{file}");
            if name == "paper_12T" {
                // a 400 m box 300 px wide has room for a label every 100 m at least
                assert!(x.labels.len() >= 5, "{file}: {:?}", x.labels);
            }
            // unstable: flagged on both views
            assert!(t.iter().any(|x| x.starts_with("UNSTABLE")), "{file}: {t:?}");
            if file.starts_with("topview_longer") {
                longer += 1;
            }
        }
    }
    assert!(longer >= 2, "only {longer} tracked views");
}

#[test]
fn a_top_view_explains_p_and_tells_the_two_fracture_lines_apart() {
    use riedel::report::topview::{FRACTURE_RGB, UNUSED_RGB};
    let (half_w, half_l) = (2.0 * T, 6.0 * T);
    let cracks = field(half_w, half_l, 7);
    let layer = Layer::new(TOP, T).with_extent(BoxExtent {
        x_min_m: -half_w,
        x_max_m: half_w,
        y_min_m: -half_l,
        y_max_m: half_l,
    });
    let mut m = riedel::dem::measure::measure(&cracks, &layer, &MeasureOptions::default()).unwrap();
    assert!(m.spectral.is_some(), "the default method is spectral");
    // one kept fracture the spacing does not use
    let f = m.fractures.iter_mut().find(|f| f.kept).unwrap();
    f.longer = false;
    let n_used = m.kept().filter(|f| f.longer).count();
    assert!(n_used >= 2, "{n_used}");
    let view = TopView::of_box((-half_w, half_w), (-half_l, half_l), TOP, m.slab_m, T)
        .with_measured(m.region)
        .with_stability(true);
    let svg = topview_svg(&cracks, &view, Some(&m), "two kinds of fitted fracture").unwrap();
    assert_figure_passes("topview_two_kinds.svg", &svg, 1);
    let t = texts(&svg);
    assert!(!t.iter().any(|x| x.starts_with("UNSTABLE")), "{t:?}");
    assert!(
        t.iter()
            .any(|x| x.starts_with("p = ") && x.contains("false-alarm probability of the peak")),
        "{t:?}"
    );
    assert!(
        t.iter()
            .any(|x| x == &format!("fitted fracture the spacing uses ({n_used})")),
        "{t:?}"
    );
    assert!(
        t.iter()
            .any(|x| x == "fitted fracture, not in the spacing (1)"),
        "{t:?}"
    );
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let hex = |c: (u8, u8, u8)| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
    let lines = |c: (u8, u8, u8)| -> Vec<(String, bool)> {
        doc.descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(&hex(c)))
            .map(|n| {
                let w = n.attribute("stroke-width").unwrap_or("").to_string();
                (
                    w,
                    n.attribute("points").unwrap_or("").split(' ').count() == 2,
                )
            })
            .collect()
    };
    // the spacing's: solid 4 px dark green, one polyline each and the legend's sample
    let used = lines(FRACTURE_RGB);
    assert_eq!(used.len(), n_used + 1, "{used:?}");
    assert!(used.iter().all(|(w, _)| w == "4"), "{used:?}");
    // the other: pale green 2 px dashes (several short polylines), and the legend's dashes
    let other = lines(UNUSED_RGB);
    assert!(other.len() >= 2 + 3, "{other:?}");
    assert!(other.iter().all(|(w, _)| w == "2"), "{other:?}");
    assert_ne!(FRACTURE_RGB, UNUSED_RGB);
}

// ---------------------------------------------------------------------------------------------
// The resolution figure

#[test]
fn the_resolution_figure_is_lettered_and_passes() {
    use riedel::report::dem::{DemRun, LongerSet};
    let run = |id: &str, d: f64, w: f64, stable: bool| DemRun {
        id: id.into(),
        seed: None,
        realizations: 4,
        stable_realizations: 3,
        mode: Mode::Pss,
        theta_deg: 0.0,
        thickness_k: Some(1.0),
        thickness_m: 100.0,
        diameters_across_t: d,
        box_length_over_t: None,
        body: None,
        particles: 100_000,
        offset_over_t: 0.005,
        omega_deg: Some(w),
        omega_sd_deg: Some(2.0),
        s_over_t: Some(1.6),
        s_over_t_sd: Some(0.3),
        n_fractures: 6,
        stable,
        wall_s: 1.0,
        longer: Some(LongerSet {
            omega_deg: w + 4.0,
            omega_sd_deg: Some(3.0),
            s_over_t: 2.4,
            s_over_t_sd: Some(0.4),
            n_fractures: 3,
            offset_over_t: 0.01,
            realizations: 3,
            intact_fraction: Some(0.3),
        }),
    };
    let means = [
        run("PSS_Tref", 10.0, 34.0, true),
        run("PSS_Tref_d14", 14.0, 36.0, true),
        run("PSS_Tref_d20", 20.0, 39.0, false),
        run("TT_20", 10.0, 25.0, true),
        run("TT_20_d14", 14.0, 27.0, true),
    ];
    let svg = riedel::report::resolution::resolution_svg(&means, "resolution").unwrap();
    assert_figure_passes("resolution.svg", &svg, 2);
    assert!(figure_problems(&svg).is_empty());
}

// ---------------------------------------------------------------------------------------------
// On demand

/// Every SVG under `$RIEDEL_CHECK_DIR` passes every check (e.g. after `riedel report`:
/// `RIEDEL_CHECK_DIR=reports cargo test --test figures -- --ignored`).
#[test]
#[ignore = "checks the folder named by RIEDEL_CHECK_DIR"]
fn every_figure_under_the_named_folder_passes() {
    let dir = std::env::var_os("RIEDEL_CHECK_DIR").expect("set RIEDEL_CHECK_DIR");
    let n = common::assert_figures_pass(Path::new(&dir));
    assert!(n > 0, "no figure under {dir:?}");
}

/// The figures drawn again from the shipped inputs (`reports/fit_points.csv`, `fits/*.json`,
/// `reports/fig8a_points.csv`, `reports/fig7_points.csv`, the paper's catalogue), each passing
/// every check; kept under `$RIEDEL_FIGURES_OUT` to look at. Ignored: those files change with
/// every `riedel report`.
#[test]
#[ignore = "draws from the shipped inputs, which riedel report regenerates"]
fn the_figures_drawn_from_the_shipped_inputs_pass() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |rel: &str| std::fs::read_to_string(root.join(rel)).unwrap();
    let set =
        riedel::dataset::parse_csv(read("reports/fit_points.csv").as_bytes(), "fit_points.csv")
            .unwrap();
    for name in ["default", "d_fixed", "dem_weighted"] {
        let fit = FitResult::from_json(&read(&format!("fits/{name}.json"))).unwrap();
        let svg = fig8_svg(&set, Some(&fit), &format!("Equation 8 refit ({name})"), &[]).unwrap();
        assert_figure_passes(&format!("fig8_fit_{name}.svg"), &svg, 1);
    }
    let t2 = riedel::dataset::table2();
    let base = fit_with_band(&t2);
    let svg = fig8_svg(&t2, Some(&base), "Equation 8 refit, Table 2 only", &[]).unwrap();
    assert_figure_passes("fig8_fit_table2_only.svg", &svg, 1);

    for dir in [
        "reports",
        "reports/dem_quick",
        "reports/dem_resolution",
        "reports/dem_variants",
    ] {
        let tag = dir
            .trim_start_matches("reports")
            .trim_start_matches('/')
            .replace('/', "_");
        let tag = if tag.is_empty() {
            tag
        } else {
            format!("{tag}_")
        };
        if root.join(dir).join("fig8a_points.csv").exists() {
            let mut pts = Vec::new();
            let text = read(&format!("{dir}/fig8a_points.csv"));
            let mut r = csv::Reader::from_reader(text.as_bytes());
            for row in r.records() {
                let row = row.unwrap();
                let num = |i: usize| row[i].parse::<f64>().ok();
                pts.push(Fig8aPoint {
                    id: row[0].to_string(),
                    set: match &row[1] {
                        "paper_table2" => Fig8aSet::PaperTable2,
                        "first_generation" => Fig8aSet::FirstGeneration,
                        _ => Fig8aSet::LongerSet,
                    },
                    mode: Mode::parse(&row[2]).unwrap(),
                    omega_deg: num(3).unwrap(),
                    omega_sd_deg: num(4),
                    s_over_t: num(5).unwrap(),
                    s_over_t_sd: num(6),
                    realizations: row[7].parse().unwrap(),
                    stable: &row[8] == "true",
                });
            }
            let svg = fig8a_svg(&pts, "Figure 8-a: S/T against ω, Table 2 and this DEM").unwrap();
            assert_figure_passes(&format!("{tag}fig8a_dem.svg"), &svg, 3);
        }
        let mut pts = Vec::new();
        let text = read(&format!("{dir}/fig7_points.csv"));
        let mut r = csv::Reader::from_reader(text.as_bytes());
        for row in r.records() {
            let row = row.unwrap();
            let source = if row[1].starts_with("riedel") {
                riedel::report::dem::DEM_FIRST_GENERATION
            } else {
                &row[1]
            };
            pts.push(Fig7Point::new(
                &row[0],
                source,
                row[2].parse().unwrap(),
                row[4].parse().unwrap(),
                row[5].parse().ok(),
                0.25,
            ));
        }
        let svg = fig7_svg(&pts, 0.25).unwrap();
        assert_figure_passes(&format!("{tag}fig7_twist_vs_kratio.svg"), &svg, 1);
    }

    use riedel::inversion::{BandOptions, Catalogue, LawSource, invert_each};
    let cat = Catalogue::paper();
    let opts = BandOptions::new(20_000, 1).unwrap();
    let mut laws = vec![("thickness_bands.svg".to_string(), LawSource::Published)];
    for name in ["default", "d_fixed"] {
        let fit = FitResult::from_json(&read(&format!("fits/{name}.json"))).unwrap();
        // a fit that fails the reliability rule inverts nothing
        if let Ok(law) = LawSource::from_fit(&fit, format!("fits/{name}.json")) {
            laws.push((format!("refit_{name}_thickness_bands.svg"), law));
        }
    }
    for (name, law) in laws {
        let results: Vec<_> = invert_each(&cat, &law, &opts)
            .into_iter()
            .filter_map(Result::ok)
            .collect();
        let fig = riedel::report::thickness::thickness_bands_svg(&results).unwrap();
        assert_figure_passes(&name, &fig.svg, 1);
    }
}
