//! Reading fault traces from GeoJSON text or shapefile bytes.
//!
//! Every LineString is one [`Trace`]; a MultiLineString gives one trace per part (same feature
//! index, part 0, 1, …). Any other geometry, or a feature without one, is refused with its index.
//! Z and M values are dropped. Consecutive repeated vertices (common in digitised maps) are merged.

use std::io::Cursor;

use super::TracesError;

/// What the coordinates of a file are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crs {
    /// Projected coordinates in metres (x east, y north).
    Metres,
    /// Geographic longitude and latitude in degrees.
    Degrees,
}

impl Crs {
    /// `m` or `deg`, as the `--crs-units` flag spells it.
    pub fn as_str(&self) -> &'static str {
        match self {
            Crs::Metres => "m",
            Crs::Degrees => "deg",
        }
    }
}

/// One line of a map: a LineString, or one part of a MultiLineString.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Feature index in the file (0-based).
    pub feature: usize,
    /// Part index within a MultiLineString (0 for a LineString).
    pub part: usize,
    /// The feature's `name` property (GeoJSON), empty when absent.
    pub name: String,
    /// Vertices, `[x, y]` in metres or `[lon, lat]` in degrees (see [`Crs`]).
    pub coords: Vec<[f64; 2]>,
}

impl Trace {
    /// `feature` or `feature.part`, for tables and messages.
    pub fn label(&self) -> String {
        if self.part == 0 {
            self.feature.to_string()
        } else {
            format!("{}.{}", self.feature, self.part)
        }
    }

    /// Bounding box `[xmin, ymin, xmax, ymax]`.
    pub fn bbox(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in &self.coords {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].min(p[1]);
            b[2] = b[2].max(p[0]);
            b[3] = b[3].max(p[1]);
        }
        b
    }
}

/// The lines of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSet {
    /// The file's name, for messages.
    pub origin: String,
    /// Number of features in the file (line or not).
    pub n_features: usize,
    /// The lines, in file order.
    pub traces: Vec<Trace>,
    /// What the file says about its coordinates (GeoJSON `crs` member, shapefile `.prj`), if
    /// anything.
    pub crs_hint: Option<Crs>,
    /// A PDZ drawn on the map: the first and last vertex of a GeoJSON feature whose property
    /// `kind` is `pdz` (as `riedel traces` and `riedel measure --geojson` write it). It is not a
    /// segment.
    pub pdz: Option<[[f64; 2]; 2]>,
}

impl FeatureSet {
    /// Keep the traces whose bounding box overlaps `bbox = [xmin, ymin, xmax, ymax]` (whole
    /// traces: nothing is cut at the box edge). Errors when none is left.
    pub fn select_bbox(mut self, bbox: [f64; 4]) -> Result<FeatureSet, TracesError> {
        self.traces.retain(|t| {
            let b = t.bbox();
            b[0] <= bbox[2] && b[2] >= bbox[0] && b[1] <= bbox[3] && b[3] >= bbox[1]
        });
        if self.traces.is_empty() {
            return Err(TracesError::NoLines {
                origin: self.origin.clone(),
                msg: format!(
                    "no line feature overlaps the bounding box {},{},{},{}",
                    bbox[0], bbox[1], bbox[2], bbox[3]
                ),
            });
        }
        Ok(self)
    }

    /// Keep the traces of these features (0-based indices, the file's order). An index past the
    /// last feature, or a feature that is not a line, is an error.
    pub fn select_features(mut self, features: &[usize]) -> Result<FeatureSet, TracesError> {
        for &f in features {
            if f >= self.n_features {
                return Err(TracesError::NoLines {
                    origin: self.origin.clone(),
                    msg: format!(
                        "feature {f} does not exist (the file has {} features, 0 to {})",
                        self.n_features,
                        self.n_features.saturating_sub(1)
                    ),
                });
            }
            if !self.traces.iter().any(|t| t.feature == f) {
                return Err(TracesError::NoLines {
                    origin: self.origin.clone(),
                    msg: format!("feature {f} is not a line (it is the map's PDZ)"),
                });
            }
        }
        self.traces.retain(|t| features.contains(&t.feature));
        Ok(self)
    }

    /// Check every coordinate (finite; for [`Crs::Degrees`] longitude in [−180°, 360°] and
    /// latitude in [−90°, 90°]), merge repeated consecutive vertices and refuse lines with fewer
    /// than two distinct vertices.
    pub fn validate(mut self, crs: Crs) -> Result<FeatureSet, TracesError> {
        let origin = self.origin.clone();
        if self.traces.is_empty() {
            return Err(TracesError::NoLines {
                origin,
                msg: format!(
                    "no line feature to measure ({} feature(s), the only line a PDZ)",
                    self.n_features
                ),
            });
        }
        let mut vertex_base = std::collections::HashMap::<usize, usize>::new();
        for t in &mut self.traces {
            let base = vertex_base.entry(t.feature).or_insert(0);
            for (i, p) in t.coords.iter().enumerate() {
                let bad = |msg: String| TracesError::BadCoordinate {
                    origin: origin.clone(),
                    feature: t.feature,
                    vertex: *base + i,
                    msg,
                };
                if !p[0].is_finite() || !p[1].is_finite() {
                    return Err(bad(format!(
                        "coordinate ({}, {}) is not finite",
                        p[0], p[1]
                    )));
                }
                if crs == Crs::Degrees {
                    if !(-180.0..=360.0).contains(&p[0]) {
                        return Err(bad(format!(
                            "longitude {} out of range [-180, 360] (projected metres? use --crs-units m)",
                            p[0]
                        )));
                    }
                    if !(-90.0..=90.0).contains(&p[1]) {
                        return Err(bad(format!(
                            "latitude {} out of range [-90, 90] (projected metres? use --crs-units m)",
                            p[1]
                        )));
                    }
                }
            }
            *base += t.coords.len();
            t.coords.dedup();
            if t.coords.len() < 2 {
                return Err(TracesError::ZeroLength {
                    origin: origin.clone(),
                    feature: t.feature,
                    part: t.part,
                    msg: "line of zero length (fewer than two distinct vertices)".into(),
                });
            }
        }
        Ok(self)
    }
}

/// Marks the PDZ feature while reading (not a name a map would use).
const PDZ_MARK: &str = "\u{0}pdz";

/// Read the LineString / MultiLineString features of GeoJSON text (a FeatureCollection, a
/// Feature or a bare Geometry). `origin` names the file in messages.
pub fn read_geojson(text: &str, origin: &str) -> Result<FeatureSet, TracesError> {
    use geojson::{GeoJson, GeometryValue};
    let gj: GeoJson = text.parse().map_err(|e| TracesError::Parse {
        origin: origin.to_string(),
        msg: format!("not valid GeoJSON: {e}"),
    })?;
    let mut crs_hint = None;
    let mut pdz = None;
    let is_pdz = |f: &geojson::Feature| f.property("kind").and_then(|v| v.as_str()) == Some("pdz");
    let pdz_of = |f: &geojson::Feature| match f.geometry.as_ref().map(|g| &g.value) {
        Some(GeometryValue::LineString { coordinates }) if coordinates.len() >= 2 => {
            let (a, b) = (&coordinates[0], &coordinates[coordinates.len() - 1]);
            Some([[a[0], a[1]], [b[0], b[1]]])
        }
        _ => None,
    };
    let features: Vec<(Option<geojson::Geometry>, String)> = match gj {
        GeoJson::FeatureCollection(fc) => {
            if let Some(fm) = &fc.foreign_members {
                crs_hint = fm.get("crs").and_then(crs_from_geojson_member);
            }
            fc.features
                .into_iter()
                .map(|f| {
                    if is_pdz(&f) {
                        pdz = pdz_of(&f);
                        return (None, PDZ_MARK.to_string());
                    }
                    let name = f
                        .property("name")
                        .and_then(|v| v.as_str())
                        .unwrap_or("")
                        .to_string();
                    (f.geometry, name)
                })
                .collect()
        }
        GeoJson::Feature(f) => {
            let name = f
                .property("name")
                .and_then(|v| v.as_str())
                .unwrap_or("")
                .to_string();
            vec![(f.geometry, name)]
        }
        GeoJson::Geometry(g) => vec![(Some(g), String::new())],
    };
    if features.is_empty() {
        return Err(TracesError::Empty {
            origin: origin.to_string(),
        });
    }
    let n_features = features.len();
    let mut traces = Vec::new();
    let xy = |p: &geojson::Position| [p[0], p[1]];
    for (i, (g, name)) in features.into_iter().enumerate() {
        if g.is_none() && name == PDZ_MARK {
            continue;
        }
        let Some(g) = g else {
            return Err(TracesError::NotALine {
                origin: origin.to_string(),
                feature: i,
                kind: "null (no geometry)".into(),
            });
        };
        match &g.value {
            GeometryValue::LineString { coordinates } => traces.push(Trace {
                feature: i,
                part: 0,
                name,
                coords: coordinates.iter().map(xy).collect(),
            }),
            GeometryValue::MultiLineString { coordinates } => {
                for (k, line) in coordinates.iter().enumerate() {
                    traces.push(Trace {
                        feature: i,
                        part: k,
                        name: name.clone(),
                        coords: line.iter().map(xy).collect(),
                    });
                }
            }
            other => {
                return Err(TracesError::NotALine {
                    origin: origin.to_string(),
                    feature: i,
                    kind: other.type_name().to_string(),
                });
            }
        }
    }
    Ok(FeatureSet {
        origin: origin.to_string(),
        n_features,
        traces,
        crs_hint,
        pdz,
    })
}

/// The old-style GeoJSON `crs` member (QGIS writes it for non-WGS84 exports): CRS84 / EPSG:4326
/// are degrees; another named CRS is taken as projected metres.
fn crs_from_geojson_member(v: &serde_json::Value) -> Option<Crs> {
    let name = v
        .get("properties")?
        .get("name")?
        .as_str()?
        .to_ascii_uppercase();
    if name.contains("CRS84") || name.ends_with("4326") {
        Some(Crs::Degrees)
    } else {
        Some(Crs::Metres)
    }
}

/// What a shapefile's `.prj` (WKT) says: `GEOGCS[` at the top is degrees, `PROJCS[` metres.
pub fn crs_from_prj(prj: &str) -> Option<Crs> {
    let t = prj.trim_start().to_ascii_uppercase();
    if t.starts_with("GEOGCS") || t.starts_with("GEOGCRS") {
        Some(Crs::Degrees)
    } else if t.starts_with("PROJCS") || t.starts_with("PROJCRS") {
        Some(Crs::Metres)
    } else {
        None
    }
}

/// Read the polylines of a shapefile's `.shp` bytes (the `.dbf` is not needed; feature names are
/// not read). `prj` is the text of the `.prj` when there is one.
pub fn read_shapefile(
    shp: &[u8],
    prj: Option<&str>,
    origin: &str,
) -> Result<FeatureSet, TracesError> {
    use shapefile::Shape;
    let parse = |e: shapefile::Error| TracesError::Parse {
        origin: origin.to_string(),
        msg: format!("not a readable shapefile: {e}"),
    };
    let reader = shapefile::ShapeReader::new(Cursor::new(shp)).map_err(parse)?;
    let shapes = reader.read().map_err(parse)?;
    if shapes.is_empty() {
        return Err(TracesError::Empty {
            origin: origin.to_string(),
        });
    }
    let mut traces = Vec::new();
    for (i, s) in shapes.iter().enumerate() {
        let parts: Vec<Vec<[f64; 2]>> = match s {
            Shape::Polyline(p) => p
                .parts()
                .iter()
                .map(|pt| pt.iter().map(|q| [q.x, q.y]).collect())
                .collect(),
            Shape::PolylineZ(p) => p
                .parts()
                .iter()
                .map(|pt| pt.iter().map(|q| [q.x, q.y]).collect())
                .collect(),
            Shape::PolylineM(p) => p
                .parts()
                .iter()
                .map(|pt| pt.iter().map(|q| [q.x, q.y]).collect())
                .collect(),
            other => {
                return Err(TracesError::NotALine {
                    origin: origin.to_string(),
                    feature: i,
                    kind: format!("{}", other.shapetype()),
                });
            }
        };
        for (k, coords) in parts.into_iter().enumerate() {
            traces.push(Trace {
                feature: i,
                part: k,
                name: String::new(),
                coords,
            });
        }
    }
    Ok(FeatureSet {
        origin: origin.to_string(),
        n_features: shapes.len(),
        traces,
        crs_hint: prj.and_then(crs_from_prj),
        pdz: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geojson_lines_and_refusals() {
        let t = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{"name":"a"},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1],[1,1]]}},
            {"type":"Feature","properties":{},"geometry":{"type":"MultiLineString","coordinates":[[[0,0],[1,0]],[[2,0],[3,0]]]}}]}"#;
        let s = read_geojson(t, "x.geojson")
            .unwrap()
            .validate(Crs::Metres)
            .unwrap();
        assert_eq!(s.traces.len(), 3);
        assert_eq!(s.traces[0].coords.len(), 2, "repeated vertex merged");
        assert_eq!(s.traces[0].name, "a");
        assert_eq!(s.traces[2].label(), "1.1");
        let p = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}},
            {"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[0,0]}}]}"#;
        let e = read_geojson(p, "p.geojson").unwrap_err().to_string();
        assert_eq!(
            e,
            "p.geojson: feature 1: geometry Point is not a line (LineString or MultiLineString)"
        );
    }

    #[test]
    fn prj_units() {
        assert_eq!(crs_from_prj("GEOGCS[\"GCS_WGS_1984\"]"), Some(Crs::Degrees));
        assert_eq!(crs_from_prj("PROJCS[\"UTM\"]"), Some(Crs::Metres));
        assert_eq!(crs_from_prj("junk"), None);
    }
}
