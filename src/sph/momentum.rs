//! The momentum equation's pair term (thesis eq. 3.22): for a pair at distance r the
//! acceleration of i is gᵢⱼ (rᵢ − rⱼ), with the pair scalar
//!
//! gᵢⱼ = −[mⱼ (Pᵢ/ρᵢ² + Pⱼ/ρⱼ² + Πᵢⱼ) W′(r) · push + sᵢⱼ f(r/h)] / r,
//!
//! pressure and viscosity through the kernel's slope W′ (∇ᵢWᵢⱼ = W′(r) (rᵢ − rⱼ)/r) and the
//! pairwise force of eq. 3.21 (f > 0 pulls i towards j). The fluid–fluid pass and the
//! fluid–wall pass both call [`pair_scalar`]: the fluid pair with `push` = 1 and s_ff, a wall
//! pair with the wall's push factor and s_fw or s_fn ([`super::sim::fw_strength`]).

/// The pair scalar gᵢⱼ of eq. 3.22: `m` the partner's mass, `coef` = Pᵢ/ρᵢ² + Pⱼ/ρⱼ² + Πᵢⱼ,
/// `dw_dr` = W′(r), `push` the factor on the pressure–viscosity part (1 between fluid
/// particles), `pair` = sᵢⱼ f(r/h) (0 without the pairwise force), `r` > 0.
#[inline(always)]
pub fn pair_scalar(m: f64, coef: f64, dw_dr: f64, push: f64, pair: f64, r: f64) -> f64 {
    (-m * coef * dw_dr * push - pair) / r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::Quintic;
    use crate::sph::vector::{axpy, sub};

    #[test]
    fn pressure_repels_cohesion_attracts_and_the_pair_conserves_momentum() {
        let k = Quintic::<3>::new(1.0);
        let (r, dw) = (0.5, k.dw_dr(0.5));
        assert!(dw < 0.0);
        // positive pressure: g > 0, i pushed away from j
        assert!(pair_scalar(1.0, 2.0, dw, 1.0, 0.0, r) > 0.0);
        // attraction only (no pressure): g < 0, i pulled towards j
        assert!(pair_scalar(1.0, 0.0, dw, 1.0, 0.3, r) < 0.0);
        // the formula, and push scaling only the pressure–viscosity part
        let g = pair_scalar(2.0, 3.0, dw, 0.5, 0.7, r);
        assert_eq!(g, (-2.0 * 3.0 * dw * 0.5 - 0.7) / r);
        // equal masses, symmetric coef and pair: gᵢⱼ = gⱼᵢ, so mᵢaᵢ + mⱼaⱼ = 0
        let (pi, pj) = ([0.1, 0.2, 0.3], [0.4, 0.1, 0.0]);
        let rij = sub(&pi, &pj);
        let r = rij.iter().map(|x| x * x).sum::<f64>().sqrt();
        let g = pair_scalar(1.0, 1.5, k.dw_dr(r), 1.0, 0.2, r);
        let (mut ai, mut aj) = ([0.0; 3], [0.0; 3]);
        axpy(&mut ai, g, &rij);
        axpy(&mut aj, g, &sub(&pj, &pi));
        for d in 0..3 {
            assert_eq!(ai[d] + aj[d], 0.0);
        }
    }
}
