//! A pairwise thermostat (`sph.thermostat_v`, `sph.thermostat_rate`): the dissipative and random
//! pair forces of dissipative particle dynamics (Español & Warren 1995), added to every
//! fluid–fluid pair of the momentum equation. Along eᵢⱼ = rᵢⱼ/r, per unit mass,
//!
//! aᵢ += [−Γ w(r)² (eᵢⱼ·vᵢⱼ) + √(2Γ) v_T w(r) ξᵢⱼ/√Δt] eᵢⱼ,   w(r) = 1 − r/h,
//!
//! with ξᵢⱼ = ξⱼᵢ of zero mean and unit variance, new each step. The weights satisfy the
//! fluctuation–dissipation relation (random weight squared = dissipative weight, amplitude² =
//! 2Γ·kT/m with kT/m = v_T²), so the particles' velocities about the local flow relax to a
//! Maxwell distribution of variance v_T² per component. The pair is central and symmetric:
//! momentum and angular momentum are conserved, a uniform translation or rotation is not damped.
//!
//! Why: finding 20 (docs/physics.md) finds the cold pairwise-force drop a metastable glass that
//! holds a shape of its own, and the hot drop (its start's agitation left undamped) a liquid
//! that rings at its tension. The thermostat holds the particles at a chosen agitation v_T, so
//! that the transition between the two can be measured and the noise it costs weighed.
//!
//! ξᵢⱼ is a hash of (seed, step, i, j) with i < j: the same for both particles of the pair,
//! independent of thread count and evaluation order.

/// The thermostat's coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thermostat {
    /// Γ (1/s): the dissipative rate of one pair at r = 0
    pub rate: f64,
    /// v_T (m/s): the target velocity spread per component, √(kT/m)
    pub v_t: f64,
    /// the stream of the pair noise (the scene's seed)
    pub seed: u64,
}

impl Thermostat {
    /// The pair's part of gᵢⱼ (the scalar that multiplies rᵢⱼ in the acceleration of i, see
    /// [`super::momentum`]): `vr` = vᵢⱼ·rᵢⱼ, `r` > 0 the distance, `inv_h` = 1/h, `xi` the pair's
    /// noise, `inv_sqrt_dt` = 1/√Δt. Zero beyond the support.
    #[inline(always)]
    pub fn pair_scalar(&self, vr: f64, r: f64, inv_h: f64, xi: f64, inv_sqrt_dt: f64) -> f64 {
        let w = (1.0 - r * inv_h).max(0.0);
        let dissipative = -self.rate * w * w * vr / r;
        let random = (2.0 * self.rate).sqrt() * self.v_t * w * xi * inv_sqrt_dt;
        (dissipative + random) / r
    }
}

impl Thermostat {
    /// Adds the pair's part to every gᵢⱼ of a chunk's gathered pairs: `g[n]` +=
    /// [`Self::pair_scalar`]`(vr[n], r[n], inv_h, xi[n], inv_sqrt_dt)`, the same operations
    /// in the same order, so the same bits as adding it pair by pair. A loop over contiguous
    /// inputs without branches, which the compiler vectorises.
    #[inline(always)]
    pub fn add_pair_scalars(
        &self,
        g: &mut [f64],
        vr: &[f64],
        r: &[f64],
        xi: &[f64],
        inv_h: f64,
        inv_sqrt_dt: f64,
    ) {
        let n = g.len();
        let (vr, r, xi) = (&vr[..n], &r[..n], &xi[..n]);
        for e in 0..n {
            g[e] += self.pair_scalar(vr[e], r[e], inv_h, xi[e], inv_sqrt_dt);
        }
    }
}

/// The noise ξ of pair (i, j) at `step`: uniform on [−√3, √3] (zero mean, unit variance), a
/// SplitMix64 finaliser of the seed, step and the ordered pair, so ξ(i, j) = ξ(j, i).
#[inline(always)]
pub fn pair_noise(seed: u64, step: u64, i: usize, j: usize) -> f64 {
    let (a, b) = if i < j { (i, j) } else { (j, i) };
    let key = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(step.wrapping_mul(0xD1B5_4A32_D192_ED03))
        .wrapping_add((a as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7))
        .wrapping_add((b as u64).rotate_right(32));
    let u = crate::rng::unit_interval(crate::rng::mix(crate::rng::mix(key)));
    3f64.sqrt() * (2.0 * u - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar against its formula: the dissipative part opposes the pair's approach or
    /// separation, the random part scales with √(2Γ)·v_T·w/√Δt, both vanish at the support.
    #[test]
    fn the_pair_scalar_is_the_dpd_formula() {
        let t = Thermostat {
            rate: 200.0,
            v_t: 0.01,
            seed: 1,
        };
        let (r, h, dt): (f64, f64, f64) = (0.3e-3, 0.6e-3, 1e-5);
        let w: f64 = 0.5;
        let vr = 2e-6; // separating: vᵢⱼ·rᵢⱼ > 0
        let g = t.pair_scalar(vr, r, 1.0 / h, 0.0, 1.0 / dt.sqrt());
        assert_eq!(g, -200.0 * w * w * vr / r / r);
        assert!(g < 0.0, "a separating pair is pulled together");
        let g = t.pair_scalar(0.0, r, 1.0 / h, 1.5, 1.0 / dt.sqrt());
        assert!((g - 400f64.sqrt() * 0.01 * w * 1.5 / dt.sqrt() / r).abs() < 1e-12 * g.abs());
        assert_eq!(t.pair_scalar(vr, h, 1.0 / h, 1.0, 1.0), 0.0);
        assert_eq!(t.pair_scalar(vr, 1.2 * h, 1.0 / h, 1.0, 1.0), 0.0);
    }

    /// The chunk form adds, pair for pair, the scalar's bits.
    #[test]
    fn the_chunk_form_adds_each_pairs_scalar_bit_for_bit() {
        let t = Thermostat {
            rate: 150.0,
            v_t: 0.18,
            seed: 3,
        };
        let (h, dt): (f64, f64) = (0.6e-3, 1e-5);
        let n = 37;
        let r: Vec<f64> = (0..n).map(|k| h * (0.05 + 0.03 * k as f64)).collect();
        let vr: Vec<f64> = (0..n).map(|k| 1e-6 * (k as f64 - 15.3)).collect();
        let xi: Vec<f64> = (0..n).map(|k| pair_noise(3, 5, k, k + 40)).collect();
        let base: Vec<f64> = (0..n).map(|k| 1e3 * (k as f64).sin()).collect();
        let mut g = base.clone();
        t.add_pair_scalars(&mut g, &vr, &r, &xi, 1.0 / h, 1.0 / dt.sqrt());
        for k in 0..n {
            let one = base[k] + t.pair_scalar(vr[k], r[k], 1.0 / h, xi[k], 1.0 / dt.sqrt());
            assert_eq!(g[k].to_bits(), one.to_bits(), "pair {k}");
        }
        // beyond the support (the last pairs reach 1.13 h) only the base is left
        assert_eq!(g[n - 1], base[n - 1]);
    }

    /// The noise is the pair's (symmetric), new with each step, and has zero mean and unit
    /// variance without correlation between neighbouring pairs or steps.
    #[test]
    fn the_pair_noise_is_symmetric_centred_and_of_unit_variance() {
        assert_eq!(pair_noise(7, 11, 3, 9), pair_noise(7, 11, 9, 3));
        assert_ne!(pair_noise(7, 11, 3, 9), pair_noise(7, 12, 3, 9));
        assert_ne!(pair_noise(7, 11, 3, 9), pair_noise(8, 11, 3, 9));
        let n = 200_000;
        let xs: Vec<f64> = (0..n)
            .map(|k| pair_noise(1, (k / 400) as u64, k % 20, 20 + (k / 20) % 20))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let lag = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1) as f64;
        // standard errors: mean 1/√n = 0.0022, variance 0.8/√n = 0.0018, lag 1/√n
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert!(lag.abs() < 0.01, "lag-one correlation {lag}");
        assert!(xs.iter().all(|x| x.abs() <= 3f64.sqrt()));
    }
}
