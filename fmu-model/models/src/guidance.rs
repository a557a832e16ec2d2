//! Route guidance: a route is a polyline of waypoints; the robot follows one segment at a
//! time. At a corner sharper than the threshold it slows to a stop on the waypoint, turns
//! in place (Table 1: the robot can rotate in place) and goes on; gentler corners (the
//! sampled arcs of the `curve` route) are driven through with a curvature feed-forward.
//!
//! Built-in routes: `straight` (from the origin along +x, `straight_length` metres),
//! `curve` (5 m straight, a left quarter circle of `arc_radius`, 5 m straight, the arc
//! sampled every 5 cm), `keypoints` (`resources/keypoints.csv`: the 10 key positions of
//! Table 4 read as metres; docs/MODEL.md §4.2). A `route_file` replaces them: a CSV file
//! of `x,y[,key]` waypoints ([`Route::parse_csv`]), a relative path tried as given, then
//! in the FMU's resources folder.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if w.is_finite() {
        w
    } else {
        0.0
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Route {
    pub points: Vec<(f64, f64)>,
    /// Cumulative length at each point.
    pub cumulative: Vec<f64>,
    /// The points a route file marks as key positions (inspection stops: the robot stops
    /// on each, whatever the corner); all false when none is marked.
    pub key: Vec<bool>,
}

/// Where the robot is relative to a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Distance along the segment from its start (may be < 0 or > length).
    pub along: f64,
    /// Signed cross-track error, positive when the robot is left of the path.
    pub cross_track: f64,
    pub heading: f64,
    pub length: f64,
}

impl Route {
    pub fn new(points: Vec<(f64, f64)>) -> Result<Route, String> {
        let unmarked = vec![false; points.len()];
        Route::with_keys(points, unmarked)
    }

    /// A route whose `key[k]` marks `points[k]` as a key position; a repeated point
    /// keeps the first one's place and is a key if either is.
    pub fn with_keys(points: Vec<(f64, f64)>, keys: Vec<bool>) -> Result<Route, String> {
        let mut clean: Vec<(f64, f64)> = Vec::with_capacity(points.len());
        let mut key: Vec<bool> = Vec::with_capacity(points.len());
        for (p, marked) in points.into_iter().zip(keys) {
            if !(p.0.is_finite() && p.1.is_finite()) {
                return Err(format!("waypoint {p:?} is not finite"));
            }
            match clean.last() {
                Some(q) if libm::hypot(p.0 - q.0, p.1 - q.1) <= 1e-9 => {
                    *key.last_mut().expect("a key per point") |= marked;
                }
                _ => {
                    clean.push(p);
                    key.push(marked);
                }
            }
        }
        if clean.len() < 2 {
            return Err("a route needs at least two distinct waypoints".into());
        }
        let mut cumulative = vec![0.0];
        for w in clean.windows(2) {
            cumulative
                .push(cumulative.last().unwrap() + libm::hypot(w[1].0 - w[0].0, w[1].1 - w[0].1));
        }
        Ok(Route {
            points: clean,
            cumulative,
            key,
        })
    }

    /// The key positions: the marked points, or every waypoint of a route that marks
    /// none (the miss table of `tunnel-cosim route` and `keypoints`).
    pub fn key_positions(&self) -> Vec<(f64, f64)> {
        let marked: Vec<(f64, f64)> = (self.points.iter().zip(&self.key))
            .filter(|(_, &k)| k)
            .map(|(&p, _)| p)
            .collect();
        if marked.is_empty() {
            self.points.clone()
        } else {
            marked
        }
    }

    /// Does the robot stop at the end of `segment`: the route's end, a marked key
    /// position, or a corner sharper than `threshold` (taken by turning in place)?
    pub fn stops_after(&self, segment: usize, threshold: f64) -> bool {
        segment + 1 >= self.segments()
            || self.key[segment + 1]
            || self.corner(segment).abs() > threshold
    }

    pub fn straight(length: f64) -> Result<Route, String> {
        Route::new(vec![(0.0, 0.0), (length, 0.0)])
    }

    pub fn curve(radius: f64) -> Result<Route, String> {
        let lead = 5.0;
        let mut points = vec![(0.0, 0.0), (lead, 0.0)];
        let n = ((FRAC_PI_2 * radius) / 0.05).ceil().max(4.0) as usize;
        for k in 1..=n {
            let phi = FRAC_PI_2 * k as f64 / n as f64;
            points.push((
                lead + radius * libm::sin(phi),
                radius * (1.0 - libm::cos(phi)),
            ));
        }
        points.push((lead + radius, radius + lead));
        Route::new(points)
    }

    /// A route file: a line `x,y[,key]` per waypoint in metres (`#` comments and a header
    /// line allowed); `key` 1 (or `true`, `key`) marks a key position, 0 or empty not.
    pub fn parse_csv(text: &str) -> Result<Route, String> {
        let (mut points, mut keys) = (Vec::new(), Vec::new());
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let (x, y) = match fields.as_slice() {
                [x, y, ..] => (x.parse::<f64>(), y.parse::<f64>()),
                _ => return Err(format!("line {}: expected x,y, found {line:?}", i + 1)),
            };
            let (Ok(x), Ok(y)) = (x, y) else {
                if points.is_empty() {
                    continue; // header line
                }
                return Err(format!(
                    "line {}: expected two numbers, found {line:?}",
                    i + 1
                ));
            };
            let key = match fields.get(2).copied().unwrap_or("") {
                "1" | "true" | "key" => true,
                "0" | "false" | "" => false,
                other => {
                    return Err(format!(
                    "line {}: the third field marks a key position with 1 or 0, found {other:?}",
                    i + 1
                ))
                }
            };
            points.push((x, y));
            keys.push(key);
        }
        Route::with_keys(points, keys)
    }

    /// A built-in route by name: `straight`, `curve`, or `keypoints` (from the FMU's
    /// resources folder).
    pub fn built_in(
        name: &str,
        straight_length: f64,
        arc_radius: f64,
        resources: Option<&Path>,
    ) -> Result<Route, String> {
        match name {
            "straight" => Route::straight(straight_length),
            "curve" => Route::curve(arc_radius),
            "keypoints" => {
                let dir = resources.ok_or("route keypoints needs the FMU's resources folder, and the importer passed no usable fmuResourceLocation")?;
                let path = dir.join("keypoints.csv");
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("reading {}: {e}", path.display()))?;
                Route::parse_csv(&text).map_err(|e| format!("{}: {e}", path.display()))
            }
            other => Err(format!("no built-in route {other:?}")),
        }
    }

    /// A route from a CSV file of x,y waypoints; a relative path that does not exist as
    /// given is looked up in the FMU's resources folder.
    pub fn from_file(file: &str, resources: Option<&Path>) -> Result<Route, String> {
        let path = Path::new(file);
        let path = match resources {
            Some(dir) if path.is_relative() && !path.exists() => dir.join(path),
            _ => path.to_owned(),
        };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("route_file {file:?} cannot be read: {e}"))?;
        Route::parse_csv(&text).map_err(|e| format!("route_file {file:?}: {e}"))
    }

    pub fn segments(&self) -> usize {
        self.points.len() - 1
    }

    pub fn length(&self) -> f64 {
        *self.cumulative.last().unwrap()
    }

    pub fn heading(&self, segment: usize) -> f64 {
        let (a, b) = (self.points[segment], self.points[segment + 1]);
        libm::atan2(b.1 - a.1, b.0 - a.0)
    }

    /// Turn angle at the end of `segment` (0 at the route's end).
    pub fn corner(&self, segment: usize) -> f64 {
        if segment + 1 >= self.segments() {
            0.0
        } else {
            wrap_angle(self.heading(segment + 1) - self.heading(segment))
        }
    }

    pub fn project(&self, segment: usize, x: f64, y: f64) -> Projection {
        let (a, b) = (self.points[segment], self.points[segment + 1]);
        let length = self.cumulative[segment + 1] - self.cumulative[segment];
        let (tx, ty) = ((b.0 - a.0) / length, (b.1 - a.1) / length);
        let (dx, dy) = (x - a.0, y - a.1);
        Projection {
            along: dx * tx + dy * ty,
            cross_track: tx * dy - ty * dx,
            heading: libm::atan2(ty, tx),
            length,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_route_file_marks_key_positions_and_the_robot_stops_on_them() {
        let text = "# a tunnel\nx,y,key\n0,0,1\n5,0\n10,0,1\n10,0,0\n10,8,1\n";
        let r = Route::parse_csv(text).unwrap();
        assert_eq!(
            r.points,
            vec![(0.0, 0.0), (5.0, 0.0), (10.0, 0.0), (10.0, 8.0)]
        );
        assert_eq!(
            r.key,
            vec![true, false, true, true],
            "a repeated point keeps its mark"
        );
        assert_eq!(
            r.key_positions(),
            vec![(0.0, 0.0), (10.0, 0.0), (10.0, 8.0)]
        );
        // A straight pass through (5, 0) unless marked; the marked (10, 0) is a stop even
        // below the corner threshold; the end always is.
        assert!(!r.stops_after(0, 3.2));
        assert!(r.stops_after(1, 3.2));
        assert!(r.stops_after(2, 3.2));
        let unmarked = Route::parse_csv("0,0\n5,0\n10,0\n").unwrap();
        assert_eq!(
            unmarked.key_positions(),
            unmarked.points,
            "no marks: every waypoint"
        );
        assert!(!unmarked.stops_after(0, 0.35));
        let bad = Route::parse_csv("0,0\n5,0,maybe\n").unwrap_err();
        assert!(bad.contains("line 2") && bad.contains("\"maybe\""), "{bad}");
    }

    #[test]
    fn projection_on_each_route_type() {
        let s = Route::straight(10.0).unwrap();
        let p = s.project(0, 3.0, 0.2);
        assert!((p.along - 3.0).abs() < 1e-12 && (p.cross_track - 0.2).abs() < 1e-12);
        let c = Route::curve(5.0).unwrap();
        assert!((c.length() - (10.0 + FRAC_PI_2 * 5.0)).abs() < 1e-2);
        assert!((c.heading(c.segments() - 1) - FRAC_PI_2).abs() < 1e-9);
        // Every arc corner is gentle; the route bends left.
        assert!((0..c.segments() - 1).all(|k| c.corner(k).abs() < 0.05 && c.corner(k) >= 0.0));
        let k = Route::parse_csv("x,y\n# comment\n0,0\n0,1\n1,1\n").unwrap();
        let p = k.project(1, 0.5, 0.9);
        assert!((p.along - 0.5).abs() < 1e-12 && (p.cross_track + 0.1).abs() < 1e-12);
        assert!((k.corner(0) + FRAC_PI_2).abs() < 1e-12);
        assert!(Route::parse_csv("0,0\nfoo,1\n").is_err());
        assert!(Route::parse_csv("0,0\n").is_err());
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for a in [-10.0, -3.2, 0.0, 3.2, 100.0, f64::NAN] {
            let w = wrap_angle(a);
            assert!((-std::f64::consts::PI..=std::f64::consts::PI).contains(&w));
        }
        assert!((wrap_angle(2.0 * std::f64::consts::PI + 0.1) - 0.1).abs() < 1e-12);
    }
}
