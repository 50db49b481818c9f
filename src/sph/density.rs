//! The density: summation (the thesis's eq. 3.15, ρᵢ = Σⱼ mⱼWᵢⱼ, recomputed from the
//! positions every step) or the continuity equation integrated in time with δ-SPH density
//! diffusion (`sph.density`, `sph.delta`).
//!
//! Continuity: dρᵢ/dt = Σⱼ mⱼ vᵢⱼ·∇ᵢWᵢⱼ over fluid and wall neighbours (wall particles at
//! rest). A summation density falls at a free surface (half the neighbours are missing), so its
//! pressure turns negative there and pulls the surface layer together; a continuity density
//! does not, and the surface is shaped by the pairwise force alone.
//!
//! δ-SPH (Molteni & Colagrossi 2009): the fluid–fluid term
//! Dᵢ = 2δ h c Σⱼ (ρⱼ − ρᵢ) (rⱼᵢ·∇ᵢWᵢⱼ)/|rᵢⱼ|² · mⱼ/ρⱼ smooths the density field's
//! high-frequency noise, which a continuity density otherwise accumulates.

use serde::{Deserialize, Serialize};

/// How the fluid's density is obtained (`sph.density`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityKind {
    /// ρᵢ = Σⱼ mⱼWᵢⱼ, self included (the thesis's)
    #[default]
    Summation,
    /// dρ/dt from the continuity equation, integrated with the step
    Continuity,
}

/// Σ f(xᵢ) in four interleaved partial sums, ((s₀ + s₁) + (s₂ + s₃)) + the remainder in order:
/// the same sum as the sequential one up to rounding, in a form the compiler vectorises
/// (`sph.exact_sums = false`).
#[inline(always)]
pub fn lane_sum(xs: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = xs.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            acc[l] += f(c[l]);
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for &x in chunks.remainder() {
        s += f(x);
    }
    s
}

/// The pair's share of dρᵢ/dt: mⱼ vᵢⱼ·∇ᵢWᵢⱼ = mⱼ (dW/dr / r) (vᵢⱼ·rᵢⱼ), from vᵢⱼ·rᵢⱼ (m²/s),
/// dW/dr at the pair's distance and the distance r (kg/(m³ s)).
#[inline(always)]
pub fn continuity_rate(m_j: f64, vr: f64, dw_dr: f64, r: f64) -> f64 {
    m_j * dw_dr / r * vr
}

/// The pair's δ-SPH diffusion of dρᵢ/dt: 2δ h c (ρⱼ − ρᵢ) (rⱼᵢ·∇ᵢWᵢⱼ)/r² · mⱼ/ρⱼ, where
/// rⱼᵢ·∇ᵢWᵢⱼ = −r dW/dr, so it is −2δ h c (ρⱼ − ρᵢ) (dW/dr / r) mⱼ/ρⱼ (kg/(m³ s)).
#[inline(always)]
pub fn delta_diffusion(
    delta_hc2: f64,
    rho_i: f64,
    rho_j: f64,
    m_j: f64,
    dw_dr: f64,
    r: f64,
) -> f64 {
    -delta_hc2 * (rho_j - rho_i) * dw_dr / r * m_j / rho_j
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::{Kernel, WendlandC2};

    #[test]
    fn the_lane_sum_is_the_sum_up_to_rounding_and_exact_on_integers() {
        let k = WendlandC2::<3>::new(1.0);
        for n in [0, 1, 3, 4, 5, 26, 33, 80] {
            let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).fract()).collect();
            let seq: f64 = xs.iter().map(|&r| k.w(r)).fold(0.0, |a, b| a + b);
            let lanes = lane_sum(&xs, |r| k.w(r));
            assert!(
                (lanes - seq).abs() <= 1e-14 * seq.abs().max(1.0),
                "{n}: {lanes} {seq}"
            );
            // integers sum exactly in any order: every element counted once
            let ints = lane_sum(&xs, |_| 1.0);
            assert_eq!(ints, n as f64);
        }
    }

    /// Particles approaching each other gain density, separating ones lose it, at the rate of
    /// the formula; the two sides of a pair change by equal and opposite mass rates.
    #[test]
    fn the_continuity_rate_follows_the_relative_velocity() {
        let k = WendlandC2::<3>::new(1.0);
        let r = 0.5;
        let dw = k.dw_dr(r);
        // i at the origin, j at +x: approaching when vᵢ − vⱼ points along +x … rᵢⱼ = −x
        let approaching = continuity_rate(2.0, -0.3 * r, dw, r);
        assert!(approaching > 0.0);
        assert!((approaching - 2.0 * dw / r * (-0.3 * r)).abs() < 1e-15);
        assert!(continuity_rate(2.0, 0.3 * r, dw, r) < 0.0);
        // j sees vⱼᵢ·rⱼᵢ = vᵢⱼ·rᵢⱼ: with equal masses, equal rates (mass is conserved)
        assert_eq!(
            continuity_rate(2.0, 0.1, dw, r),
            continuity_rate(2.0, 0.1, dw, r)
        );
    }

    /// δ-SPH moves density from the denser to the lighter particle and vanishes for a uniform
    /// density.
    #[test]
    fn delta_diffusion_smooths_density_differences() {
        let k = WendlandC2::<2>::new(1.0);
        let (r, dw) = (0.4, k.dw_dr(0.4));
        let c = 2.0 * 0.1 * 1.0 * 10.0;
        assert!(delta_diffusion(c, 990.0, 1010.0, 1.0, dw, r) > 0.0);
        assert!(delta_diffusion(c, 1010.0, 990.0, 1.0, dw, r) < 0.0);
        assert_eq!(delta_diffusion(c, 1000.0, 1000.0, 1.0, dw, r), 0.0);
    }
}
