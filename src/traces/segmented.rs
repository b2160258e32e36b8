//! The segmented fault (Table 3 of Donzé et al., after Klinger 2010): one long trace split into
//! straight segments at its bends; segment lengths and the azimuth changes between consecutive
//! segments.
//!
//! ```text
//! breaks     Douglas–Peucker on the local plane with a tolerance ε [m]: a vertex is kept when
//!            it lies more than ε from the line joining the kept neighbours (a documented
//!            simplification: ε sets the scale of the segmentation); or breakpoints given as
//!            distances along the trace [m]
//! merging    while a segment is shorter than L_min, remove the breakpoint it shares with its
//!            shorter neighbour ("the longer segments", as the paper takes them)
//! L_j        length of segment j along the trace [m]
//! α_j        azimuth of its end-to-end line (directed along the trace), at its midpoint
//! Δ_j        |azimuth change| at the breakpoint between segments j and j + 1: the end azimuth of
//!            line j and the start azimuth of line j + 1 at the shared vertex, in [0°, 180°]
//! ```

use super::echelon::orthogonal_fit;
use super::frame::{Frame, Surface};
use super::read::Trace;
use super::{Stats, TracesError, segments_cross, wrap_pi};

/// Where the trace is broken into segments.
#[derive(Debug, Clone, PartialEq)]
pub enum Breaks {
    /// Douglas–Peucker tolerance [m].
    Tolerance(f64),
    /// Breakpoints at these distances along the trace from its first vertex [m].
    AtDistances(Vec<f64>),
}

/// Options of [`measure_segmented`].
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentedOptions {
    /// Where to break.
    pub breaks: Breaks,
    /// Segments shorter than this are merged into a neighbour [m] (0: none).
    pub min_segment_m: f64,
}

/// One segment of a fault.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSegment {
    /// Start, distance along the trace [m].
    pub start_m: f64,
    /// End, distance along the trace [m].
    pub end_m: f64,
    /// Length along the trace [m].
    pub length_m: f64,
    /// Azimuth of the end-to-end line at its midpoint, along the trace [rad, in [0, 2π)].
    pub azimuth: f64,
    /// |Azimuth change| to the next segment [rad] (`None` for the last).
    pub change_to_next: Option<f64>,
    /// Vertices of the segment (input coordinates), breakpoints included.
    pub coords: Vec<[f64; 2]>,
}

/// The measurement of one fault trace.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentedMeasurement {
    /// The trace.
    pub trace: Trace,
    /// The local plane about the trace.
    pub frame: Frame,
    /// Length of the trace [m].
    pub length_m: f64,
    /// Segments, in trace order.
    pub segments: Vec<FaultSegment>,
    /// Segment lengths [m].
    pub length: Stats,
    /// Azimuth changes [rad] (`None` for a single segment).
    pub change: Option<Stats>,
}

/// Douglas–Peucker: indices of the vertices kept at tolerance `eps` (first and last always).
pub fn douglas_peucker(pts: &[[f64; 2]], eps: f64) -> Vec<usize> {
    let n = pts.len();
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (mut dmax, mut kmax) = (-1.0, i);
        for k in i + 1..j {
            let d = point_segment_distance(pts[k], pts[i], pts[j]);
            if d > dmax {
                dmax = d;
                kmax = k;
            }
        }
        if dmax > eps {
            keep[kmax] = true;
            stack.push((i, kmax));
            stack.push((kmax, j));
        }
    }
    (0..n).filter(|&k| keep[k]).collect()
}

fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Measure one fault trace on `surface`. `origin` names the file.
///
/// Errors: a trace that crosses itself, a breakpoint outside the trace, a segment whose ends
/// coincide, a non-positive tolerance.
pub fn measure_segmented(
    trace: &Trace,
    surface: Surface,
    opts: &SegmentedOptions,
    origin: &str,
) -> Result<SegmentedMeasurement, TracesError> {
    let invalid = |msg: String| TracesError::Invalid {
        origin: origin.into(),
        msg: format!("feature {}: {msg}", trace.label()),
    };
    let frame = Frame::about(surface, &trace.coords);
    let mut coords = trace.coords.clone();
    let mut local: Vec<[f64; 2]> = coords.iter().map(|p| frame.to_local(*p)).collect();
    // self-crossing: any two non-adjacent pieces
    for i in 0..local.len() - 1 {
        for j in i + 2..local.len() - 1 {
            if let Some(x) = segments_cross(local[i], local[i + 1], local[j], local[j + 1]) {
                let at = frame.from_local(x);
                return Err(TracesError::Crossing {
                    origin: origin.into(),
                    msg: format!(
                        "feature {} crosses itself at ({:.6}, {:.6}) (pieces {i} and {j}): a fault \
                         trace to segment must not",
                        trace.label(),
                        at[0],
                        at[1]
                    ),
                });
            }
        }
    }
    let mut cum = vec![0.0];
    for w in coords.windows(2) {
        cum.push(cum.last().unwrap() + surface.distance(w[0], w[1]));
    }
    let total = *cum.last().unwrap();
    let mut kept: Vec<usize> = match &opts.breaks {
        Breaks::Tolerance(eps) => {
            if eps.is_nan() || *eps <= 0.0 {
                return Err(invalid(format!("tolerance {eps} m must be > 0")));
            }
            douglas_peucker(&local, *eps)
        }
        Breaks::AtDistances(ds) => {
            let mut ds = ds.clone();
            ds.sort_by(f64::total_cmp);
            let mut marks = Vec::new();
            for d in ds {
                if !(d > 0.0 && d < total) {
                    return Err(invalid(format!(
                        "breakpoint at {d} m is outside the trace (length {total:.1} m)"
                    )));
                }
                // insert a vertex at distance d (or reuse one within 1 mm)
                let i = cum.partition_point(|&c| c <= d) - 1;
                if (d - cum[i]).abs() < 1e-3 {
                    marks.push(cum[i]);
                    continue;
                }
                let p = surface.destination(
                    coords[i],
                    surface.azimuth(coords[i], coords[i + 1]),
                    d - cum[i],
                );
                coords.insert(i + 1, p);
                local.insert(i + 1, frame.to_local(p));
                cum.insert(i + 1, d);
                marks.push(d);
            }
            let mut k = vec![0];
            for d in marks {
                let i = cum.iter().position(|&c| c == d).expect("inserted");
                if *k.last().unwrap() != i {
                    k.push(i);
                }
            }
            if *k.last().unwrap() != coords.len() - 1 {
                k.push(coords.len() - 1);
            }
            k
        }
    };
    // merge segments shorter than the minimum
    while kept.len() > 2 {
        let lens: Vec<f64> = kept.windows(2).map(|w| cum[w[1]] - cum[w[0]]).collect();
        let (j, lmin) = lens
            .iter()
            .cloned()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        if lmin >= opts.min_segment_m {
            break;
        }
        let m = lens.len();
        let remove = if j == 0 {
            1
        } else if j == m - 1 {
            m - 1
        } else if lens[j - 1] <= lens[j + 1] {
            j
        } else {
            j + 1
        };
        kept.remove(remove);
    }
    let mut segments = Vec::new();
    for w in kept.windows(2) {
        let (a, b) = (coords[w[0]], coords[w[1]]);
        if surface.distance(a, b) == 0.0 {
            return Err(TracesError::ZeroLength {
                origin: origin.into(),
                feature: trace.feature,
                part: trace.part,
                msg: format!(
                    "segment from {:.1} m to {:.1} m along the trace returns to its start: no azimuth",
                    cum[w[0]], cum[w[1]]
                ),
            });
        }
        segments.push(FaultSegment {
            start_m: cum[w[0]],
            end_m: cum[w[1]],
            length_m: cum[w[1]] - cum[w[0]],
            azimuth: surface.azimuth_at_mid(a, b),
            change_to_next: None,
            coords: coords[w[0]..=w[1]].to_vec(),
        });
    }
    for j in 0..segments.len().saturating_sub(1) {
        let a = segments[j].coords[0];
        let b = *segments[j].coords.last().unwrap();
        let c = *segments[j + 1].coords.last().unwrap();
        let end_az = match surface {
            Surface::Plane => surface.azimuth(a, b),
            _ => surface.azimuth(b, a) + std::f64::consts::PI,
        };
        let start_az = surface.azimuth(b, c);
        segments[j].change_to_next = Some(wrap_pi(start_az - end_az).abs());
    }
    let lengths: Vec<f64> = segments.iter().map(|s| s.length_m).collect();
    let changes: Vec<f64> = segments.iter().filter_map(|s| s.change_to_next).collect();
    Ok(SegmentedMeasurement {
        trace: trace.clone(),
        frame,
        length_m: total,
        length: Stats::of(&lengths).expect("at least one segment"),
        change: Stats::of(&changes),
        segments,
    })
}

/// Several traces of one fault (a rupture mapped in pieces, stepping over from one to the next):
/// oriented along their common trend (the orthogonal regression through every vertex) and ordered
/// along it.
pub fn orient_and_order(traces: &[Trace], surface: Surface) -> Vec<Trace> {
    let all: Vec<[f64; 2]> = traces
        .iter()
        .flat_map(|t| t.coords.iter().cloned())
        .collect();
    let frame = Frame::about(surface, &all);
    let local: Vec<[f64; 2]> = all.iter().map(|p| frame.to_local(*p)).collect();
    let (az, _, _) = orthogonal_fit(&local);
    let u = [az.sin(), az.cos()];
    let along = |p: [f64; 2]| {
        let q = frame.to_local(p);
        q[0] * u[0] + q[1] * u[1]
    };
    let mut v: Vec<(f64, Trace)> = traces
        .iter()
        .map(|t| {
            let mut t = t.clone();
            if along(*t.coords.last().unwrap()) < along(t.coords[0]) {
                t.coords.reverse();
            }
            let c = Surface::Plane.centroid(
                &t.coords
                    .iter()
                    .map(|p| frame.to_local(*p))
                    .collect::<Vec<_>>(),
            );
            (c[0] * u[0] + c[1] * u[1], t)
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.into_iter().map(|x| x.1).collect()
}

/// One fault from the measurements of its pieces, in order ([`orient_and_order`]): the segments of
/// every piece, lengths pooled, and the azimuth changes within the pieces plus one across each
/// step from a piece to the next (the end azimuth of the last segment against the start azimuth of
/// the next piece's first segment). Distances along the fault add the pieces' lengths (the gaps
/// and overlaps of the steps are not counted).
pub fn join_pieces(pieces: &[SegmentedMeasurement], surface: Surface) -> SegmentedMeasurement {
    let mut segments = Vec::new();
    let mut offset = 0.0;
    for (k, m) in pieces.iter().enumerate() {
        for s in &m.segments {
            let mut s = s.clone();
            s.start_m += offset;
            s.end_m += offset;
            segments.push(s);
        }
        offset += m.length_m;
        if let Some(next) = pieces.get(k + 1) {
            let last = segments.last_mut().expect("a piece has a segment");
            let a = last.coords[0];
            let b = *last.coords.last().unwrap();
            let end_az = match surface {
                Surface::Plane => surface.azimuth(a, b),
                _ => surface.azimuth(b, a) + std::f64::consts::PI,
            };
            let n0 = &next.segments[0].coords;
            let start_az = surface.azimuth(n0[0], *n0.last().unwrap());
            last.change_to_next = Some(wrap_pi(start_az - end_az).abs());
        }
    }
    let coords: Vec<[f64; 2]> = pieces
        .iter()
        .flat_map(|m| m.trace.coords.iter().cloned())
        .collect();
    let first = &pieces[0].trace;
    let lengths: Vec<f64> = segments.iter().map(|s| s.length_m).collect();
    let changes: Vec<f64> = segments.iter().filter_map(|s| s.change_to_next).collect();
    SegmentedMeasurement {
        trace: Trace {
            feature: first.feature,
            part: 0,
            name: first.name.clone(),
            coords: coords.clone(),
        },
        frame: Frame::about(surface, &coords),
        length_m: offset,
        length: Stats::of(&lengths).expect("segments"),
        change: Stats::of(&changes),
        segments,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zigzag(lengths: &[f64], turns_deg: &[f64]) -> Trace {
        let mut p = [0.0, 0.0];
        let mut az = 90f64.to_radians();
        let mut coords = vec![p];
        for (i, l) in lengths.iter().enumerate() {
            // 10 vertices per segment
            for k in 1..=10 {
                let f = *l * k as f64 / 10.0;
                coords.push([p[0] + f * az.sin(), p[1] + f * az.cos()]);
            }
            p = *coords.last().unwrap();
            if i < turns_deg.len() {
                az += turns_deg[i].to_radians();
            }
        }
        Trace {
            feature: 0,
            part: 0,
            name: String::new(),
            coords,
        }
    }

    #[test]
    fn bends_are_found() {
        let t = zigzag(&[10e3, 20e3, 15e3, 5e3], &[20.0, -15.0, 10.0]);
        let o = SegmentedOptions {
            breaks: Breaks::Tolerance(100.0),
            min_segment_m: 0.0,
        };
        let m = measure_segmented(&t, Surface::Plane, &o, "t").unwrap();
        let l: Vec<f64> = m.segments.iter().map(|s| s.length_m).collect();
        assert_eq!(l.len(), 4);
        for (a, b) in l.iter().zip([10e3, 20e3, 15e3, 5e3]) {
            assert!((a - b).abs() < 1e-6);
        }
        let c = m.change.unwrap();
        assert!((c.mean.to_degrees() - 15.0).abs() < 1e-9);
        // merging the 5 km segment
        let o = SegmentedOptions {
            min_segment_m: 8e3,
            ..o
        };
        let m = measure_segmented(&t, Surface::Plane, &o, "t").unwrap();
        assert_eq!(m.segments.len(), 3);
        assert!((m.segments[2].length_m - 20e3).abs() < 1e-6);
        // given breakpoints
        let o = SegmentedOptions {
            breaks: Breaks::AtDistances(vec![10e3, 30e3]),
            min_segment_m: 0.0,
        };
        let m = measure_segmented(&t, Surface::Plane, &o, "t").unwrap();
        assert_eq!(m.segments.len(), 3);
        assert!((m.segments[0].change_to_next.unwrap().to_degrees() - 20.0).abs() < 1e-9);
    }
}
