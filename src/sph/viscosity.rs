//! Monaghan artificial viscosity (thesis eq. 3.20):
//! Πᵢⱼ = (−α_Π c φᵢⱼ + β_Π φᵢⱼ²)/ρ̄ᵢⱼ when vᵢⱼ·rᵢⱼ < 0 (approaching), else 0,
//! with φᵢⱼ = h vᵢⱼ·rᵢⱼ/(|rᵢⱼ|² + 0.01h²) and ρ̄ᵢⱼ = (ρᵢ + ρⱼ)/2. Units m⁵/(kg s²), so that
//! mⱼΠᵢⱼ∇ᵢWᵢⱼ is an acceleration.

/// Artificial-viscosity coefficients.
#[derive(Clone, Copy, Debug)]
pub struct Monaghan {
    pub alpha: f64,
    pub beta: f64,
    /// speed of sound c (m/s)
    pub c: f64,
    /// support radius h (m)
    pub h: f64,
}

impl Monaghan {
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
        if vr < 0.0 { pi } else { 0.0 }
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
        let v = Monaghan {
            alpha: 1.0,
            beta: 1.0,
            c: 8.0,
            h: 4e-4,
        };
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
}
