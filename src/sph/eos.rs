//! Tait equation of state (thesis eq. 3.19): P = B((ρ/ρ₀)^γ − 1), B = c²ρ₀/γ.
//! The weakly compressible closure: c is an artificial speed of sound, chosen so that
//! |ρ/ρ₀ − 1| stays around 1 % (Mach number below 0.1).

/// Tait EOS parameters.
#[derive(Clone, Copy, Debug)]
pub struct Tait {
    /// reference density ρ₀ (kg/m³)
    pub rho0: f64,
    /// exponent γ (7 for water)
    pub gamma: i32,
    /// speed of sound c (m/s)
    pub c: f64,
    /// B = c²ρ₀/γ (Pa)
    pub b: f64,
}

impl Tait {
    /// `c` in m/s, `rho0` in kg/m³.
    pub fn new(c: f64, rho0: f64, gamma: i32) -> Self {
        Self {
            rho0,
            gamma,
            c,
            b: c * c * rho0 / gamma as f64,
        }
    }

    /// Pressure (Pa) at density `rho` (kg/m³).
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.b * ((rho / self.rho0).powi(self.gamma) - 1.0)
    }

    /// The internal energy per unit mass (J/kg) at density `rho` relative to ρ₀:
    /// e(ρ) = ∫_ρ₀^ρ P/ρ′² dρ′ = B [ρ^(γ−1)/((γ−1) ρ₀^γ) + 1/ρ] − B γ/((γ−1) ρ₀), whose
    /// derivative P/ρ² makes the summation density's pressure force its gradient. Zero at ρ₀
    /// and positive on either side.
    pub fn internal_energy(&self, rho: f64) -> f64 {
        let g = self.gamma as f64;
        let prim =
            |r: f64| (r / self.rho0).powi(self.gamma - 1) / ((g - 1.0) * self.rho0) + 1.0 / r;
        self.b * (prim(rho) - prim(self.rho0))
    }

    /// The density (kg/m³) at pressure `p` (Pa): the inverse, ρ₀ (1 + P/B)^(1/γ), for
    /// P > −B.
    pub fn density(&self, p: f64) -> f64 {
        self.rho0 * (1.0 + p / self.b).max(1e-12).powf(1.0 / self.gamma as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tait_values() {
        let eos = Tait::new(8.0, 1000.0, 7);
        assert!((eos.b - 64.0 * 1000.0 / 7.0).abs() < 1e-9);
        assert_eq!(eos.pressure(1000.0), 0.0);
        let p = eos.pressure(1010.0);
        assert!((p - eos.b * (1.01f64.powi(7) - 1.0)).abs() < 1e-9);
        // linearised: dP/dρ = c² at ρ₀
        let d = (eos.pressure(1000.0 + 1e-4) - eos.pressure(1000.0 - 1e-4)) / 2e-4;
        assert!((d - 64.0).abs() < 1e-5);
        assert!(eos.pressure(990.0) < 0.0);
    }

    #[test]
    fn the_internal_energy_is_the_integral_of_p_over_rho_squared() {
        let t = Tait::new(12.0, 1000.0, 7);
        assert_eq!(t.internal_energy(1000.0), 0.0);
        for rho in [700.0, 990.0, 1013.0, 1100.0] {
            let e = 1e-3;
            let d = (t.internal_energy(rho + e) - t.internal_energy(rho - e)) / (2.0 * e);
            let want = t.pressure(rho) / (rho * rho);
            assert!(
                (d - want).abs() < 1e-6 * want.abs().max(1e-3),
                "{rho}: {d} vs {want}"
            );
            assert!(t.internal_energy(rho) > 0.0);
        }
        // the trapezoid rule over 10 000 steps from ρ₀ to 1.02ρ₀
        let n = 10_000;
        let (a, b) = (1000.0, 1020.0);
        let dr = (b - a) / n as f64;
        let trap: f64 = (0..n)
            .map(|i| {
                let (r0, r1) = (a + i as f64 * dr, a + (i + 1) as f64 * dr);
                0.5 * dr * (t.pressure(r0) / (r0 * r0) + t.pressure(r1) / (r1 * r1))
            })
            .sum();
        assert!((trap - t.internal_energy(b)).abs() < 1e-6 * trap);
    }

    #[test]
    fn density_inverts_the_pressure() {
        let t = Tait::new(12.0, 1000.0, 7);
        for rho in [950.0, 1000.0, 1013.7] {
            assert!((t.density(t.pressure(rho)) - rho).abs() < 1e-9);
        }
    }
}
