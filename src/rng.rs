//! SplitMix64 (Steele, Lea & Flood 2014): a tiny, fixed, seedable generator, so a seed means the
//! same start jitter and the same bootstrap resamples in every version of every dependency.

/// The generator's state.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        unit_interval(mix(self.0))
    }

    /// A Poisson(1) count, by inversion.
    pub fn poisson1(&mut self) -> f64 {
        let u = self.uniform();
        let mut k = 0.0;
        let mut p = (-1.0f64).exp();
        let mut cdf = p;
        while u > cdf && k < 20.0 {
            k += 1.0;
            p /= k;
            cdf += p;
        }
        k
    }
}

/// SplitMix64's output function: a bijective mix of the 64 bits of `z`, also a hash of a key
/// (the thermostat's pair noise, [`crate::sph::thermostat::pair_noise`]).
#[inline(always)]
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The top 53 bits of `z` as a uniform number in [0, 1).
#[inline(always)]
pub fn unit_interval(z: u64) -> f64 {
    (z >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference outputs of SplitMix64 from seed 0 (its published first value
    /// 0xE220A8397B1DCDAF), as the 53-bit uniform this type returns.
    #[test]
    fn splitmix64_gives_its_reference_sequence() {
        let mut r = SplitMix64::new(0);
        let first = r.uniform();
        assert_eq!(
            first,
            (0xE220_A839_7B1D_CDAFu64 >> 11) as f64 / (1u64 << 53) as f64
        );
        let mut a = SplitMix64::new(42);
        let mut b = SplitMix64::new(42);
        for _ in 0..10 {
            let x = a.uniform();
            assert!((0.0..1.0).contains(&x));
            assert_eq!(x, b.uniform());
        }
    }
}
