//! A Kriging surrogate search for an expensive, noisy objective: efficient global optimisation
//! (Jones, Schonlau & Welch 1998, "Efficient global optimization of expensive black-box
//! functions") with a noise term, as an argmin [`Solver`].
//!
//! Why: one 3D evaluation of five masses costs about 100 s, and two neighbouring parameter sets
//! differ by the chaotic scatter of the angles (a jitter seed or a last-bit change moves an angle
//! by 5–15°). Nelder–Mead compares single values and follows that noise; the surrogate fits a
//! smooth trend through every evaluation so far and treats the rest as noise.
//!
//! Each step:
//! 1. model y = ln(1 + J) over the unit cube as a Gaussian process: constant mean μ, Matérn 5/2
//!    correlation of one length scale ℓ, and a nugget λ (the noise variance relative to the
//!    process variance σ²); μ and σ² are the generalised-least-squares estimates, ℓ and λ
//!    maximise the concentrated likelihood −n/2·ln σ² − ½·ln|R| on a grid;
//! 2. take as the incumbent the lowest model mean at an evaluated point (not the lowest observed
//!    value, which noise biases low);
//! 3. evaluate where the expected improvement of the noise-free trend over the incumbent,
//!    (f* − m)Φ(z) + sφ(z) with z = (f* − m)/s, is largest, among seeded random points of the
//!    cube and perturbations of the best evaluated points, at least [`MIN_SPACING`] from every
//!    evaluated point (the simulator is deterministic: a repeated point would repeat its value).
//!
//! The first evaluations are a given design (the calibration passes Nelder–Mead's start simplex).

use argmin::core::{CostFunction, Error, IterState, KV, Problem, Solver};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

/// Candidates closer than this (unit-cube distance) to an evaluated point are not proposed.
pub const MIN_SPACING: f64 = 0.02;

/// Random candidates of the whole cube per step.
const GLOBAL_CANDIDATES: usize = 2000;
/// Perturbations per step around each of the best evaluated points, per radius.
const LOCAL_CANDIDATES: usize = 200;
const LOCAL_RADII: [f64; 3] = [0.03, 0.08, 0.2];
const LOCAL_CENTRES: usize = 3;

/// The surrogate's log transform of the objective, y = ln(1 + J): the penalties of a blown-up
/// run (J ≈ 100) would otherwise dominate the fit of the region that matters (J ≈ 10–30).
fn transform(j: f64) -> f64 {
    (1.0 + j.max(0.0)).ln()
}

/// Matérn 5/2 correlation at distance r for length scale ℓ.
pub fn matern52(r: f64, ell: f64) -> f64 {
    let a = 5f64.sqrt() * r / ell;
    (1.0 + a + a * a / 3.0) * (-a).exp()
}

/// Euclidean distance in the unit cube.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A fitted Gaussian-process model of y over the unit cube.
pub struct Model {
    xs: Vec<Vec<f64>>,
    /// length scale and nugget chosen by the likelihood
    pub ell: f64,
    pub nugget: f64,
    pub mu: f64,
    pub sigma2: f64,
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// R⁻¹(y − μ1)
    alpha: DVector<f64>,
    /// R⁻¹1 and 1ᵀR⁻¹1
    rinv_one: DVector<f64>,
    one_rinv_one: f64,
}

impl Model {
    /// Fit to points `xs` (unit cube) with values `ys`; the grid of ℓ and λ is fixed, so the fit
    /// is deterministic. Needs at least two points.
    pub fn fit(xs: &[Vec<f64>], ys: &[f64]) -> Option<Model> {
        let n = xs.len();
        if n < 2 || ys.len() != n {
            return None;
        }
        let y = DVector::from_column_slice(ys);
        let one = DVector::from_element(n, 1.0);
        let mut best: Option<(f64, Model)> = None;
        for ell in [0.1, 0.14, 0.2, 0.28, 0.4, 0.56, 0.8, 1.1, 1.6, 2.2] {
            for nugget in [1e-6, 1e-3, 0.01, 0.03, 0.1, 0.3, 1.0] {
                let r = DMatrix::from_fn(n, n, |i, j| {
                    matern52(distance(&xs[i], &xs[j]), ell) + if i == j { nugget } else { 0.0 }
                });
                let Some(chol) = r.cholesky() else {
                    continue;
                };
                let rinv_one = chol.solve(&one);
                let one_rinv_one = one.dot(&rinv_one);
                let mu = rinv_one.dot(&y) / one_rinv_one;
                let resid = &y - DVector::from_element(n, mu);
                let alpha = chol.solve(&resid);
                let sigma2 = (resid.dot(&alpha) / n as f64).max(1e-12);
                let log_det: f64 = chol.l().diagonal().iter().map(|d| 2.0 * d.ln()).sum();
                let ll = -0.5 * n as f64 * sigma2.ln() - 0.5 * log_det;
                if best.as_ref().is_none_or(|(b, _)| ll > *b) {
                    best = Some((
                        ll,
                        Model {
                            xs: xs.to_vec(),
                            ell,
                            nugget,
                            mu,
                            sigma2,
                            chol,
                            alpha,
                            rinv_one,
                            one_rinv_one,
                        },
                    ));
                }
            }
        }
        best.map(|(_, m)| m)
    }

    /// Mean and standard deviation of the noise-free trend at `x`.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let r = DVector::from_iterator(
            self.xs.len(),
            self.xs.iter().map(|xi| matern52(distance(x, xi), self.ell)),
        );
        let mean = self.mu + r.dot(&self.alpha);
        let rinv_r = self.chol.solve(&r);
        let u = 1.0 - self.rinv_one.dot(&r);
        let var = self.sigma2 * (1.0 - r.dot(&rinv_r) + u * u / self.one_rinv_one);
        (mean, var.max(0.0).sqrt())
    }
}

/// Expected improvement of a normal prediction (mean m, sd s) below the incumbent f*.
pub fn expected_improvement(m: f64, s: f64, f_star: f64) -> f64 {
    if s <= 1e-12 {
        return (f_star - m).max(0.0);
    }
    let z = (f_star - m) / s;
    let n = Normal::standard();
    (f_star - m) * n.cdf(z) + s * n.pdf(z)
}

/// The solver: evaluates `design` first, then one expected-improvement point per iteration.
pub struct Kriging {
    design: Vec<Vec<f64>>,
    rng: StdRng,
    xs: Vec<Vec<f64>>,
    ys: Vec<f64>,
}

impl Kriging {
    pub fn new(design: Vec<Vec<f64>>, seed: u64) -> Self {
        Kriging {
            design,
            rng: StdRng::seed_from_u64(seed),
            xs: Vec::new(),
            ys: Vec::new(),
        }
    }

    /// The next point to evaluate: the candidate of largest expected improvement.
    pub fn propose(&mut self) -> Vec<f64> {
        let k = self.xs[0].len();
        let model = Model::fit(&self.xs, &self.ys);
        let mut order: Vec<usize> = (0..self.xs.len()).collect();
        let means: Vec<f64> = match &model {
            Some(m) => self.xs.iter().map(|x| m.predict(x).0).collect(),
            None => self.ys.clone(),
        };
        order.sort_by(|&a, &b| means[a].total_cmp(&means[b]));
        let f_star = means[order[0]];
        let mut candidates: Vec<Vec<f64>> = (0..GLOBAL_CANDIDATES)
            .map(|_| (0..k).map(|_| self.rng.random::<f64>()).collect())
            .collect();
        for &c in order.iter().take(LOCAL_CENTRES) {
            for radius in LOCAL_RADII {
                for _ in 0..LOCAL_CANDIDATES {
                    let x = self.xs[c]
                        .iter()
                        .map(|v| {
                            (v + radius * (2.0 * self.rng.random::<f64>() - 1.0)).clamp(0.0, 1.0)
                        })
                        .collect();
                    candidates.push(x);
                }
            }
        }
        let spaced = |x: &Vec<f64>| self.xs.iter().all(|e| distance(x, e) >= MIN_SPACING);
        let score = |x: &Vec<f64>| match &model {
            Some(m) => {
                let (mean, sd) = m.predict(x);
                expected_improvement(mean, sd, f_star)
            }
            // one point: the farthest from it
            None => distance(x, &self.xs[0]),
        };
        candidates
            .into_iter()
            .filter(spaced)
            .map(|x| (score(&x), x))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, x)| x)
            .unwrap_or_else(|| vec![0.5; k])
    }
}

type State = IterState<Vec<f64>, (), (), (), (), f64>;

impl<O> Solver<O, State> for Kriging
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
{
    fn name(&self) -> &str {
        "Kriging expected improvement"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: State,
    ) -> Result<(State, Option<KV>), Error> {
        let mut best: Option<(f64, Vec<f64>)> = None;
        for x in std::mem::take(&mut self.design) {
            let c = problem.cost(&x)?;
            if best.as_ref().is_none_or(|(b, _)| c < *b) {
                best = Some((c, x.clone()));
            }
            self.xs.push(x);
            self.ys.push(transform(c));
        }
        let (c, x) = best.ok_or_else(|| Error::msg("the initial design is empty"))?;
        Ok((state.param(x).cost(c), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: State,
    ) -> Result<(State, Option<KV>), Error> {
        let x = self.propose();
        let c = problem.cost(&x)?;
        self.xs.push(x.clone());
        self.ys.push(transform(c));
        Ok((state.param(x).cost(c), None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matern_is_one_at_zero_and_decays() {
        assert_eq!(matern52(0.0, 0.3), 1.0);
        // √5·r/ℓ = 1: (1 + 1 + 1/3)·e⁻¹
        let r = 0.3 / 5f64.sqrt();
        assert!((matern52(r, 0.3) - (7.0 / 3.0) * (-1f64).exp()).abs() < 1e-15);
        assert!(matern52(1.0, 0.3) < matern52(0.5, 0.3));
    }

    #[test]
    fn expected_improvement_matches_its_formula() {
        // at m = f*: s·φ(0) = s/√(2π)
        let s = 0.7;
        let ei = expected_improvement(1.0, s, 1.0);
        assert!((ei - s / (2.0 * std::f64::consts::PI).sqrt()).abs() < 1e-12);
        // far below the incumbent it is the plain improvement
        assert!((expected_improvement(-9.0, 0.1, 1.0) - 10.0).abs() < 1e-9);
        assert!(expected_improvement(5.0, 0.1, 1.0) < 1e-12);
    }

    #[test]
    fn the_model_interpolates_without_noise_and_smooths_with_it() {
        // a smooth function sampled on a grid: nearly interpolated, small sd at the samples
        let xs: Vec<Vec<f64>> = (0..12)
            .map(|i| vec![i as f64 / 11.0, ((i * 7) % 12) as f64 / 11.0])
            .collect();
        let f = |x: &[f64]| (x[0] - 0.3).powi(2) + 0.5 * (x[1] - 0.6).powi(2);
        let ys: Vec<f64> = xs.iter().map(|x| f(x)).collect();
        let m = Model::fit(&xs, &ys).unwrap();
        for (x, y) in xs.iter().zip(&ys) {
            assert!((m.predict(x).0 - y).abs() < 0.01, "{x:?}");
        }
        let (mean, sd) = m.predict(&[0.3, 0.6]);
        assert!((mean - 0.0).abs() < 0.05 && sd < 0.1, "{mean} ± {sd}");
        // ±0.3 alternating along a line of close points, on a constant: the likelihood picks a
        // large nugget and the mean stays near the constant instead of following every sample
        let line: Vec<Vec<f64>> = (0..12).map(|i| vec![i as f64 / 11.0]).collect();
        let noisy: Vec<f64> = (0..12)
            .map(|i| 1.0 + if i % 2 == 0 { 0.3 } else { -0.3 })
            .collect();
        let m = Model::fit(&line, &noisy).unwrap();
        assert!(m.nugget >= 0.1, "nugget {}", m.nugget);
        for x in &line {
            assert!(
                (m.predict(x).0 - 1.0).abs() < 0.2,
                "{x:?}: {}",
                m.predict(x).0
            );
        }
    }
}
