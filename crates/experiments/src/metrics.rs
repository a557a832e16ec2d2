//! The paper's figures of merit, computed from sampled signals. Each function states the
//! reading of the paper it implements; the experiments and the report call only these.

/// A signal sampled at increasing times.
#[derive(Clone, Copy)]
pub struct Series<'a> {
    pub time: &'a [f64],
    pub value: &'a [f64],
}

impl<'a> Series<'a> {
    pub fn new(time: &'a [f64], value: &'a [f64]) -> Series<'a> {
        assert_eq!(time.len(), value.len(), "a series needs one value per time");
        Series { time, value }
    }

    /// The run's duration in whole seconds, as eq. 22's T.
    pub fn whole_seconds(&self) -> usize {
        match (self.time.first(), self.time.last()) {
            (Some(a), Some(b)) => ((b - a) + 1e-9).floor().max(0.0) as usize,
            _ => 0,
        }
    }

    /// The value at each whole second t = 1…T (the sample at or nearest before t).
    pub fn each_second(&self, seconds: usize) -> Vec<f64> {
        let start = self.time.first().copied().unwrap_or(0.0);
        let mut out = Vec::with_capacity(seconds);
        let mut k = 0;
        for s in 1..=seconds {
            let t = start + s as f64;
            while k + 1 < self.time.len() && self.time[k + 1] <= t + 1e-9 {
                k += 1;
            }
            out.push(self.value[k]);
        }
        out
    }
}

/// Eq. 22, the robustness margin Δθ̂_z in degrees:
/// `|Σ Δθ₁(t) − Σ Δθ₂(t)| + |Σ Δθ₁(t) − Σ Δθ₃(t)|`, t = 1…T, with Δθ₁, Δθ₂, Δθ₃ the
/// signed steering-angle errors [rad in, degrees out] of the runs without, with
/// intermittent and with continuous interference, sampled once a second. T is the
/// shortest of the three runs in whole seconds, so the three sums cover the same times.
pub fn robustness_margin(none: Series, intermittent: Series, continuous: Series) -> f64 {
    let seconds = none
        .whole_seconds()
        .min(intermittent.whole_seconds())
        .min(continuous.whole_seconds());
    let sum = |s: Series| {
        s.each_second(seconds)
            .iter()
            .map(|v| v.to_degrees())
            .sum::<f64>()
    };
    let (s1, s2, s3) = (sum(none), sum(intermittent), sum(continuous));
    (s1 - s2).abs() + (s1 - s3).abs()
}

/// The robot's position at its closest approach to a key position, and the deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyPositionDeviation {
    pub key: (f64, f64),
    pub closest: (f64, f64),
    /// `closest − key` [m], Table 4's (Δx, Δy).
    pub dx: f64,
    pub dy: f64,
    pub distance: f64,
    pub time: f64,
}

/// Table 4's deviation at a key position: where the trajectory comes closest to it.
pub fn key_position_deviation(
    time: &[f64],
    x: &[f64],
    y: &[f64],
    key: (f64, f64),
) -> Option<KeyPositionDeviation> {
    let best = (0..x.len()).min_by(|&a, &b| {
        (x[a] - key.0)
            .hypot(y[a] - key.1)
            .total_cmp(&(x[b] - key.0).hypot(y[b] - key.1))
    })?;
    let (dx, dy) = (x[best] - key.0, y[best] - key.1);
    Some(KeyPositionDeviation {
        key,
        closest: (x[best], y[best]),
        dx,
        dy,
        distance: dx.hypot(dy),
        time: time[best],
    })
}

/// Peak and RMS of |value| (for the steering-angle deviation after settling, the caller
/// passes the samples at `t ≥ t_settled` while driving).
pub fn peak_and_rms(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (mut peak, mut sum, mut n) = (0.0f64, 0.0, 0usize);
    for v in values {
        peak = peak.max(v.abs());
        sum += v * v;
        n += 1;
    }
    (peak, if n == 0 { 0.0 } else { (sum / n as f64).sqrt() })
}

/// The Fig. 6 band: the smallest symmetric ±b that holds `fraction` of the samples of
/// |value| (1.0 gives the peak).
pub fn band(values: impl IntoIterator<Item = f64>, fraction: f64) -> f64 {
    let mut v: Vec<f64> = values.into_iter().map(f64::abs).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let k = ((fraction.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[k - 1]
}

/// The robot's true cross-track error [m]: the signed distance from `(x, y)` to the
/// nearest point of the route's polyline, positive left of its direction of travel. The
/// controller's own `cross_track_error` is the same quantity of the *measured* pose, so
/// with the Sensors FMU in the loop it carries the position noise (3 mm σ by default),
/// which is no error of the robot's; the tracking figures (E1, E4) take this one.
///
/// Before the first and past the last point the route goes on as the line of its first
/// and last segment, as the controller's own error does, so a robot that overshoots
/// the end along the route is not counted off it.
pub fn true_cross_track(route: &robot_models::guidance::Route, x: f64, y: f64) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let segments = route.points.len().saturating_sub(1);
    for (i, w) in route.points.windows(2).enumerate() {
        let ((ax, ay), (bx, by)) = (w[0], w[1]);
        let (sx, sy) = (bx - ax, by - ay);
        let length2 = sx * sx + sy * sy;
        let (from, to) = (
            if i == 0 { f64::NEG_INFINITY } else { 0.0 },
            if i + 1 == segments {
                f64::INFINITY
            } else {
                1.0
            },
        );
        let along = (((x - ax) * sx + (y - ay) * sy) / length2).clamp(from, to);
        let (dx, dy) = (x - (ax + along * sx), y - (ay + along * sy));
        let distance = (dx * dx + dy * dy).sqrt();
        if distance < best.0 {
            let side = sx * (y - ay) - sy * (x - ax);
            best = (distance, if side < 0.0 { -distance } else { distance });
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn true_cross_track_is_the_signed_distance_to_the_nearest_segment() {
        use robot_models::guidance::Route;
        let straight = Route::straight(10.0).unwrap();
        assert_eq!(true_cross_track(&straight, 3.0, 0.25), 0.25);
        assert_eq!(true_cross_track(&straight, 3.0, -0.5), -0.5);
        // Beyond either end: the distance to the route's line, as the controller has it.
        assert!((true_cross_track(&straight, 13.0, 4.0) - 4.0).abs() < 1e-12);
        assert!((true_cross_track(&straight, -2.0, -0.1) + 0.1).abs() < 1e-12);
        // An L: along +x to (4, 0), then along +y to (4, 4). A point inside the corner
        // is left of both legs; one outside is right of both.
        let l = Route::new(vec![(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)]).unwrap();
        assert!((true_cross_track(&l, 3.0, 0.5) - 0.5).abs() < 1e-12);
        assert!((true_cross_track(&l, 3.8, 2.0) - 0.2).abs() < 1e-12);
        assert!((true_cross_track(&l, 4.3, 2.0) + 0.3).abs() < 1e-12);
        assert!((true_cross_track(&l, 5.0, -1.0) + 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn robustness_margin_of_known_sums() {
        // 10 Hz samples over 3 s; each second's sample is the one at t = 1, 2, 3.
        let time: Vec<f64> = (0..=30).map(|k| k as f64 * 0.1).collect();
        let deg = |d: f64| d.to_radians();
        let none: Vec<f64> = time
            .iter()
            .map(|&t| deg(if t >= 1.0 { 1.0 } else { 99.0 }))
            .collect();
        let inter: Vec<f64> = time.iter().map(|_| deg(2.0)).collect();
        let cont: Vec<f64> = time.iter().map(|&t| deg(-t)).collect();
        // Σ none = 3°, Σ inter = 6°, Σ cont = −(1 + 2 + 3)° = −6°: |3 − 6| + |3 + 6| = 12°.
        let m = robustness_margin(
            Series::new(&time, &none),
            Series::new(&time, &inter),
            Series::new(&time, &cont),
        );
        assert!((m - 12.0).abs() < 1e-9, "{m}");
        // Identical runs have no margin to lose.
        assert_eq!(
            robustness_margin(
                Series::new(&time, &none),
                Series::new(&time, &none),
                Series::new(&time, &none)
            ),
            0.0
        );
    }

    #[test]
    fn robustness_margin_uses_the_shortest_run() {
        let long: Vec<f64> = (0..=50).map(|k| k as f64 * 0.1).collect();
        let short: Vec<f64> = (0..=20).map(|k| k as f64 * 0.1).collect();
        let one = |n: usize| vec![1f64.to_radians(); n];
        // T = 2 s: Σ = 2° each; the long run's values after 2 s do not count.
        let mut tail = one(51);
        tail[40] = 50f64.to_radians();
        let m = robustness_margin(
            Series::new(&long, &tail),
            Series::new(&short, &one(21)),
            Series::new(&short, &one(21)),
        );
        assert!(m.abs() < 1e-9, "{m}");
    }

    #[test]
    fn each_second_picks_the_sample_at_the_second() {
        let time = [0.0, 0.4, 0.99999999999, 1.5, 2.0, 2.5];
        let value = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let s = Series::new(&time, &value);
        assert_eq!(s.whole_seconds(), 2);
        assert_eq!(s.each_second(2), vec![2.0, 4.0]);
    }

    #[test]
    fn key_position_at_closest_approach() {
        let time = [0.0, 1.0, 2.0, 3.0];
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 0.1, 0.003, -0.2];
        let d = key_position_deviation(&time, &x, &y, (2.0, 0.0)).unwrap();
        assert_eq!((d.closest, d.time), ((2.0, 0.003), 2.0));
        assert!(
            (d.dx - 0.0).abs() < 1e-15
                && (d.dy - 0.003).abs() < 1e-15
                && (d.distance - 0.003).abs() < 1e-15
        );
        assert!(key_position_deviation(&[], &[], &[], (0.0, 0.0)).is_none());
    }

    #[test]
    fn peak_rms_and_band() {
        let (peak, rms) = peak_and_rms([3.0, -4.0]);
        assert_eq!(peak, 4.0);
        assert!((rms - (12.5f64).sqrt()).abs() < 1e-12);
        assert_eq!(peak_and_rms(std::iter::empty()), (0.0, 0.0));
        let v: Vec<f64> = (1..=100)
            .map(|k| if k % 2 == 0 { k as f64 } else { -(k as f64) })
            .collect();
        assert_eq!(band(v.iter().copied(), 0.95), 95.0);
        assert_eq!(band(v.iter().copied(), 1.0), 100.0);
    }
}
