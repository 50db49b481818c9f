//! The pairwise cohesion/adhesion force of Tartakovsky & Meakin (thesis eq. 3.21):
//! Fᵢⱼ = sᵢⱼ f(|rᵢⱼ|/h) (rⱼ − rᵢ)/|rⱼ − rᵢ| for |rᵢⱼ| ≤ h, else 0, so Fᵢⱼ = −Fⱼᵢ.
//!
//! `f` is the attraction profile: positive pulls i towards j. Each form is one type behind
//! [`ProfileFn`]; the fluid–fluid and the fluid–wall force each have one ([`PairProfile`]).
//! - [`Profile::Thesis`]: f(q) = cos(πq/2), attraction everywhere on the support (the thesis's form).
//! - [`Profile::Tartakovsky`]: f(q) = −cos(3πq/2), the original 2005 form: repulsion for
//!   q < 1/3, attraction beyond.
//! - [`Core`] (`surface.core_ff`, `surface.core_fw` = q₀ > 0): f(q) = c (q − q₀)(1 − q)²,
//!   repulsive below q₀, attractive beyond, and zero with zero slope at the support's edge;
//!   c = 27/(4(1 − q₀)³) makes the largest attraction 1. A fluid–wall core out to half the
//!   support keeps fluid particles from lining up in a one-particle film on the wall.
//!
//! sᵢⱼ takes three values: fluid–fluid, fluid–wetted wall, fluid–non-wetted wall. How the
//! thesis's numbers map to SI is a reading, not a given: see [`SUnit`].

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The force profile f(q).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// cos(0.5π q), the thesis's eq. 3.21.
    Thesis,
    /// −cos(1.5π q), Tartakovsky & Meakin (2005).
    Tartakovsky,
}

impl Profile {
    /// f(q) for q = r/h; zero for q > 1.
    #[inline(always)]
    pub fn f(self, q: f64) -> f64 {
        match self {
            Profile::Thesis => profile_f::<false>(q),
            Profile::Tartakovsky => profile_f::<true>(q),
        }
    }
}

/// A pair-force profile f(q), q = r/h (zero beyond 1), cheap enough for a pair loop.
pub trait ProfileFn: Copy + Send + Sync {
    fn f(&self, q: f64) -> f64;
}

/// cos(πq/2): [`Profile::Thesis`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThesisCos;

/// −cos(3πq/2): [`Profile::Tartakovsky`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TartakovskyCos;

/// The repulsive-core polynomial c (q − q₀)(1 − q)² (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Core {
    q0: f64,
    c: f64,
}

impl Core {
    /// The core profile with zero crossing at `q0` (0 < q₀ < 1).
    pub fn new(q0: f64) -> Self {
        Self {
            q0,
            c: 27.0 / (4.0 * (1.0 - q0).powi(3)),
        }
    }
}

impl ProfileFn for ThesisCos {
    #[inline(always)]
    fn f(&self, q: f64) -> f64 {
        profile_f::<false>(q)
    }
}

impl ProfileFn for TartakovskyCos {
    #[inline(always)]
    fn f(&self, q: f64) -> f64 {
        profile_f::<true>(q)
    }
}

impl ProfileFn for Core {
    #[inline(always)]
    fn f(&self, q: f64) -> f64 {
        let t = 1.0 - q;
        let f = self.c * (q - self.q0) * t * t;
        if q > 1.0 { 0.0 } else { f }
    }
}

/// A resolved profile: the configured form, or the repulsive core.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PairProfile {
    Thesis(ThesisCos),
    Tartakovsky(TartakovskyCos),
    Core(Core),
}

impl PairProfile {
    /// `profile`, or the core profile when `core` (q₀) is positive.
    pub fn new(profile: Profile, core: f64) -> Self {
        if core > 0.0 {
            Self::Core(Core::new(core))
        } else {
            match profile {
                Profile::Thesis => Self::Thesis(ThesisCos),
                Profile::Tartakovsky => Self::Tartakovsky(TartakovskyCos),
            }
        }
    }

    /// f(q), by a match: for code outside the fluid–fluid pair loop.
    #[inline(always)]
    pub fn f(&self, q: f64) -> f64 {
        match self {
            Self::Thesis(p) => p.f(q),
            Self::Tartakovsky(p) => p.f(q),
            Self::Core(p) => p.f(q),
        }
    }
}

/// `$body` with `$p` bound to the concrete profile of a [`PairProfile`].
#[macro_export]
macro_rules! with_profile {
    ($choice:expr, $p:ident => $body:expr) => {
        match $choice {
            $crate::sph::pairwise::PairProfile::Thesis($p) => $body,
            $crate::sph::pairwise::PairProfile::Tartakovsky($p) => $body,
            $crate::sph::pairwise::PairProfile::Core($p) => $body,
        }
    };
}

/// f(q) with the profile chosen at compile time (`TARTAKOVSKY`) and the support test as a
/// select, so a loop over pairs can be vectorised.
#[inline(always)]
pub fn profile_f<const TARTAKOVSKY: bool>(q: f64) -> f64 {
    let c = cos_half_pi(q);
    // cos 3x = 4cos³x − 3cos x
    let f = if TARTAKOVSKY {
        -(4.0 * c * c - 3.0) * c
    } else {
        c
    };
    if q > 1.0 { 0.0 } else { f }
}

/// The unit in which the strengths sᵢⱼ are given. The acceleration a pair adds to particle i is
/// `scale · s · f(q) · e_ij / m_i`, with `scale` from [`SUnit::to_si`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SUnit {
    /// s in N (3D) or N/m per unit depth (2D), the SI reading of Fᵢ/mᵢ.
    Si,
    /// s in the units of a code that works in millimetres, milligrams and milliseconds:
    /// force mg·mm/ms² = 1e-3 N in 3D; per unit depth mg·mm/ms²/mm = 1 N/m in 2D, so in 2D this
    /// reading equals the SI one.
    MmMgMs,
    /// s is itself an acceleration per pair (m/s²): Fᵢ/mᵢ read as Σ sᵢⱼ f eᵢⱼ.
    Acceleration,
}

impl SUnit {
    /// Factor that turns s into SI force (N, or N/m in 2D); `None` for the acceleration reading.
    pub fn to_si(self, dim: usize) -> Option<f64> {
        match self {
            SUnit::Si => Some(1.0),
            SUnit::MmMgMs => Some(if dim == 3 { 1e-3 } else { 1.0 }),
            SUnit::Acceleration => None,
        }
    }

    /// Per-pair acceleration coefficient (m/s²) for strength `s` on a particle of mass `m`.
    pub fn accel_coefficient(self, s: f64, m: f64, dim: usize) -> f64 {
        match self.to_si(dim) {
            Some(k) => k * s / m,
            None => s,
        }
    }
}

/// The Taylor coefficients of cos x in x², (−1)ᵏ/(2k)! for k = 0..8 ([`cos_half_pi`]).
pub const COS_HALF_PI_TAYLOR: [f64; 9] = {
    let mut c = [0.0; 9];
    let mut k = 0;
    let mut f = 1.0;
    while k < 9 {
        c[k] = if k % 2 == 0 { 1.0 / f } else { -1.0 / f };
        f *= ((2 * k + 1) * (2 * k + 2)) as f64;
        k += 1;
    }
    c
};

/// cos(πq/2) for q in [0, 1] by its Taylor series in x = πq/2 to x¹⁶ (error below 1e-12),
/// evaluated in Estrin's scheme: a few times faster than the library cosine in the pair loop.
#[inline(always)]
pub fn cos_half_pi(q: f64) -> f64 {
    const C: [f64; 9] = COS_HALF_PI_TAYLOR;
    let x = 0.5 * PI * q;
    let y = x * x;
    let y2 = y * y;
    let y4 = y2 * y2;
    let lo = (C[0] + C[1] * y) + y2 * (C[2] + C[3] * y);
    let hi = (C[4] + C[5] * y) + y2 * (C[6] + C[7] * y);
    lo + y4 * (hi + y4 * C[8])
}

/// Fᵢⱼ/s as a vector from the pair's separation `rij = rᵢ − rⱼ` and distance `r`:
/// f(r/h)·(rⱼ − rᵢ)/r. Zero at r = 0 (no direction) and beyond h.
#[inline(always)]
pub fn unit_force<const D: usize>(
    profile: Profile,
    rij: &[f64; D],
    r: f64,
    inv_h: f64,
) -> [f64; D] {
    if r <= 0.0 {
        return [0.0; D];
    }
    let k = -profile.f(r * inv_h) / r;
    std::array::from_fn(|d| k * rij[d])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_follow_their_formulas() {
        assert!((Profile::Thesis.f(0.0) - 1.0).abs() < 1e-15);
        assert!(Profile::Thesis.f(1.0).abs() < 1e-12);
        assert_eq!(Profile::Thesis.f(1.01), 0.0);
        assert!((Profile::Thesis.f(0.5) - (PI / 4.0).cos()).abs() < 1e-15);
        // TM: repulsive at short range, attractive at long range
        assert!(Profile::Tartakovsky.f(0.1) < 0.0);
        assert!(Profile::Tartakovsky.f(0.6) > 0.0);
        assert!(Profile::Tartakovsky.f(1.0 / 3.0).abs() < 1e-12);
        assert_eq!(Profile::Tartakovsky.f(1.2), 0.0);
    }

    #[test]
    fn the_core_profile_repels_inside_its_core_attracts_beyond_and_peaks_at_one() {
        for q0 in [1.0 / 3.0, 0.5] {
            let p = Core::new(q0);
            assert!(p.f(0.0) < 0.0 && p.f(0.5 * q0) < 0.0);
            assert!(p.f(q0).abs() < 1e-15);
            assert!(p.f(0.5 * (1.0 + q0)) > 0.0);
            assert_eq!(p.f(1.0), 0.0);
            assert_eq!(p.f(1.3), 0.0);
            // the peak attraction, at q* = (1 + 2q₀)/3, is 1
            let peak = (0..=10_000)
                .map(|i| p.f(i as f64 / 10_000.0))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((peak - 1.0).abs() < 1e-6, "{peak}");
            assert!((p.f((1.0 + 2.0 * q0) / 3.0) - 1.0).abs() < 1e-12);
            // zero slope at the support's edge: no kink where pairs enter or leave
            let e = 1e-6;
            assert!((p.f(1.0 - e) / e).abs() < 1e-4);
        }
        // the resolved profile: the core when q₀ > 0, the configured form otherwise
        assert_eq!(
            PairProfile::new(Profile::Thesis, 0.0),
            PairProfile::Thesis(ThesisCos)
        );
        assert_eq!(PairProfile::new(Profile::Thesis, 0.5).f(0.5), 0.0);
        assert_eq!(
            PairProfile::new(Profile::Tartakovsky, 0.0).f(0.2),
            Profile::Tartakovsky.f(0.2)
        );
    }

    #[test]
    fn force_is_antisymmetric_attractive_and_zero_beyond_support() {
        let ri = [0.0, 0.0, 0.0];
        let rj = [1e-4, 2e-4, -0.5e-4];
        let rij: [f64; 3] = std::array::from_fn(|d| ri[d] - rj[d]);
        let rji: [f64; 3] = std::array::from_fn(|d| rj[d] - ri[d]);
        let r = (rij.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let inv_h = 1.0 / 4e-4;
        let fij = unit_force(Profile::Thesis, &rij, r, inv_h);
        let fji = unit_force(Profile::Thesis, &rji, r, inv_h);
        for d in 0..3 {
            assert_eq!(fij[d], -fji[d]);
            // attraction: i is pulled towards j
            assert!(fij[d] * rji[d] >= 0.0);
        }
        let mag = fij.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((mag - (0.5 * PI * r * inv_h).cos()).abs() < 1e-12);
        let far = [5e-4, 0.0, 0.0];
        assert_eq!(unit_force(Profile::Thesis, &far, 5e-4, inv_h), [0.0; 3]);
        assert_eq!(unit_force(Profile::Thesis, &[0.0; 3], 0.0, inv_h), [0.0; 3]);
    }

    #[test]
    fn fast_cosine_matches_the_library() {
        for i in 0..=10_000 {
            let q = i as f64 / 10_000.0;
            assert!(
                (cos_half_pi(q) - (0.5 * PI * q).cos()).abs() < 1e-12,
                "q={q}"
            );
            assert!(
                (Profile::Tartakovsky.f(q) + (1.5 * PI * q).cos()).abs() < 1e-11,
                "q={q}"
            );
        }
    }

    #[test]
    fn unit_readings() {
        assert_eq!(SUnit::Si.accel_coefficient(2.0, 0.5, 3), 4.0);
        assert_eq!(SUnit::MmMgMs.accel_coefficient(2.0, 0.5, 3), 4e-3);
        assert_eq!(SUnit::MmMgMs.accel_coefficient(2.0, 0.5, 2), 4.0);
        assert_eq!(SUnit::Acceleration.accel_coefficient(2.0, 0.5, 3), 2.0);
    }
}
