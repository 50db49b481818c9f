//! How far a drop's angle still had to go when its run ended: θ(t) of one start, fitted over
//! the run's second half as an exponential relaxation θ(t) = θ_rest + A·e^{−(t − t₀)/τ}
//! ([`relaxation`]), and its drift between the last two quarters ([`drift`]), the last being
//! the window whose mean the equilibrium runs report. A contact line that creeps (finding 37:
//! the 0.7 drops' receding start climbs 3.4° between 0.08 s and 0.16 s) shows as a drift and
//! a rest angle beyond the last reading; one that has stopped as neither.

use super::*;
use crate::measure::status::{fit_line_residuals, fit_line_rss, slope_standard_error};
use crate::stats::autoregressive_variance_factor;

/// θ(t) of one run: the mean of its two contact angles at each sample that read both.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AngleTrace {
    pub t_s: Vec<f64>,
    pub theta_deg: Vec<f64>,
}

impl AngleTrace {
    /// The trace of `samples`: the samples with both angles read, in their order.
    pub fn of_samples(samples: &[run::Sample]) -> AngleTrace {
        let (t_s, theta_deg) = samples
            .iter()
            .filter_map(|s| s.angles.both().map(|(a, b)| (s.t, 0.5 * (a.deg + b.deg))))
            .unzip();
        AngleTrace { t_s, theta_deg }
    }

    /// The points from `t0` on.
    fn from(&self, t0: f64) -> (Vec<f64>, Vec<f64>) {
        self.t_s
            .iter()
            .zip(&self.theta_deg)
            .filter(|(t, y)| **t >= t0 - 1e-12 && y.is_finite())
            .map(|(t, y)| (*t, *y))
            .unzip()
    }

    /// The trace's last time (s), NaN when empty.
    pub fn end(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(f64::NAN)
    }

    /// The points up to `t1`: the trace of the same run had it ended there.
    pub fn until(&self, t1: f64) -> AngleTrace {
        let n = self.t_s.partition_point(|&t| t <= t1 + 1e-12);
        AngleTrace {
            t_s: self.t_s[..n].to_vec(),
            theta_deg: self.theta_deg[..n].to_vec(),
        }
    }
}

/// An exponential relaxation fitted to part of a trace.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Relaxation {
    /// θ_rest: the angle the fitted curve tends to (degrees)
    pub rest_deg: f64,
    /// τ (s)
    pub tau_s: f64,
    /// θ_rest minus the fitted curve at the fit's last time: how far beyond the last reading
    /// the rest angle lies (degrees)
    pub left_deg: f64,
    /// the rms of the points about the curve (degrees)
    pub rms_deg: f64,
    /// the fit's first time t₀ (s) and A, the curve minus θ_rest there (degrees)
    pub start_s: f64,
    pub amplitude_deg: f64,
}

impl Relaxation {
    /// The fitted curve at `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        if self.amplitude_deg == 0.0 {
            return self.rest_deg;
        }
        self.rest_deg + self.amplitude_deg * (-(t - self.start_s) / self.tau_s).exp()
    }
}

/// The fitted τ ranges over the fit's span × [1/[`TAU_RANGE`], [`TAU_RANGE`]]; a best τ at
/// the top means the points lie on a line, whose end no exponential within reach tells.
pub const TAU_RANGE: f64 = 30.0;

/// [`Relaxation`] of the trace's points from `t0` on: for each τ the amplitude and θ_rest by
/// linear least squares, τ by the smallest residual (a log grid over [`TAU_RANGE`], then a
/// golden-section search between the best point's neighbours). When the best τ is the grid's
/// largest the points lie on a line: a flat one is at rest at its mean (τ = 0, [`settled`]),
/// a sloped one has no rest angle in reach (`None`). `None` with fewer than six points.
pub fn relaxation(trace: &AngleTrace, t0: f64) -> Option<Relaxation> {
    let (t, y) = trace.from(t0);
    if t.len() < 6 {
        return None;
    }
    let start = t[0];
    let span = t[t.len() - 1] - start;
    if span.is_nan() || span <= 0.0 {
        return None;
    }
    let fit_at = |ln_tau: f64| {
        let tau = ln_tau.exp();
        let x: Vec<f64> = t.iter().map(|ti| (-(ti - start) / tau).exp()).collect();
        fit_line_rss(&x, &y).map_or(f64::INFINITY, |f| f.2)
    };
    let (lo, hi) = ((span / TAU_RANGE).ln(), (span * TAU_RANGE).ln());
    const GRID: usize = 61;
    let grid: Vec<f64> = (0..GRID)
        .map(|i| lo + (hi - lo) * i as f64 / (GRID - 1) as f64)
        .collect();
    let ss: Vec<f64> = grid.iter().map(|&g| fit_at(g)).collect();
    let best = (0..GRID).min_by(|&i, &j| ss[i].total_cmp(&ss[j]))?;
    if !ss[best].is_finite() {
        return None;
    }
    if best == GRID - 1 {
        return settled(&t, &y);
    }
    // golden section on ln τ between the best grid point's neighbours
    let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(GRID - 1)]);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (fit_at(c), fit_at(d));
    for _ in 0..60 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = fit_at(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = fit_at(d);
        }
    }
    let tau = (0.5 * (a + b)).exp();
    let x: Vec<f64> = t.iter().map(|ti| (-(ti - start) / tau).exp()).collect();
    let (rest, amp, ss) = fit_line_rss(&x, &y)?;
    Some(Relaxation {
        rest_deg: rest,
        tau_s: tau,
        left_deg: -amp * (-span / tau).exp(),
        rms_deg: (ss / t.len() as f64).sqrt(),
        start_s: start,
        amplitude_deg: amp,
    })
}

/// The points `t`, `y` that lie on a line (no exponential bends them): at rest at their mean
/// when the line's drift over them is within two standard errors of zero (τ = 0, A = 0),
/// `None` when they still move.
fn settled(t: &[f64], y: &[f64]) -> Option<Relaxation> {
    let (d, se) = line_drift(t, y)?;
    if d.abs() > 2.0 * se {
        return None;
    }
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    Some(Relaxation {
        rest_deg: mean,
        tau_s: 0.0,
        left_deg: 0.0,
        rms_deg: (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt(),
        start_s: t[0],
        amplitude_deg: 0.0,
    })
}

/// How well the relaxation model foretells a run: the [`relaxation`] of its first half (fitted
/// over T/4 to T/2, as a run of half the length would be) at the samples of its last quarter
/// (3T/4 to T), minus the trace's own mean there (degrees). Near zero where the model holds;
/// it says how far to trust a rest angle read from a run of half this one's length. `None`
/// without a relaxation of the first half or a sample in the last quarter.
pub fn forecast_error(trace: &AngleTrace) -> Option<f64> {
    let t_end = trace.end();
    let fit = relaxation(&trace.until(0.5 * t_end), 0.25 * t_end)?;
    let (t, y) = trace.from(0.75 * t_end);
    if t.is_empty() {
        return None;
    }
    let n = t.len() as f64;
    Some(t.iter().map(|&ti| fit.at(ti)).sum::<f64>() / n - y.iter().sum::<f64>() / n)
}

/// The drift of a trace's angle at its end: the slope between the means of its third and its
/// last quarter (from T/2 to 3T/4, from 3T/4 to T) times a quarter's length T/4 (degrees), and
/// that figure's standard error. A line gives its slope × T/4, as a line through the last
/// quarter would; part of a swing longer than a quarter (a 30 mg drop at ratio 0.3 and Δx/2
/// still oscillates with a 36 ms period at 0.08 s) tilts a line through one quarter far more
/// than it parts two quarters' means. The error is the scatter s about the second half's
/// least-squares line, s·√(1/n₃ + 1/n₄) over the two means, widened by the residuals'
/// [`autoregressive_variance_factor`]; ± 1.96 of it covers a still angle under first-order
/// autoregressive noise of 160 samples 96 % of the time at φ = 0, 92 % at 0.5, 88 % at 0.8
/// (the test below). `None` with fewer than two points in either quarter.
pub fn drift(trace: &AngleTrace) -> Option<(f64, f64)> {
    let t_end = trace.end();
    let (t, y) = trace.from(0.5 * t_end);
    let split = t.partition_point(|&ti| ti < 0.75 * t_end - 1e-12);
    if split < 2 || t.len() - split < 2 {
        return None;
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (t3, t4) = t.split_at(split);
    let (y3, y4) = y.split_at(split);
    let per_s = 0.25 * t_end / (mean(t4) - mean(t3));
    let (_, _, residuals, rss) = fit_line_residuals(&t, &y)?;
    let var = rss / (t.len() - 2) as f64 * autoregressive_variance_factor(&residuals);
    let se = (var * (1.0 / t3.len() as f64 + 1.0 / t4.len() as f64)).sqrt();
    Some(((mean(y4) - mean(y3)) * per_s, se * per_s))
}

/// The least-squares line's drift over the points `t`, `y`: its slope times their span, ±
/// the slope's standard error from the scatter about the line widened by the residuals'
/// [`autoregressive_variance_factor`], times the span.
fn line_drift(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (_, slope, residuals, rss) = fit_line_residuals(t, y)?;
    let se = slope_standard_error(t, rss)?;
    let widen = autoregressive_variance_factor(&residuals).sqrt();
    let span = t[t.len() - 1] - t[0];
    Some((slope * span, widen * se * span))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::status::slope_se;

    fn trace(f: impl Fn(f64) -> f64, n: usize, t_end: f64) -> AngleTrace {
        let t_s: Vec<f64> = (1..=n).map(|i| t_end * i as f64 / n as f64).collect();
        let theta_deg = t_s.iter().map(|&t| f(t)).collect();
        AngleTrace { t_s, theta_deg }
    }

    /// A small deterministic wobble of zero mean (a few tenths of a degree).
    fn wobble(t: f64) -> f64 {
        0.3 * (7919.0 * t).sin()
    }

    #[test]
    fn an_exponential_gives_back_its_rest_angle_and_time() {
        let tr = trace(|t| 70.0 - 12.0 * (-t / 0.03).exp(), 160, 0.16);
        let r = relaxation(&tr, 0.04).expect("a relaxation");
        assert!((r.rest_deg - 70.0).abs() < 1e-6, "{r:?}");
        assert!((r.tau_s / 0.03 - 1.0).abs() < 1e-4, "{r:?}");
        assert!(r.rms_deg < 1e-6);
        // the curve is 12·e^{−0.16/0.03} ≈ 0.058° short of rest at the end
        assert!(
            (r.left_deg - 12.0 * (-0.16f64 / 0.03).exp()).abs() < 1e-6,
            "{r:?}"
        );
        // with a wobble the rest angle stays within a few tenths of a degree
        let noisy = trace(|t| 70.0 - 12.0 * (-t / 0.03).exp() + wobble(t), 160, 0.16);
        let r = relaxation(&noisy, 0.04).expect("a relaxation");
        assert!((r.rest_deg - 70.0).abs() < 0.2, "{r:?}");
        assert!((r.rms_deg - 0.3 / 2f64.sqrt()).abs() < 0.05, "{r:?}");
    }

    #[test]
    fn the_rest_angle_lies_beyond_the_last_reading_of_a_slow_relaxation() {
        // τ = 0.05 s, seen over 0.04–0.08 s: the curve is still 6.4° short of rest at the end
        let tr = trace(|t| 69.0 - 20.0 * (-t / 0.05).exp(), 80, 0.08);
        let r = relaxation(&tr, 0.04).expect("a relaxation");
        assert!((r.rest_deg - 69.0).abs() < 1e-5, "{r:?}");
        assert!((r.left_deg - 20.0 * (-1.6f64).exp()).abs() < 1e-5, "{r:?}");
    }

    #[test]
    fn a_relaxation_foretells_its_own_second_half_and_a_late_step_shows() {
        let f = |t: f64| 70.0 - 12.0 * (-t / 0.03).exp();
        let tr = trace(f, 160, 0.16);
        let half = tr.until(0.08);
        assert_eq!(half.t_s.len(), 80);
        assert_eq!(half.end(), 0.08);
        let r = relaxation(&half, 0.04).expect("a relaxation");
        assert!((r.at(0.1) - f(0.1)).abs() < 1e-6, "{r:?}");
        assert!(forecast_error(&tr).expect("a forecast").abs() < 1e-6);
        // the contact line jumps by 3° at 0.1 s: the first half cannot know it
        let jump = trace(|t| f(t) + if t > 0.1 { 3.0 } else { 0.0 }, 160, 0.16);
        let e = forecast_error(&jump).expect("a forecast");
        assert!((e + 3.0).abs() < 1e-3, "{e}");
    }

    #[test]
    fn a_flat_trace_is_at_rest_at_its_mean() {
        let flat = trace(|t| 75.0 + wobble(t), 80, 0.08);
        let r = relaxation(&flat, 0.04).expect("at rest");
        let (t, y) = flat.from(0.04);
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        assert!(
            (r.rest_deg - mean).abs() < 1e-9 && (mean - 75.0).abs() < 0.1,
            "{r:?}"
        );
        assert_eq!((r.tau_s, r.amplitude_deg, r.left_deg), (0.0, 0.0, 0.0));
        assert_eq!(r.at(t[3]), r.rest_deg);
        let exact = trace(|_| 75.0, 80, 0.08);
        assert_eq!(relaxation(&exact, 0.04).map(|r| r.rest_deg), Some(75.0));
        // a flat run foretells its flat end
        let long = trace(|t| 75.0 + wobble(t), 160, 0.16);
        assert!(forecast_error(&long).expect("a forecast").abs() < 0.2);
    }

    #[test]
    fn a_straight_line_or_too_few_points_give_no_rest_angle() {
        let line = trace(|t| 60.0 + 100.0 * t, 80, 0.08);
        assert_eq!(relaxation(&line, 0.04), None);
        let short = trace(|t| 60.0 - (-t / 0.01).exp(), 5, 0.08);
        assert_eq!(relaxation(&short, 0.0), None);
        assert_eq!(drift(&AngleTrace::default()), None);
        assert_eq!(drift(&trace(|_| 60.0, 4, 0.08)), None);
    }

    #[test]
    fn a_settled_angle_has_no_drift_and_a_ramp_its_slope_times_a_quarter() {
        let flat = trace(|t| 75.0 + wobble(t), 80, 0.08);
        let (d, se) = drift(&flat).expect("a drift");
        assert!(d.abs() < 3.0 * se && se < 0.15, "{d} ± {se}");
        let ramp = trace(|t| 60.0 + 50.0 * t, 80, 0.08);
        let (d, se) = drift(&ramp).expect("a drift");
        // 50 °/s over a quarter of 0.08 s
        assert!((d - 50.0 * 0.02).abs() < 1e-9, "{d}");
        assert!(se < 1e-9);
    }

    #[test]
    fn part_of_an_oscillation_is_no_significant_drift() {
        // a swing of ±5° with a 36 ms period, as a 30 mg drop at 0.3 still has at 0.08 s;
        // a quarter of the run holds a little over half a period
        let swing = |t: f64| 118.0 + 5.0 * (2.0 * std::f64::consts::PI * t / 0.036).sin();
        let swing = trace(swing, 80, 0.08);
        // a line through the last quarter reads it as a drift of 17 standard errors …
        let (t, y) = swing.from(0.06);
        let (_, slope, se) = slope_se(&t, &y).unwrap();
        let span = t[t.len() - 1] - t[0];
        assert!(
            (slope * span).abs() > 15.0 * se * span,
            "{} ± {}",
            slope * span,
            se * span
        );
        // … and still of 5 with the correlation of its residuals …
        let (line, widened) = line_drift(&t, &y).unwrap();
        assert!(line.abs() > 5.0 * widened, "{line} ± {widened}");
        // … while the two last quarters' means part by a quarter of that, within 1 se
        let (d, se) = drift(&swing).expect("a drift");
        assert!(
            d.abs() < 0.3 * line.abs() && d.abs() < se,
            "{d} ± {se}, line {line}"
        );
        // scatter that alternates is not widened: the flat trace's wobble has ρ < 0
        let flat = trace(|t| 75.0 + wobble(t), 80, 0.08);
        let (t, y) = flat.from(0.06);
        let (_, _, se) = slope_se(&t, &y).unwrap();
        let (_, unwidened) = line_drift(&t, &y).unwrap();
        assert_eq!(unwidened, se * (t[t.len() - 1] - t[0]));
    }

    /// How often the drift's ±1.96 se covers a zero drift: traces of 160 samples of
    /// first-order autoregressive noise (sd 1°) at φ = 0 (independent), 0.5 and 0.8, 4000 each:
    /// 96 %, 92 % and 88 % (ρ read from 80 residuals falls short of φ).
    #[test]
    fn the_drift_error_covers_a_still_angle_at_its_measured_rate() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        for (phi, lo, hi) in [(0.0, 0.945, 0.975), (0.5, 0.905, 0.94), (0.8, 0.86, 0.895)] {
            let mut covered = 0;
            for _ in 0..4000 {
                let mut x = 0.0;
                let theta_deg: Vec<f64> = (0..160)
                    .map(|_| {
                        x = phi * x
                            + (1.0f64 - phi * phi).sqrt() * crate::stats::standard_normal(&mut rng);
                        70.0 + x
                    })
                    .collect();
                let t_s = (1..=160).map(|i| i as f64 * 1e-3).collect();
                let (d, se) = drift(&AngleTrace { t_s, theta_deg }).unwrap();
                covered += (d.abs() <= 1.96 * se) as usize;
            }
            let rate = covered as f64 / 4000.0;
            assert!(rate >= lo && rate <= hi, "φ {phi}: coverage {rate}");
        }
    }

    #[test]
    fn a_trace_keeps_the_samples_that_read_both_angles() {
        use crate::results::{Reading, Readings};
        let mut samples: Vec<run::Sample> = Vec::new();
        for (i, both) in [(0, true), (1, false), (2, true)] {
            let angles = if both {
                Readings::new(
                    Some(Reading::new(60.0 + i as f64, 1.0)),
                    Some(Reading::new(70.0, 1.0)),
                )
            } else {
                Readings::new(Some(Reading::new(10.0, 1.0)), None)
            };
            samples.push(run::Sample::quiet(i as f64 * 1e-3, 3, angles));
        }
        let tr = AngleTrace::of_samples(&samples);
        assert_eq!(tr.t_s, vec![0.0, 2e-3]);
        assert_eq!(tr.theta_deg, vec![65.0, 66.0]);
        assert_eq!(tr.end(), 2e-3);
    }
}
