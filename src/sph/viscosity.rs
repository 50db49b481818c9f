//! The viscous pair term Πᵢⱼ, in the momentum equation as −Σⱼ mⱼΠᵢⱼ∇ᵢWᵢⱼ (`sph.viscosity`):
//!
//! - **artificial** (Monaghan, thesis eq. 3.20):
//!   Πᵢⱼ = (−α_Π c φᵢⱼ + β_Π φᵢⱼ²)/ρ̄ᵢⱼ when vᵢⱼ·rᵢⱼ < 0 (approaching), else 0,
//!   with φᵢⱼ = h vᵢⱼ·rᵢⱼ/(|rᵢⱼ|² + 0.01h²) and ρ̄ᵢⱼ = (ρᵢ + ρⱼ)/2;
//! - **laminar** (the Monaghan–Cleary form of a physical viscosity ν):
//!   Πᵢⱼ = −2(D + 2) ν vᵢⱼ·rᵢⱼ/((|rᵢⱼ|² + 0.01h²) ρ̄ᵢⱼ) on every pair, the SPH estimate of
//!   ν(∇²v + 2∇(∇·v)): the artificial term with α_Π c h = 2(D + 2)ν and β_Π = 0, acting on
//!   separating pairs too.
//!
//! Units m⁵/(kg s²), so that mⱼΠᵢⱼ∇ᵢWᵢⱼ is an acceleration.

use serde::{Deserialize, Serialize};

/// Which viscous term (`sph.viscosity`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityKind {
    /// Monaghan's α_Π, β_Π on approaching pairs (the thesis's)
    #[default]
    Artificial,
    /// a kinematic viscosity ν on every pair
    Laminar,
}

/// The viscous term's coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Monaghan {
    pub alpha: f64,
    pub beta: f64,
    /// speed of sound c (m/s)
    pub c: f64,
    /// support radius h (m)
    pub h: f64,
    /// act on separating pairs too (the laminar form)
    pub all_pairs: bool,
}

impl Monaghan {
    /// The artificial viscosity of the thesis.
    pub fn artificial(alpha: f64, beta: f64, c: f64, h: f64) -> Self {
        Self {
            alpha,
            beta,
            c,
            h,
            all_pairs: false,
        }
    }

    /// The laminar viscosity of kinematic viscosity `nu` (m²/s) in `dim` dimensions: α_Π
    /// such that α_Π c h = 2(D + 2)ν, on every pair.
    pub fn laminar(nu: f64, dim: usize, c: f64, h: f64) -> Self {
        Self {
            alpha: 2.0 * (dim as f64 + 2.0) * nu / (c * h),
            beta: 0.0,
            c,
            h,
            all_pairs: true,
        }
    }

    /// Πᵢⱼ from vᵢⱼ·rᵢⱼ (m²/s), |rᵢⱼ|² (m²) and the two densities (kg/m³).
    #[inline(always)]
    pub fn pi(&self, vr: f64, r2: f64, rho_i: f64, rho_j: f64) -> f64 {
        self.pi_of_sum(vr, r2, rho_i + rho_j)
    }

    /// Πᵢⱼ from vᵢⱼ·rᵢⱼ, |rᵢⱼ|² and ρᵢ + ρⱼ.
    #[inline(always)]
    pub fn pi_of_sum(&self, vr: f64, r2: f64, rho_sum: f64) -> f64 {
        // evaluated for every pair and then selected: about half the pairs approach, so a
        // branch on the sign would be mispredicted half the time
        let phi = self.h * vr / (r2 + 0.01 * self.h * self.h);
        let pi = (-self.alpha * self.c * phi + self.beta * phi * phi) / (0.5 * rho_sum);
        if vr < 0.0 || self.all_pairs { pi } else { 0.0 }
    }

    /// Whether the term contributes at all (both coefficients zero: drop it from the plan).
    pub fn is_active(&self) -> bool {
        self.alpha != 0.0 || self.beta != 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_for_separating_pairs_and_positive_for_approaching() {
        let v = Monaghan::artificial(1.0, 1.0, 8.0, 4e-4);
        assert_eq!(v.pi(1e-6, 4e-8, 1000.0, 1000.0), 0.0);
        assert_eq!(v.pi(0.0, 4e-8, 1000.0, 1000.0), 0.0);
        let vr = -1e-5;
        let r2 = 4e-8;
        let phi = 4e-4 * vr / (r2 + 0.01 * 1.6e-7);
        let expected = (-8.0 * phi + phi * phi) / 1000.0;
        let got = v.pi(vr, r2, 1000.0, 1000.0);
        assert!((got - expected).abs() < 1e-15 * expected.abs().max(1.0));
        assert!(got > 0.0);
        // symmetric in the pair
        assert_eq!(v.pi(vr, r2, 990.0, 1010.0), v.pi(vr, r2, 1010.0, 990.0));
        // finite when the particles coincide
        assert!(v.pi(-1e-3, 0.0, 1000.0, 1000.0).is_finite());
    }

    /// The laminar term acts on every pair with α_Π c h = 2(D + 2)ν, and on a lattice it is
    /// the viscous force ν∇²v of a velocity field with ∇·v = 0: v = (z², 0, 0) in 3D gives
    /// ν∇²vₓ = 2ν at an interior particle, less the damping of the 0.01h² guard, a factor of
    /// q alone (so it stays at any resolution): 1.913 of 2 with 6 spacings per support
    /// (Wendland C2), 1.806 with 3. A factor D + 2 instead of 2(D + 2) would read half.
    #[test]
    fn the_laminar_viscosity_is_nu_times_the_laplacian() {
        let v = Monaghan::laminar(1e-6, 3, 10.0, 1e-3);
        assert!((v.alpha * v.c * v.h - 10.0 * 1e-6).abs() < 1e-18);
        assert!(
            v.pi(1e-6, 4e-8, 1000.0, 1000.0) < 0.0,
            "separating pairs are damped too"
        );
        use crate::sph::kernel::{Kernel, WendlandC2};
        let dx = 1.0e-4;
        let h = 6.0 * dx;
        let k = WendlandC2::<3>::new(h);
        let visc = Monaghan::laminar(1e-6, 3, 10.0, h);
        let (rho, m) = (1000.0, 1000.0 * dx * dx * dx);
        let vel = |p: [f64; 3]| [p[2] * p[2] * 1e6, 0.0, 0.0];
        let pi = [0.0; 3];
        let mut a = [0.0; 3];
        let n = 7i32;
        for i in -n..=n {
            for j in -n..=n {
                for l in -n..=n {
                    let pj = [i as f64 * dx, j as f64 * dx, l as f64 * dx];
                    let rij = [pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]];
                    let r = (rij[0] * rij[0] + rij[1] * rij[1] + rij[2] * rij[2]).sqrt();
                    if r == 0.0 || r >= h {
                        continue;
                    }
                    let (vi, vj) = (vel(pi), vel(pj));
                    let vij = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
                    let vr = vij[0] * rij[0] + vij[1] * rij[1] + vij[2] * rij[2];
                    let g = -m * visc.pi(vr, r * r, rho, rho) * k.dw_dr(r) / r;
                    for d in 0..3 {
                        a[d] += g * rij[d];
                    }
                }
            }
        }
        // ν∇²vₓ = 1e-6 × 2 × 1e6 = 2 m/s², 4.4 % less with the guard
        assert!((a[0] - 1.913).abs() < 0.005, "{a:?}");
        assert!(a[1].abs() < 1e-9 && a[2].abs() < 1e-9, "{a:?}");
    }
}
