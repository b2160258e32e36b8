//! The figures shipped in `reports/` (written by `riedel report` and the sweeps the README
//! names) are readable: no two texts overlap and no text leaves the canvas. The text boxes are
//! estimated from DejaVu Sans advance widths (`riedel::report::svg::text_width_px`).
//!
//! Figures written by the binary in a temporary project are checked by the same rule in
//! `tests/cli.rs` (`riedel report`, `riedel sweep`).

mod common;

use std::path::Path;

#[test]
fn every_shipped_figure_is_readable() {
    let reports = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    let n = common::assert_figures_readable(&reports);
    assert!(n >= 10, "only {n} figures under reports/");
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
