//! What `riedel traces` writes: per-segment and summary CSV (units in the column names), a
//! GeoJSON of the segments and the PDZ with their measured properties (opens in QGIS), an SVG map
//! (segments coloured by value, PDZ, scale bar, north arrow) and catalogue rows that
//! `riedel invert --catalogue` reads unchanged. Every function returns a string.

use serde_json::{Value, json};

use super::Stats;
use super::echelon::EchelonMeasurement;
use super::frame::{Frame, Surface};
use super::segmented::SegmentedMeasurement;
use crate::inversion::catalogue::CATALOGUE_COLUMNS;

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn f1(v: f64) -> String {
    format!("{v:.1}")
}
fn f3(v: f64) -> String {
    format!("{v:.3}")
}
fn opt(v: Option<f64>, f: fn(f64) -> String) -> String {
    v.map(f).unwrap_or_default()
}
fn csv_text(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).expect("in-memory csv");
    for r in rows {
        w.write_record(r).expect("in-memory csv");
    }
    String::from_utf8(w.into_inner().expect("in-memory csv")).expect("utf-8")
}

/// Centre coordinates as two CSV cells: (lon, lat) in degrees, or (x, y) in metres.
fn centre_cells(surface: Surface, p: [f64; 2]) -> [String; 2] {
    if surface.is_geographic() {
        [format!("{:.6}", p[0]), format!("{:.6}", p[1])]
    } else {
        [f1(p[0]), f1(p[1])]
    }
}

fn centre_header(surface: Surface) -> [&'static str; 2] {
    if surface.is_geographic() {
        ["centre_lon_deg", "centre_lat_deg"]
    } else {
        ["centre_x_m", "centre_y_m"]
    }
}

/// `segments.csv` of an en-echelon set: one row per segment, sorted along the PDZ.
pub fn echelon_segments_csv(m: &EchelonMeasurement) -> String {
    let [cx, cy] = centre_header(m.frame.surface);
    let header = [
        "feature",
        "part",
        "name",
        "class",
        "azimuth_deg",
        "pdz_azimuth_deg",
        "omega_deg",
        "length_m",
        "along_pdz_m",
        "offset_from_pdz_m",
        "spacing_to_next_m",
        cx,
        cy,
    ];
    let rows: Vec<Vec<String>> = m
        .segments
        .iter()
        .map(|s| {
            let [a, b] = centre_cells(m.frame.surface, s.centre);
            vec![
                s.trace.feature.to_string(),
                s.trace.part.to_string(),
                s.trace.name.clone(),
                s.class.as_str().to_string(),
                f3(s.azimuth * DEG),
                f3(s.pdz_azimuth * DEG),
                f3(s.omega * DEG),
                f1(s.length_m),
                f1(s.along_m),
                f1(s.offset_m),
                opt(s.spacing_next_m, f1),
                a,
                b,
            ]
        })
        .collect();
    csv_text(&header, &rows)
}

fn stats_cells(s: Option<&Stats>, k: f64, f: fn(f64) -> String) -> [String; 4] {
    match s {
        Some(s) => [
            f(s.mean * k),
            opt(s.sd.map(|v| v * k), f),
            f(s.min * k),
            f(s.max * k),
        ],
        None => Default::default(),
    }
}

/// `summary.csv` of an en-echelon set: one row.
pub fn echelon_summary_csv(m: &EchelonMeasurement, source: &str) -> String {
    let [cx, cy] = centre_header(m.frame.surface);
    let header = [
        "source",
        "mode",
        "surface",
        "sense",
        "n_segments",
        "classes",
        "pdz_azimuth_deg",
        "pdz_azimuth_sd_deg",
        "pdz_fit",
        "pdz_rms_m",
        "omega_mean_deg",
        "omega_sd_deg",
        "omega_min_deg",
        "omega_max_deg",
        "spacing_mean_m",
        "spacing_sd_m",
        "spacing_min_m",
        "spacing_max_m",
        "length_mean_m",
        "length_sd_m",
        "length_min_m",
        "length_max_m",
        cx,
        cy,
    ];
    let classes: Vec<String> = m
        .class_counts()
        .iter()
        .map(|(c, n)| format!("{}:{n}", c.as_str()))
        .collect();
    let mut row = vec![
        source.to_string(),
        "echelon".into(),
        m.frame.surface.describe(),
        m.sense.as_str().into(),
        m.segments.len().to_string(),
        classes.join(" "),
        f3(m.pdz.azimuth * DEG),
        opt(m.pdz.azimuth_sd.map(|v| v * DEG), f3),
        m.pdz.fit.map(|f| f.as_str()).unwrap_or("given").into(),
        f1(m.pdz.rms_m),
    ];
    row.extend(stats_cells(Some(&m.omega), DEG, f3));
    row.extend(stats_cells(Some(&m.spacing), 1.0, f1));
    row.extend(stats_cells(Some(&m.length), 1.0, f1));
    row.extend(centre_cells(m.frame.surface, m.frame.origin));
    csv_text(&header, &[row])
}

/// A fault id for a segmented measurement: `{base}_f{feature}` (and `_p{part}`).
pub fn fault_id(base: &str, m: &SegmentedMeasurement) -> String {
    if m.trace.part == 0 {
        format!("{base}_f{}", m.trace.feature)
    } else {
        format!("{base}_f{}_p{}", m.trace.feature, m.trace.part)
    }
}

/// `segments.csv` of segmented faults: one row per segment.
pub fn segmented_segments_csv(ms: &[(String, SegmentedMeasurement)]) -> String {
    let header = [
        "fault_id",
        "feature",
        "part",
        "name",
        "segment",
        "start_m",
        "end_m",
        "length_m",
        "azimuth_deg",
        "azimuth_change_to_next_deg",
    ];
    let mut rows = Vec::new();
    for (id, m) in ms {
        for (j, s) in m.segments.iter().enumerate() {
            rows.push(vec![
                id.clone(),
                m.trace.feature.to_string(),
                m.trace.part.to_string(),
                m.trace.name.clone(),
                j.to_string(),
                f1(s.start_m),
                f1(s.end_m),
                f1(s.length_m),
                f3(s.azimuth * DEG),
                opt(s.change_to_next.map(|v| v * DEG), f3),
            ]);
        }
    }
    csv_text(&header, &rows)
}

/// `summary.csv` of segmented faults: one row per fault.
pub fn segmented_summary_csv(ms: &[(String, SegmentedMeasurement)], source: &str) -> String {
    let surface = ms
        .first()
        .map(|m| m.1.frame.surface)
        .unwrap_or(Surface::Plane);
    let [cx, cy] = centre_header(surface);
    let header = [
        "fault_id",
        "source",
        "feature",
        "part",
        "name",
        "trace_length_m",
        "n_segments",
        "length_mean_m",
        "length_sd_m",
        "length_min_m",
        "length_max_m",
        "change_mean_deg",
        "change_sd_deg",
        "change_min_deg",
        "change_max_deg",
        cx,
        cy,
    ];
    let rows: Vec<Vec<String>> = ms
        .iter()
        .map(|(id, m)| {
            let mut r = vec![
                id.clone(),
                source.to_string(),
                m.trace.feature.to_string(),
                m.trace.part.to_string(),
                m.trace.name.clone(),
                f1(m.length_m),
                m.segments.len().to_string(),
            ];
            r.extend(stats_cells(Some(&m.length), 1.0, f1));
            r.extend(stats_cells(m.change.as_ref(), DEG, f3));
            r.extend(centre_cells(m.frame.surface, m.frame.origin));
            r
        })
        .collect();
    csv_text(&header, &rows)
}

fn coords_json(c: &[[f64; 2]]) -> Value {
    Value::Array(c.iter().map(|p| json!([p[0], p[1]])).collect())
}

fn line_feature(coords: &[[f64; 2]], props: Value) -> Value {
    json!({"type": "Feature", "properties": props,
           "geometry": {"type": "LineString", "coordinates": coords_json(coords)}})
}

/// The PDZ as a line of the input coordinates: straight on the plane, a geodesic sampled every
/// 1/32 of its length on a curved surface.
fn pdz_coords(m: &EchelonMeasurement) -> Vec<[f64; 2]> {
    if !m.frame.surface.is_geographic() {
        return m.pdz.ends.to_vec();
    }
    let [a, b] = m.pdz.ends_local;
    (0..=32)
        .map(|k| {
            let t = k as f64 / 32.0;
            m.frame
                .from_local([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
        .collect()
}

fn collection(features: Vec<Value>, surface: Surface) -> String {
    let mut fc = json!({"type": "FeatureCollection", "features": features});
    if !surface.is_geographic() {
        // not RFC 7946 (which is lon/lat only): say so for the reader; QGIS asks for the CRS
        fc["riedel_units"] = json!("projected metres: assign the layer the CRS of the input map");
    }
    let mut s = serde_json::to_string_pretty(&fc).expect("json");
    s.push('\n');
    s
}

/// `traces.geojson` of an en-echelon set: every segment with its measured properties and the PDZ.
pub fn echelon_geojson(m: &EchelonMeasurement) -> String {
    let mut f: Vec<Value> = m
        .segments
        .iter()
        .map(|s| {
            line_feature(
                &s.trace.coords,
                json!({
                    "kind": "segment", "feature": s.trace.feature, "part": s.trace.part,
                    "name": s.trace.name, "class": s.class.as_str(), "class_name": s.class.name(),
                    "omega_deg": round(s.omega * DEG, 3), "azimuth_deg": round(s.azimuth * DEG, 3),
                    "length_m": round(s.length_m, 1), "along_pdz_m": round(s.along_m, 1),
                    "spacing_to_next_m": s.spacing_next_m.map(|v| round(v, 1)),
                }),
            )
        })
        .collect();
    f.push(line_feature(
        &pdz_coords(m),
        json!({
            "kind": "pdz", "azimuth_deg": round(m.pdz.azimuth * DEG, 3),
            "azimuth_sd_deg": m.pdz.azimuth_sd.map(|v| round(v * DEG, 3)),
            "fit": m.pdz.fit.map(|f| f.as_str()).unwrap_or("given"), "sense": m.sense.as_str(),
            "omega_mean_deg": round(m.omega.mean * DEG, 3),
            "omega_sd_deg": m.omega.sd.map(|v| round(v * DEG, 3)),
            "spacing_mean_m": round(m.spacing.mean, 1),
            "spacing_sd_m": m.spacing.sd.map(|v| round(v, 1)),
            "n_segments": m.segments.len(),
        }),
    ));
    collection(f, m.frame.surface)
}

/// `traces.geojson` of segmented faults: every segment with its length and azimuth change.
pub fn segmented_geojson(ms: &[(String, SegmentedMeasurement)]) -> String {
    let surface = ms
        .first()
        .map(|m| m.1.frame.surface)
        .unwrap_or(Surface::Plane);
    let mut f = Vec::new();
    for (id, m) in ms {
        for (j, s) in m.segments.iter().enumerate() {
            f.push(line_feature(
                &s.coords,
                json!({
                    "kind": "fault_segment", "fault_id": id, "feature": m.trace.feature,
                    "part": m.trace.part, "name": m.trace.name, "segment": j,
                    "length_m": round(s.length_m, 1), "azimuth_deg": round(s.azimuth * DEG, 3),
                    "azimuth_change_to_next_deg": s.change_to_next.map(|v| round(v * DEG, 3)),
                }),
            ));
        }
    }
    collection(f, surface)
}

fn round(v: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    (v * k).round() / k
}

/// One line of the SVG map, in local plane coordinates [m].
#[derive(Debug, Clone)]
pub struct MapLine {
    /// Vertices [m], x east, y north.
    pub pts: Vec<[f64; 2]>,
    /// Value mapped to the colour (`None`: drawn grey).
    pub value: Option<f64>,
    /// Drawn dashed and black (the PDZ).
    pub dashed: bool,
}

fn viridis(t: f64) -> String {
    const C: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let c: Vec<u8> = (0..3)
        .map(|k| (C[i][k] + f * (C[i + 1][k] - C[i][k])).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn nice_length(max: f64) -> f64 {
    let e = 10f64.powf(max.log10().floor());
    for k in [5.0, 2.0, 1.0] {
        if k * e <= max {
            return k * e;
        }
    }
    e
}

fn fmt_len(m: f64) -> String {
    if m >= 1000.0 {
        format!("{} km", m / 1000.0)
    } else {
        format!("{m} m")
    }
}

/// The SVG map: lines coloured by value (viridis, with a colour bar labelled `value_label`),
/// dashed lines black, a scale bar and a north arrow (`north` says which north).
pub fn map_svg(title: &str, lines: &[MapLine], value_label: &str, north: &str) -> String {
    let (w, h, margin, right) = (900.0, 640.0, 50.0, 150.0);
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for l in lines {
        for p in &l.pts {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
    }
    let span = (b[2] - b[0]).max(b[3] - b[1]).max(1e-9);
    let (pw, ph) = (w - 2.0 * margin - right, h - 2.0 * margin - 30.0);
    let k = (pw / (b[2] - b[0]).max(span * 1e-3)).min(ph / (b[3] - b[1]).max(span * 1e-3));
    let ox = margin + 0.5 * (pw - k * (b[2] - b[0]));
    let oy = margin + 30.0 + 0.5 * (ph - k * (b[3] - b[1]));
    let tx = |p: [f64; 2]| (ox + k * (p[0] - b[0]), oy + k * (b[3] - p[1]));
    let vals: Vec<f64> = lines.iter().filter_map(|l| l.value).collect();
    let (vmin, vmax) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
            (a.min(v), c.max(v))
        });
    let norm = |v: f64| {
        if vmax > vmin {
            (v - vmin) / (vmax - vmin)
        } else {
            0.5
        }
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
         <text x=\"{margin}\" y=\"28\" font-size=\"15\">{}</text>\n",
        xml(title)
    );
    for l in lines {
        let d: Vec<String> = l
            .pts
            .iter()
            .map(|p| {
                let (x, y) = tx(*p);
                format!("{x:.2},{y:.2}")
            })
            .collect();
        let (stroke, width, dash) = if l.dashed {
            ("#000000".to_string(), 1.5, " stroke-dasharray=\"8 5\"")
        } else {
            (
                l.value
                    .map(|v| viridis(norm(v)))
                    .unwrap_or("#888888".into()),
                2.5,
                "",
            )
        };
        s.push_str(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{width}\"{dash}/>\n",
            d.join(" ")
        ));
    }
    // scale bar, bottom left
    let bar = nice_length(0.3 * pw / k);
    let (x0, y0) = (margin, h - margin + 10.0);
    s.push_str(&format!(
        "<line x1=\"{x0}\" y1=\"{y0}\" x2=\"{:.2}\" y2=\"{y0}\" stroke=\"black\" stroke-width=\"3\"/>\n\
         <text x=\"{x0}\" y=\"{:.1}\">{}</text>\n",
        x0 + bar * k,
        y0 - 6.0,
        fmt_len(bar)
    ));
    // north arrow, top right of the plot
    let (nx, ny) = (w - right - 10.0, margin + 40.0);
    s.push_str(&format!(
        "<path d=\"M{nx},{:.1} L{:.1},{:.1} L{nx},{:.1} L{:.1},{:.1} Z\" fill=\"black\"/>\n\
         <text x=\"{nx}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"14\">N</text>\n\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{}</text>\n",
        ny - 25.0,
        nx + 8.0,
        ny + 5.0,
        ny - 3.0,
        nx - 8.0,
        ny + 5.0,
        ny - 30.0,
        nx + 20.0,
        ny + 20.0,
        xml(north)
    ));
    // colour bar
    if !vals.is_empty() {
        let (cx, cy, ch) = (w - right + 40.0, margin + 90.0, 260.0);
        for i in 0..50 {
            let t = i as f64 / 49.0;
            s.push_str(&format!(
                "<rect x=\"{cx}\" y=\"{:.2}\" width=\"18\" height=\"{:.2}\" fill=\"{}\"/>\n",
                cy + ch * (1.0 - t) - ch / 50.0,
                ch / 50.0 + 0.5,
                viridis(t)
            ));
        }
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
             <text x=\"{:.1}\" y=\"{:.1}\">{:.1}</text>\n<text x=\"{:.1}\" y=\"{:.1}\">{:.1}</text>\n",
            cx + 9.0,
            cy - 12.0,
            xml(value_label),
            cx + 24.0,
            cy + 4.0,
            vmax,
            cx + 24.0,
            cy + ch,
            vmin
        ));
    }
    s.push_str("</svg>\n");
    s
}

fn xml(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The map of an en-echelon set: segments coloured by ω, the PDZ dashed.
pub fn echelon_map_svg(m: &EchelonMeasurement, title: &str) -> String {
    let mut lines: Vec<MapLine> = m
        .segments
        .iter()
        .map(|s| MapLine {
            pts: s
                .trace
                .coords
                .iter()
                .map(|p| m.frame.to_local(*p))
                .collect(),
            value: Some(s.omega * DEG),
            dashed: false,
        })
        .collect();
    let [a, b] = m.pdz.ends_local;
    lines.push(MapLine {
        pts: vec![a, b],
        value: None,
        dashed: true,
    });
    map_svg(title, &lines, "ω [°]", north_label(m.frame.surface))
}

fn north_label(s: Surface) -> &'static str {
    if s.is_geographic() {
        "true north at the centre"
    } else {
        "grid north (+y)"
    }
}

/// The map of segmented faults: segments coloured by their length [km], in a common local plane.
pub fn segmented_map_svg(ms: &[(String, SegmentedMeasurement)], title: &str) -> String {
    let Some(first) = ms.first() else {
        return map_svg(title, &[], "", "");
    };
    let surface = first.1.frame.surface;
    let all: Vec<[f64; 2]> = ms
        .iter()
        .flat_map(|m| m.1.trace.coords.iter().cloned())
        .collect();
    let frame = Frame::about(surface, &all);
    let lines: Vec<MapLine> = ms
        .iter()
        .flat_map(|(_, m)| m.segments.iter())
        .map(|s| MapLine {
            pts: s.coords.iter().map(|p| frame.to_local(*p)).collect(),
            value: Some(s.length_m / 1000.0),
            dashed: false,
        })
        .collect();
    map_svg(title, &lines, "segment length [km]", north_label(surface))
}

/// Which statistics a catalogue row carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowDist {
    /// `uniform` between the smallest and the largest value (the paper's ranges, §4.1, 5, 6).
    Range,
    /// `normal` with the mean and standard deviation (Table 3).
    Sd,
}

/// Identity and provenance of a catalogue row.
#[derive(Debug, Clone)]
pub struct RowMeta {
    /// `id` column (snake_case).
    pub id: String,
    /// `name` column.
    pub name: String,
    /// `body` column (`earth`, `mars`, …).
    pub body: String,
    /// The source file and how it was measured (the `source` column).
    pub source: String,
}

/// A catalogue row (columns of docs/catalogue.md, plus `centre_lon_deg`, `centre_lat_deg`,
/// which the catalogue reader ignores).
#[derive(Debug, Clone)]
pub struct CatalogueRow {
    cells: Vec<(String, String)>,
}

impl CatalogueRow {
    #[allow(clippy::too_many_arguments)]
    fn build(
        meta: &RowMeta,
        location: String,
        measured: &str,
        spacing: &Stats,
        omega_deg: &Stats,
        dist: RowDist,
        interval_rule: &str,
        notes: String,
        centre_lonlat: Option<[f64; 2]>,
    ) -> CatalogueRow {
        let mut c: Vec<(String, String)> = Vec::new();
        let mut put = |k: &str, v: String| c.push((k.to_string(), v));
        put("id", meta.id.clone());
        put("body", meta.body.clone());
        put("name", meta.name.clone());
        put("measured", measured.into());
        // a normal row needs sds, mean − sd > 0 and ω's mean ± sd inside (0°, 90°)
        let sd_ok = match (spacing.sd, omega_deg.sd) {
            (Some(ss), Some(os)) => {
                spacing.mean - ss > 0.0 && omega_deg.mean - os > 0.0 && omega_deg.mean + os < 90.0
            }
            _ => false,
        };
        let mut notes = notes;
        if dist == RowDist::Sd && !sd_ok {
            notes.push_str("; written as ranges: mean ± sd is not a valid normal row here");
        }
        let dist = if dist == RowDist::Sd && sd_ok {
            RowDist::Sd
        } else {
            RowDist::Range
        };
        let (sd_name, lohi) = match dist {
            RowDist::Range => ("uniform", true),
            RowDist::Sd => ("normal", false),
        };
        put("spacing_dist", sd_name.into());
        put(
            "spacing_lo_m",
            if lohi { f1(spacing.min) } else { String::new() },
        );
        put(
            "spacing_hi_m",
            if lohi { f1(spacing.max) } else { String::new() },
        );
        put(
            "spacing_mean_m",
            if lohi {
                String::new()
            } else {
                f1(spacing.mean)
            },
        );
        put(
            "spacing_sd_m",
            if lohi {
                String::new()
            } else {
                opt(spacing.sd, f1)
            },
        );
        put("omega_dist", sd_name.into());
        put(
            "omega_lo_deg",
            if lohi {
                f3(omega_deg.min)
            } else {
                String::new()
            },
        );
        put(
            "omega_hi_deg",
            if lohi {
                f3(omega_deg.max)
            } else {
                String::new()
            },
        );
        put(
            "omega_mean_deg",
            if lohi {
                String::new()
            } else {
                f3(omega_deg.mean)
            },
        );
        put(
            "omega_sd_deg",
            if lohi {
                String::new()
            } else {
                opt(omega_deg.sd, f3)
            },
        );
        put("source", meta.source.clone());
        put("location", location);
        put("interval_rule", interval_rule.into());
        put("section", String::new());
        put("notes", notes);
        let (lon, lat) = match centre_lonlat {
            Some(p) => (format!("{:.6}", p[0]), format!("{:.6}", p[1])),
            None => Default::default(),
        };
        put("centre_lon_deg", lon);
        put("centre_lat_deg", lat);
        CatalogueRow { cells: c }
    }

    /// The value of a column.
    pub fn get(&self, col: &str) -> Option<&str> {
        self.cells.iter().find(|c| c.0 == col).map(|c| c.1.as_str())
    }
}

fn stat_note(name: &str, s: &Stats, unit: &str, f: fn(f64) -> String) -> String {
    format!(
        "{name} mean {} sd {} min {} max {} {unit} (n {})",
        f(s.mean),
        s.sd.map(f).unwrap_or_else(|| "–".into()),
        f(s.min),
        f(s.max),
        s.n
    )
}

fn location(surface: Surface, p: [f64; 2]) -> String {
    if surface.is_geographic() {
        format!(
            "centre lon {:.4}°, lat {:.4}° ({})",
            p[0],
            p[1],
            surface.describe()
        )
    } else {
        format!(
            "centre x {:.1} m, y {:.1} m (projected; the map's CRS)",
            p[0], p[1]
        )
    }
}

/// The catalogue row of an en-echelon set: `riedel_spacing`, S between successive centres, ω the
/// magnitudes of the segments' twist angles.
pub fn echelon_row(m: &EchelonMeasurement, meta: &RowMeta, dist: RowDist) -> CatalogueRow {
    let om: Vec<f64> = m.segments.iter().map(|s| s.omega.abs() * DEG).collect();
    let om = Stats::of(&om).expect("segments");
    let classes: Vec<String> = m
        .class_counts()
        .iter()
        .map(|(c, n)| format!("{} {n}", c.as_str()))
        .collect();
    let notes = format!(
        "riedel traces, en-echelon, {} segments ({}), {}; PDZ azimuth {:.2}°{} ({}); {}; {}",
        m.segments.len(),
        classes.join(", "),
        m.sense.as_str(),
        m.pdz.azimuth * DEG,
        m.pdz
            .azimuth_sd
            .map(|s| format!(" ± {:.2}°", s * DEG))
            .unwrap_or_default(),
        m.pdz
            .fit
            .map(|f| format!("fitted to {}", f.as_str()))
            .unwrap_or("given".into()),
        stat_note("|ω|", &om, "deg", f3),
        stat_note("S", &m.spacing, "m", f1),
    );
    CatalogueRow::build(
        meta,
        location(m.frame.surface, m.frame.origin),
        "riedel_spacing",
        &m.spacing,
        &om,
        dist,
        "box",
        notes,
        m.frame.surface.is_geographic().then_some(m.frame.origin),
    )
}

/// The catalogue row of a segmented fault: `segment_length`, S the segment lengths, ω the azimuth
/// changes; `None` for a fault of one segment (no azimuth change).
pub fn segmented_row(
    m: &SegmentedMeasurement,
    meta: &RowMeta,
    dist: RowDist,
) -> Option<CatalogueRow> {
    let ch = m.change?.scaled(DEG);
    let notes = format!(
        "riedel traces, segmented, trace {:.1} m in {} segments; {}; {}",
        m.length_m,
        m.segments.len(),
        stat_note("segment length", &m.length, "m", f1),
        stat_note("azimuth change", &ch, "deg", f3),
    );
    Some(CatalogueRow::build(
        meta,
        location(m.frame.surface, m.frame.origin),
        "segment_length",
        &m.length,
        &ch,
        dist,
        "mean_angle",
        notes,
        m.frame.surface.is_geographic().then_some(m.frame.origin),
    ))
}

/// The catalogue CSV of some rows (header: the catalogue columns, then `location`,
/// `interval_rule`, `section`, `notes`, `centre_lon_deg`, `centre_lat_deg`).
pub fn catalogue_csv(rows: &[CatalogueRow]) -> String {
    let mut header: Vec<&str> = CATALOGUE_COLUMNS.to_vec();
    header.extend([
        "location",
        "interval_rule",
        "section",
        "notes",
        "centre_lon_deg",
        "centre_lat_deg",
    ]);
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            header
                .iter()
                .map(|h| r.get(h).unwrap_or("").to_string())
                .collect()
        })
        .collect();
    csv_text(&header, &body)
}
