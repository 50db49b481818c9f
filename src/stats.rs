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

/// A standard normal draw by the Box–Muller transform (for synthetic noise in tests).
#[cfg(test)]
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let (u1, u2): (f64, f64) = (rng.random(), rng.random());
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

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
