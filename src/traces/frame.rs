//! Surfaces and the local plane the measurements are made in.
//!
//! ```text
//! Plane            projected metres: lengths and azimuths are Euclidean, azimuth from +y (grid north)
//! Wgs84            lon/lat on the WGS84 ellipsoid: geo's `Geodesic` (Karney 2013)
//! Sphere{radius}   lon/lat on a sphere: geo's `HaversineMeasure` with the body's radius
//! ```
//!
//! A [`Frame`] adds an origin and maps the surface to a local plane in metres (x east, y north).
//! On the plane it is a translation. On a curved surface it is the azimuthal equidistant
//! projection about the origin: x = d·sin(az), y = d·cos(az), with d and az the geodesic distance
//! and azimuth from the origin, so every straight line through the origin is a geodesic and
//! distances along it are exact. Lengths and azimuths of segments are measured on the surface
//! ([`Surface::distance`], [`Surface::azimuth`]); only the PDZ fit, the projection of the segment
//! centres on the PDZ and the map use the local plane (error in docs/traces.md).

use geo::{Bearing, Destination, Distance, Geodesic, HaversineMeasure, Point};

/// The surface coordinates live on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// Projected coordinates in metres.
    Plane,
    /// Geographic coordinates on the WGS84 ellipsoid (Earth).
    Wgs84,
    /// Geographic coordinates on a sphere.
    Sphere {
        /// Radius [m].
        radius_m: f64,
    },
}

/// Mean radius [m] of the bodies `--body` knows, for [`Surface::Sphere`] (NASA planetary fact
/// sheets; the Earth's is only used for a sphere asked for with `--radius-m`).
pub fn mean_radius_m(body: &str) -> Option<f64> {
    Some(match body {
        "earth" => 6_371_000.0,
        "moon" => 1_737_400.0,
        "mercury" => 2_439_700.0,
        "venus" => 6_051_800.0,
        "mars" => 3_389_500.0,
        "io" => 1_821_600.0,
        "europa" => 1_560_800.0,
        "ganymede" => 2_631_200.0,
        "callisto" => 2_410_300.0,
        "enceladus" => 252_100.0,
        "titan" => 2_574_700.0,
        "triton" => 1_353_400.0,
        "pluto" => 1_188_300.0,
        _ => return None,
    })
}

impl Surface {
    /// Whether coordinates are longitude/latitude.
    pub fn is_geographic(&self) -> bool {
        !matches!(self, Surface::Plane)
    }

    /// Human-readable description (`WGS84 ellipsoid (geodesic)`, `sphere R = 3389500 m`, …).
    pub fn describe(&self) -> String {
        match self {
            Surface::Plane => "projected plane (metres)".into(),
            Surface::Wgs84 => "WGS84 ellipsoid (geodesic, Karney 2013)".into(),
            Surface::Sphere { radius_m } => {
                format!("sphere of radius {radius_m} m (great circles)")
            }
        }
    }

    /// Distance [m] between two points.
    pub fn distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        match self {
            Surface::Plane => (b[0] - a[0]).hypot(b[1] - a[1]),
            Surface::Wgs84 => Geodesic.distance(pt(a), pt(b)),
            Surface::Sphere { radius_m } => HaversineMeasure::new(*radius_m).distance(pt(a), pt(b)),
        }
    }

    /// Azimuth [rad, clockwise from north, in [0, 2π)] of the line a → b at a.
    pub fn azimuth(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let deg = match self {
            Surface::Plane => (b[0] - a[0]).atan2(b[1] - a[1]).to_degrees(),
            Surface::Wgs84 => Geodesic.bearing(pt(a), pt(b)),
            Surface::Sphere { radius_m } => HaversineMeasure::new(*radius_m).bearing(pt(a), pt(b)),
        };
        deg.to_radians().rem_euclid(2.0 * std::f64::consts::PI)
    }

    /// The point reached from `a` after `d` metres at azimuth `az` [rad].
    pub fn destination(&self, a: [f64; 2], az: f64, d: f64) -> [f64; 2] {
        let p = match self {
            Surface::Plane => return [a[0] + d * az.sin(), a[1] + d * az.cos()],
            Surface::Wgs84 => Geodesic.destination(pt(a), az.to_degrees(), d),
            Surface::Sphere { radius_m } => {
                HaversineMeasure::new(*radius_m).destination(pt(a), az.to_degrees(), d)
            }
        };
        [p.x(), p.y()]
    }

    /// Length [m] of a polyline, summed piece by piece.
    pub fn length(&self, coords: &[[f64; 2]]) -> f64 {
        coords.windows(2).map(|w| self.distance(w[0], w[1])).sum()
    }

    /// Azimuth [rad, in [0, 2π)] of the line a → b at its midpoint (on a curved surface the
    /// azimuth of a geodesic changes along it; the midpoint value is the segment's).
    pub fn azimuth_at_mid(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        match self {
            Surface::Plane => self.azimuth(a, b),
            _ => {
                let m = self.midpoint(a, b);
                self.azimuth(m, b)
            }
        }
    }

    /// Midpoint of the line a → b.
    pub fn midpoint(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        match self {
            Surface::Plane => [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0],
            _ => self.destination(a, self.azimuth(a, b), self.distance(a, b) / 2.0),
        }
    }

    /// Centroid of points: the mean on the plane; on a curved surface the mean of the unit
    /// vectors, back to lon/lat (safe across the antimeridian).
    pub fn centroid(&self, pts: &[[f64; 2]]) -> [f64; 2] {
        let n = pts.len().max(1) as f64;
        match self {
            Surface::Plane => {
                let s = pts
                    .iter()
                    .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
                [s[0] / n, s[1] / n]
            }
            _ => {
                let mut v = [0.0f64; 3];
                for p in pts {
                    let (lo, la) = (p[0].to_radians(), p[1].to_radians());
                    v[0] += la.cos() * lo.cos();
                    v[1] += la.cos() * lo.sin();
                    v[2] += la.sin();
                }
                let lon = v[1].atan2(v[0]).to_degrees();
                let lat = v[2].atan2(v[0].hypot(v[1])).to_degrees();
                [lon, lat]
            }
        }
    }
}

fn pt(a: [f64; 2]) -> Point<f64> {
    Point::new(a[0], a[1])
}

/// A surface with an origin: the local plane of the measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The surface.
    pub surface: Surface,
    /// Origin, in the input coordinates (metres or lon/lat).
    pub origin: [f64; 2],
}

impl Frame {
    /// A frame about `origin`.
    pub fn new(surface: Surface, origin: [f64; 2]) -> Frame {
        Frame { surface, origin }
    }

    /// A frame about the centroid of `pts`, recentred once so that the local centroid of the
    /// points is at the origin to second order.
    pub fn about(surface: Surface, pts: &[[f64; 2]]) -> Frame {
        let f = Frame::new(surface, surface.centroid(pts));
        if !surface.is_geographic() {
            return f;
        }
        let loc: Vec<[f64; 2]> = pts.iter().map(|p| f.to_local(*p)).collect();
        let c = Surface::Plane.centroid(&loc);
        Frame::new(surface, f.from_local(c))
    }

    /// Local plane coordinates [m] (x east, y north) of a point.
    pub fn to_local(&self, p: [f64; 2]) -> [f64; 2] {
        match self.surface {
            Surface::Plane => [p[0] - self.origin[0], p[1] - self.origin[1]],
            s => {
                let d = s.distance(self.origin, p);
                if d == 0.0 {
                    return [0.0, 0.0];
                }
                let az = s.azimuth(self.origin, p);
                [d * az.sin(), d * az.cos()]
            }
        }
    }

    /// The point of the surface at local coordinates `q` [m].
    pub fn from_local(&self, q: [f64; 2]) -> [f64; 2] {
        match self.surface {
            Surface::Plane => [q[0] + self.origin[0], q[1] + self.origin[1]],
            s => {
                let d = q[0].hypot(q[1]);
                if d == 0.0 {
                    return self.origin;
                }
                s.destination(self.origin, q[0].atan2(q[1]), d)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_round_trip_and_radial_exactness() {
        for s in [
            Surface::Wgs84,
            Surface::Sphere {
                radius_m: 3_389_500.0,
            },
        ] {
            let f = Frame::new(s, [-116.4, 34.4]);
            let p = [-116.1, 34.7];
            let q = f.to_local(p);
            let back = f.from_local(q);
            assert!((back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9);
            // distance from the origin is exact in the local plane
            let d = s.distance(f.origin, p);
            assert!((q[0].hypot(q[1]) - d).abs() < 1e-6);
        }
    }

    #[test]
    fn sphere_quarter_meridian() {
        let s = Surface::Sphere { radius_m: 1000.0 };
        let d = s.distance([0.0, 0.0], [0.0, 90.0]);
        assert!((d - 1000.0 * std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert!(s.azimuth([0.0, 0.0], [0.0, 10.0]).abs() < 1e-12);
        let e = s.azimuth([0.0, 0.0], [10.0, 0.0]);
        assert!((e - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn centroid_across_antimeridian() {
        let c = Surface::Wgs84.centroid(&[[179.0, 10.0], [-179.0, 10.0]]);
        assert!((c[0].abs() - 180.0).abs() < 1e-9, "{c:?}");
    }
}
