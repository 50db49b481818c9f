//! Retent or moving (thesis tables 4.2 and 4.6), from how the droplet's centre of mass moves
//! after gravity is switched on.
//!
//! Criterion: over the last `window` fraction of the time since gravity came on, fit the height
//! of the centre of mass against time by least squares; the droplet is `moving` when the
//! downward speed (minus the slope) exceeds `threshold_mm_s`, and `retent` otherwise. A droplet
//! that slid off the lower end of the modelled wall is `moving`. The slope's 95 % confidence
//! interval (Student's t, n − 2 degrees of freedom) is reported, and a speed whose interval
//! contains the threshold is `undecided`. A retained droplet still oscillates by a
//! few mm/s in its centre-of-mass velocity, which is why an instantaneous speed is not used.

pub use crate::results::status::{Status, StatusResult};

/// A least-squares slope and its 95 % confidence half-width: [`slope_se`] × Student's t with
/// n − 2 degrees of freedom. `None` with fewer than three points.
pub fn slope_ci95(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (_, slope, se) = slope_se(t, y)?;
    let tq = crate::stats::t_975(t.len() as f64 - 2.0)?;
    Some((slope, tq * se))
}

/// The least-squares line y = a + b x with its slope's standard error from the scatter about
/// the line, [`slope_standard_error`]; (a, b, se). `None` with fewer than three points.
pub fn slope_se(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let (a, b, rss) = fit_line_rss(x, y)?;
    Some((a, b, slope_standard_error(x, rss)?))
}

/// The standard error of a least-squares slope over the abscissae `x` whose residual sum of
/// squares is `rss`: √(rss / (n − 2) / Σ(x − x̄)²). `None` with fewer than three points or
/// with all `x` equal.
pub fn slope_standard_error(x: &[f64], rss: f64) -> Option<f64> {
    if x.len() < 3 {
        return None;
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    (sxx > 0.0).then(|| (rss / (n - 2.0) / sxx).sqrt())
}

/// The least-squares line y = a + b x with its residual sum of squares; (a, b, rss).
pub fn fit_line_rss(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let (a, b, _) = fit_line(x, y)?;
    Some((a, b, residuals(x, y, a, b).map(|r| r * r).sum()))
}

/// The least-squares line y = a + b x with its residuals (in the points' order) and their sum
/// of squares; (a, b, residuals, rss). For the callers that also read the residuals' serial
/// correlation.
pub fn fit_line_residuals(x: &[f64], y: &[f64]) -> Option<(f64, f64, Vec<f64>, f64)> {
    let (a, b, _) = fit_line(x, y)?;
    let res: Vec<f64> = residuals(x, y, a, b).collect();
    let rss = res.iter().map(|r| r * r).sum();
    Some((a, b, res, rss))
}

/// The residuals yᵢ − a − b xᵢ of the points about the line y = a + b x.
pub fn residuals<'a>(x: &'a [f64], y: &'a [f64], a: f64, b: f64) -> impl Iterator<Item = f64> + 'a {
    x.iter().zip(y).map(move |(xi, yi)| yi - a - b * xi)
}

/// Least-squares line y = a + b x; (a, b, r²).
pub fn fit_line(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let n = x.len() as f64;
    if x.len() < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let syy: f64 = y.iter().map(|v| (v - my).powi(2)).sum();
    if sxx == 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    Some((my - b * mx, b, r2))
}

/// Classify from samples of time `t` (s) and centre-of-mass height `up` (m). `None` when fewer
/// than three samples fall in the window (e.g. the run ended before gravity came on).
pub fn classify(
    t: &[f64],
    up: &[f64],
    t_gravity: f64,
    window: f64,
    threshold_mm_s: f64,
    slid_off: bool,
) -> Option<StatusResult> {
    let t_end = *t.last()?;
    let t0 = t_end - window * (t_end - t_gravity).max(0.0);
    let (ts, ys): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(up)
        .filter(|(a, _)| **a >= t0.max(t_gravity))
        .map(|(a, b)| (*a, *b))
        .unzip();
    let (slope, half) = slope_ci95(&ts, &ys)?;
    let speed = -slope * 1e3;
    let (lo, hi) = (speed - half * 1e3, speed + half * 1e3);
    let status = if slid_off || lo > threshold_mm_s {
        Status::Moving
    } else if hi <= threshold_mm_s {
        Status::Retent
    } else {
        Status::Undecided
    };
    Some(StatusResult {
        status,
        speed_mm_s: speed,
        speed_ci95_mm_s: [lo, hi],
        window_s: [ts[0], t_end],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steadily_translated_droplet_is_moving_and_one_at_rest_retent() {
        let t: Vec<f64> = (0..=150).map(|i| i as f64 * 1e-3).collect();
        // gravity at 0.05 s, then sliding at 20 mm/s with a 3 mm/s wobble
        let sliding: Vec<f64> = t
            .iter()
            .map(|&s| -0.02 * (s - 0.05).max(0.0) + 3e-6 * (s * 400.0).sin())
            .collect();
        let r = classify(&t, &sliding, 0.05, 0.3, 5.0, false).unwrap();
        assert_eq!(r.status, Status::Moving);
        assert!((r.speed_mm_s - 20.0).abs() < 1.0, "{r:?}");
        assert!(r.speed_ci95_mm_s[0] < 20.0 && r.speed_ci95_mm_s[1] > 20.0 - 1.0);
        let resting: Vec<f64> = t
            .iter()
            .map(|&s| -3e-4 + 3e-6 * (s * 400.0).sin())
            .collect();
        let r = classify(&t, &resting, 0.05, 0.3, 5.0, false).unwrap();
        assert_eq!(r.status, Status::Retent);
        assert!(r.speed_mm_s.abs() < 1.0);
        assert_eq!(
            classify(&t, &resting, 0.05, 0.3, 5.0, true).unwrap().status,
            Status::Moving
        );
        assert!(classify(&t[..2], &resting[..2], 0.0, 0.3, 5.0, false).is_none());
        // 5 mm/s with a wobble as large as the signal: the interval contains the threshold
        let edge: Vec<f64> = t
            .iter()
            .map(|&s| -0.005 * (s - 0.05).max(0.0) + 2e-5 * (s * 400.0).sin())
            .collect();
        let r = classify(&t, &edge, 0.05, 0.3, 5.0, false).unwrap();
        assert!(
            r.speed_ci95_mm_s[0] < 5.0 && r.speed_ci95_mm_s[1] > 5.0,
            "{r:?}"
        );
        assert_eq!(r.status, Status::Undecided);
        let r = classify(&t, &edge, 0.05, 0.3, 3.0, false).unwrap();
        assert_eq!(r.status, Status::Moving, "{r:?}");
    }

    #[test]
    fn slope_matches_a_hand_computation() {
        let (s, h) = slope_ci95(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.5]).unwrap();
        // Σ(t−1.5)(y−4.125) / Σ(t−1.5)² = 10.75/5 = 2.15
        assert!((s - 2.15).abs() < 1e-12);
        // residuals 0.1, −0.05, −0.2, 0.15 about y = 0.9 + 2.15 t: rss 0.075, se √(0.075/2/5)
        let (a, b, se) = slope_se(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.5]).unwrap();
        assert!((a - 0.9).abs() < 1e-12 && (b - 2.15).abs() < 1e-12);
        assert!((se - 0.0075f64.sqrt()).abs() < 1e-12, "{se}");
        // Student's t at 2 degrees of freedom, 4.302653
        assert!((h - 4.302653 * se).abs() < 1e-5, "{h}");
        assert!(slope_se(&[0.0, 1.0], &[1.0, 3.0]).is_none());
        let r: Vec<f64> = residuals(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.5], a, b).collect();
        for (ri, want) in r.iter().zip([0.1, -0.05, -0.2, 0.15]) {
            assert!((ri - want).abs() < 1e-12, "{r:?}");
        }
        let (_, _, rss) = fit_line_rss(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.5]).unwrap();
        assert!((rss - 0.075).abs() < 1e-12, "{rss}");
        assert_eq!(slope_standard_error(&[0.0, 1.0, 2.0, 3.0], rss), Some(se));
        assert!(slope_standard_error(&[2.0, 2.0, 2.0], 1.0).is_none());
        // the line with its residuals: the same line, residuals and rss
        let (a2, b2, res, rss2) =
            fit_line_residuals(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.5]).unwrap();
        assert_eq!((a2, b2, &res, rss2), (a, b, &r, rss));
        assert!(fit_line_residuals(&[1.0, 1.0], &[0.0, 2.0]).is_none());
    }
}
