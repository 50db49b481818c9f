//! Small sample statistics shared by the measurement, the run summary and the calibration.

/// Mean and sample variance Σ(x − x̄)²/(n − 1) of the values, summed in their order; the
/// variance is 0 for fewer than two values. `None` for no values.
pub fn mean_and_variance<I>(xs: I) -> Option<(f64, f64)>
where
    I: Iterator<Item = f64> + Clone,
{
    let n = xs.clone().count();
    if n == 0 {
        return None;
    }
    let nf = n as f64;
    let mean = xs.clone().sum::<f64>() / nf;
    let var = if n > 1 {
        xs.map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0)
    } else {
        0.0
    };
    Some((mean, var))
}

/// The 97.5 % quantile of Student's t for `dof` degrees of freedom (the half-width of a 95 %
/// interval in standard errors); None for `dof` ≤ 0.
pub fn t_975(dof: f64) -> Option<f64> {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    StudentsT::new(0.0, 1.0, dof)
        .ok()
        .map(|t| t.inverse_cdf(0.975))
}

/// Mean of a time series and its standard error by batch means: the series cut into `batches`
/// consecutive batches of equal length (the first n mod batches values left out), SE = sd of
/// the batch means / √batches, which holds for correlated samples when a batch is much longer
/// than their correlation time. `None` with fewer values than batches or fewer than 2 batches.
pub fn batch_means(xs: &[f64], batches: usize) -> Option<(f64, f64)> {
    if batches < 2 || xs.len() < batches {
        return None;
    }
    let len = xs.len() / batches;
    let skip = xs.len() - len * batches;
    let means: Vec<f64> = xs[skip..]
        .chunks(len)
        .map(|c| c.iter().sum::<f64>() / len as f64)
        .collect();
    let (mean, var) = mean_and_variance(means.iter().copied())?;
    Some((mean, (var / batches as f64).sqrt()))
}

/// The lag-one autocorrelation of a series about its mean, Σ(xᵢ − x̄)(xᵢ₊₁ − x̄) / Σ(xᵢ − x̄)²:
/// near 0 for independent values, cos(2π/P) for an oscillation of period P samples. NaN with
/// fewer than two values or no scatter.
pub fn lag_one_autocorrelation(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return f64::NAN;
    }
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let ss: f64 = xs.iter().map(|x| (x - m).powi(2)).sum();
    let lag: f64 = xs.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    lag / ss
}

/// How much correlation between successive values widens the variance of their mean: the
/// first-order autoregressive model's (1 + ρ)/(1 − ρ), ρ the [`lag_one_autocorrelation`]
/// (the effective count is n over it). 1 for ρ ≤ 0 or undefined: a negative ρ is not taken
/// as a reason to trust the values more than independent ones.
pub fn autoregressive_variance_factor(xs: &[f64]) -> f64 {
    let rho = lag_one_autocorrelation(xs);
    if rho > 0.0 {
        (1.0 + rho) / (1.0 - rho)
    } else {
        1.0
    }
}

/// A straight line y = a + b x fitted by weighted least squares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineFit {
    pub intercept: f64,
    pub slope: f64,
    /// the weighted r² = S_xy² / (S_xx S_yy)
    pub r2: f64,
    pub intercept_se: f64,
    pub slope_se: f64,
    /// the reduced χ² = Σ w (y − a − b x)² / (n − 2) = (S_yy − S_xy²/S_xx)/(n − 2), NaN with
    /// two points: about 1 where the points scatter about the line as their errors say; above
    /// it, the errors leave out a scatter of their own and the slope's true error is about
    /// √χ²_ν times `slope_se` (the Birge ratio)
    pub chi2_nu: f64,
}

impl LineFit {
    /// No line: every field NaN.
    pub const NAN: LineFit = LineFit {
        intercept: f64::NAN,
        slope: f64::NAN,
        r2: f64::NAN,
        intercept_se: f64::NAN,
        slope_se: f64::NAN,
        chi2_nu: f64::NAN,
    };
}

/// The weights 1/se² of points (x, y) whose values carry the errors `se`: `None` without points,
/// with lengths that differ, or with an error that is not finite and positive.
fn weights(x: &[f64], y: &[f64], se: &[f64]) -> Option<Vec<f64>> {
    if x.is_empty() || x.len() != y.len() || x.len() != se.len() {
        return None;
    }
    se.iter()
        .map(|s| (s.is_finite() && *s > 0.0).then(|| 1.0 / (s * s)))
        .collect()
}

/// The line through points whose values y carry independent errors `se`, each weighted by
/// 1/se² (the minimum-variance linear unbiased fit; Aitken): with W = Σw, x̄ = Σwx/W,
/// ȳ = Σwy/W, S_xx = Σw(x − x̄)², S_xy = Σw(x − x̄)(y − ȳ): b = S_xy/S_xx, a = ȳ − b x̄,
/// se(b) = 1/√S_xx, se(a) = √(1/W + x̄²/S_xx). `None` with fewer than two points, an error
/// that is not finite and positive, or all x equal.
pub fn weighted_line(x: &[f64], y: &[f64], se: &[f64]) -> Option<LineFit> {
    if x.len() < 2 {
        return None;
    }
    let w = weights(x, y, se)?;
    let total: f64 = w.iter().sum();
    let mean = |v: &[f64]| v.iter().zip(&w).map(|(v, w)| v * w).sum::<f64>() / total;
    let (mx, my) = (mean(x), mean(y));
    let sum = |f: &dyn Fn(f64, f64) -> f64| {
        x.iter()
            .zip(y)
            .zip(&w)
            .map(|((&xi, &yi), wi)| wi * f(xi - mx, yi - my))
            .sum::<f64>()
    };
    let (sxx, sxy, syy) = (
        sum(&|dx, _| dx * dx),
        sum(&|dx, dy| dx * dy),
        sum(&|_, dy| dy * dy),
    );
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(LineFit {
        intercept: my - slope * mx,
        slope,
        r2: if syy > 0.0 {
            sxy * sxy / (sxx * syy)
        } else {
            1.0
        },
        intercept_se: (1.0 / total + mx * mx / sxx).sqrt(),
        slope_se: 1.0 / sxx.sqrt(),
        chi2_nu: if x.len() > 2 {
            (syy - sxy * sxy / sxx).max(0.0) / (x.len() - 2) as f64
        } else {
            f64::NAN
        },
    })
}

/// The line through the origin y = b x over points whose values carry independent errors
/// `se`, each weighted by w = 1/se²: b = Σwxy / Σwx², se(b) = 1/√Σwx², χ²_ν = Σw(y − bx)²/(n − 1)
/// (NaN with one point), r² the uncentred (Σwxy)²/(Σwx² Σwy²); the intercept is 0 with no
/// error. For a law with no offset (Laplace's: no pressure outside a drop), whose one
/// parameter a line with a free intercept over a short range of x pins far less well.
/// `None` without points, with an error that is not finite and positive, or all x zero.
pub fn weighted_line_through_origin(x: &[f64], y: &[f64], se: &[f64]) -> Option<LineFit> {
    let w = weights(x, y, se)?;
    let sum = |f: &dyn Fn(f64, f64) -> f64| {
        x.iter()
            .zip(y)
            .zip(&w)
            .map(|((&xi, &yi), wi)| wi * f(xi, yi))
            .sum::<f64>()
    };
    let (sxx, sxy, syy) = (sum(&|x, _| x * x), sum(&|x, y| x * y), sum(&|_, y| y * y));
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(LineFit {
        intercept: 0.0,
        slope,
        r2: if syy > 0.0 {
            sxy * sxy / (sxx * syy)
        } else {
            1.0
        },
        intercept_se: 0.0,
        slope_se: 1.0 / sxx.sqrt(),
        chi2_nu: if x.len() > 1 {
            (syy - sxy * sxy / sxx).max(0.0) / (x.len() - 1) as f64
        } else {
            f64::NAN
        },
    })
}

/// A standard normal draw by the Box–Muller transform (for synthetic noise in tests).
#[cfg(test)]
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let (u1, u2): (f64, f64) = (rng.random(), rng.random());
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Batch means: the formula on a small series, and on an AR(1) series (correlation 0.9,
    /// unit innovations: sd of the mean ≈ √((1+φ)/(1−φ)/(1−φ²)/n)) an SE within 20 % of the
    /// true one, where the naive sd/√n is 4.4× too small.
    #[test]
    fn batch_means_give_the_standard_error_of_a_correlated_mean() {
        assert_eq!(batch_means(&[1.0, 2.0, 3.0], 4), None);
        assert_eq!(batch_means(&[1.0, 2.0, 3.0], 1), None);
        // 7 values, 3 batches of 2 after skipping the first: means 2.5, 4.5, 9.5
        let (m, se) = batch_means(&[100.0, 2.0, 3.0, 4.0, 5.0, 9.0, 10.0], 3).unwrap();
        assert!((m - 5.5).abs() < 1e-12, "{m}");
        let var = ((3.0f64).powi(2) + 1.0 + 16.0) / 2.0;
        assert!((se - (var / 3.0).sqrt()).abs() < 1e-12, "{se}");
        let phi = 0.9;
        let n = 200_000;
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut x = 0.0;
        let xs: Vec<f64> = (0..n)
            .map(|_| {
                x = phi * x + (rng.uniform() - 0.5) * 12f64.sqrt();
                x
            })
            .collect();
        let (_, se) = batch_means(&xs, 50).unwrap();
        let var_x = 1.0 / (1.0 - phi * phi);
        let truth = (var_x * (1.0 + phi) / (1.0 - phi) / n as f64).sqrt();
        assert!((se / truth - 1.0).abs() < 0.2, "se {se}, truth {truth}");
        let naive = (var_x / n as f64).sqrt();
        assert!(truth / naive > 4.0);
        // the series' own lag-one autocorrelation is its φ
        let rho = lag_one_autocorrelation(&xs);
        assert!((rho - phi).abs() < 0.005, "{rho}");
    }

    /// The lag-one autocorrelation by hand (1, 2, 4: deviations −4/3, −1/3, 5/3), of an
    /// alternating series and of a sampled sine of period 36 samples (cos(2π/36) = 0.985).
    #[test]
    fn the_lag_one_autocorrelation_follows_its_formula() {
        let r = lag_one_autocorrelation(&[1.0, 2.0, 4.0]);
        assert!(
            (r - (4.0 / 9.0 - 5.0 / 9.0) / (42.0 / 9.0)).abs() < 1e-12,
            "{r}"
        );
        let alt: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!((lag_one_autocorrelation(&alt) + 0.99).abs() < 1e-12);
        let sine: Vec<f64> = (0..360)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / 36.0).sin())
            .collect();
        let r = lag_one_autocorrelation(&sine);
        assert!(
            (r - (2.0 * std::f64::consts::PI / 36.0).cos()).abs() < 0.005,
            "{r}"
        );
        assert!(lag_one_autocorrelation(&[1.0]).is_nan());
        assert!(lag_one_autocorrelation(&[2.0, 2.0]).is_nan());
        let f = autoregressive_variance_factor(&sine);
        assert!(
            (f - (1.0 + r) / (1.0 - r)).abs() < 1e-12 && f > 100.0,
            "{f}"
        );
        assert_eq!(autoregressive_variance_factor(&alt), 1.0);
        assert_eq!(autoregressive_variance_factor(&[1.0]), 1.0);
    }

    /// Through the origin: points on y = 3x give b = 3 with no scatter; three uneven points
    /// give the hand-worked b = Σwxy/Σwx², its error and χ²_ν against the residuals.
    #[test]
    fn the_line_through_the_origin_follows_its_formulas() {
        let on = weighted_line_through_origin(&[1.0, 2.0], &[3.0, 6.0], &[0.1, 0.2]).unwrap();
        assert!((on.slope - 3.0).abs() < 1e-12 && on.chi2_nu.abs() < 1e-12);
        assert_eq!((on.intercept, on.intercept_se), (0.0, 0.0));
        let (x, y, se) = ([1.0, 2.0, 4.0], [1.2, 1.9, 4.3], [0.1, 0.2, 0.5]);
        let f = weighted_line_through_origin(&x, &y, &se).unwrap();
        // w = 100, 25, 4: Σwx² = 100 + 100 + 64, Σwxy = 120 + 95 + 68.8
        let (sxx, sxy) = (264.0, 283.8);
        assert!((f.slope - sxy / sxx).abs() < 1e-12);
        assert!((f.slope_se - 1.0 / sxx.sqrt()).abs() < 1e-12);
        let chi2: f64 = (0..3)
            .map(|i| ((y[i] - f.slope * x[i]) / se[i]).powi(2))
            .sum();
        assert!(
            (f.chi2_nu - chi2 / 2.0).abs() < 1e-9,
            "{} {}",
            f.chi2_nu,
            chi2 / 2.0
        );
        assert!(
            weighted_line_through_origin(&[1.0], &[2.0], &[0.1])
                .unwrap()
                .chi2_nu
                .is_nan()
        );
        assert!(weighted_line_through_origin(&[0.0, 0.0], &[1.0, 2.0], &[0.1, 0.1]).is_none());
        assert!(weighted_line_through_origin(&[1.0], &[2.0], &[0.0]).is_none());
    }

    /// Two points: the line through both, each parameter's variance the formula's (x = ±1,
    /// errors 3 and 4: both (9 + 16)/4); equal errors: the ordinary fit; a point with a 1000×
    /// larger error hardly moves a line the others fix.
    #[test]
    fn the_weighted_line_follows_its_formulas() {
        let f = weighted_line(&[-1.0, 1.0], &[1.0, 5.0], &[3.0, 4.0]).unwrap();
        assert!(
            (f.slope - 2.0).abs() < 1e-12 && (f.intercept - 3.0).abs() < 1e-12,
            "{f:?}"
        );
        assert!((f.slope_se - 2.5).abs() < 1e-12, "{f:?}");
        assert!((f.intercept_se - 2.5).abs() < 1e-12, "{f:?}");
        assert!((f.r2 - 1.0).abs() < 1e-12);
        let x = [0.0, 1.0, 2.0, 4.0];
        let y = [1.0, 2.5, 2.9, 5.2];
        let f = weighted_line(&x, &y, &[0.5; 4]).unwrap();
        let (a, b, r2) = crate::measure::status::fit_line(&x, &y).unwrap();
        assert!((f.intercept - a).abs() < 1e-12 && (f.slope - b).abs() < 1e-12);
        assert!((f.r2 - r2).abs() < 1e-12);
        // the ordinary fit's slope error for equal errors σ: σ/√Σ(x − x̄)²
        let sxx: f64 = x.iter().map(|v| (v - 1.75f64).powi(2)).sum();
        assert!((f.slope_se - 0.5 / sxx.sqrt()).abs() < 1e-12);
        let f = weighted_line(
            &[0.0, 1.0, 2.0, 3.0],
            &[2.0, 5.0, 8.0, 111.0],
            &[1.0, 1.0, 1.0, 1000.0],
        )
        .unwrap();
        assert!(
            (f.slope - 3.0).abs() < 1e-3 && (f.intercept - 2.0).abs() < 1e-3,
            "{f:?}"
        );
        assert_eq!(weighted_line(&[1.0], &[1.0], &[1.0]), None);
        // the reduced χ²: three points (0, 0), (1, 1), (2, 0) with errors 1 fit the line
        // 1/3 + 0·x, residuals −1/3, 2/3, −1/3: χ² = 2/3 over one degree of freedom; twice
        // the errors, a quarter of it; two points have none
        let f = weighted_line(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], &[1.0; 3]).unwrap();
        assert!((f.chi2_nu - 2.0 / 3.0).abs() < 1e-12, "{f:?}");
        let f = weighted_line(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], &[2.0; 3]).unwrap();
        assert!((f.chi2_nu - 1.0 / 6.0).abs() < 1e-12, "{f:?}");
        assert!(
            weighted_line(&[-1.0, 1.0], &[1.0, 5.0], &[3.0, 4.0])
                .unwrap()
                .chi2_nu
                .is_nan()
        );
        assert_eq!(weighted_line(&[1.0, 2.0], &[1.0, 2.0], &[1.0, 0.0]), None);
        assert_eq!(
            weighted_line(&[1.0, 2.0], &[1.0, 2.0], &[1.0, f64::NAN]),
            None
        );
        assert_eq!(weighted_line(&[1.0, 1.0], &[1.0, 2.0], &[1.0, 1.0]), None);
    }

    #[test]
    fn mean_and_variance_follow_their_formulas() {
        assert_eq!(mean_and_variance(std::iter::empty()), None);
        assert_eq!(mean_and_variance([3.0].into_iter()), Some((3.0, 0.0)));
        // 2, 4, 9: mean 5, squares 9 + 1 + 16 = 26 over 2
        assert_eq!(
            mean_and_variance([2.0, 4.0, 9.0].into_iter()),
            Some((5.0, 13.0))
        );
    }

    #[test]
    fn box_muller_draws_have_unit_variance() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let draws: Vec<f64> = (0..40_000).map(|_| standard_normal(&mut rng)).collect();
        let (m, v) = mean_and_variance(draws.iter().copied()).unwrap();
        assert!(m.abs() < 0.02 && (v - 1.0).abs() < 0.03, "{m} {v}");
    }
}
