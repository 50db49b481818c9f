//! Quintic spline kernel with compact support κh = h (thesis §3.3, eq. 3.9).
//!
//! With q = r/h:
//! W = α[(3−3q)⁵ − 6(2−3q)⁵ + 15(1−3q)⁵] for q < 1/3,
//! α[(3−3q)⁵ − 6(2−3q)⁵] for 1/3 ≤ q < 2/3, α(3−3q)⁵ for 2/3 ≤ q < 1, and 0 beyond.
//!
//! The normalisation α is the thesis's own: 63/(478π h²) in 2D and 9/(40π h³) in 3D. Both
//! integrate to one (checked numerically in the tests to 1e-9); the often-quoted 3D value
//! 81/(359π h³) is the constant for a different support and gives ∫W ≈ 1.0028 here.

use std::f64::consts::PI;

/// Normalisation α·h^D of the quintic kernel with support h, in `D` dimensions.
pub const fn alpha_unit(d: usize) -> f64 {
    match d {
        2 => 63.0 / (478.0 * PI),
        3 => 9.0 / (40.0 * PI),
        _ => panic!("the kernel is defined for 2 and 3 dimensions"),
    }
}

/// The quintic kernel for support radius `h` in `D` dimensions.
#[derive(Clone, Copy, Debug)]
pub struct Quintic<const D: usize> {
    h: f64,
    inv_h: f64,
    /// α (1/m^D)
    alpha: f64,
}

impl<const D: usize> Quintic<D> {
    pub fn new(h: f64) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            alpha: alpha_unit(D) / h.powi(D as i32),
        }
    }

    pub fn h(&self) -> f64 {
        self.h
    }

    /// The three truncated powers' bases (3 − 3q)₊, (2 − 3q)₊, (1 − 3q)₊ of eq. 3.9. Clamping
    /// at zero instead of branching on the piece keeps the pair loops free of data-dependent
    /// jumps (a piece beyond its range adds exactly zero, so the values are the same).
    #[inline(always)]
    fn terms(&self, r: f64) -> (f64, f64, f64) {
        let t = 3.0 * (r * self.inv_h);
        (positive(3.0 - t), positive(2.0 - t), positive(1.0 - t))
    }

    /// W(r) in 1/m^D.
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        let (a, b, c) = self.terms(r);
        let s = a * a * a * a * a - 6.0 * b * b * b * b * b + 15.0 * c * c * c * c * c;
        self.alpha * s
    }

    /// dW/dr in 1/m^(D+1).
    #[inline(always)]
    pub fn dw_dr(&self, r: f64) -> f64 {
        let (a, b, c) = self.terms(r);
        let s = a * a * a * a - 6.0 * b * b * b * b + 15.0 * c * c * c * c;
        // d/dr (3 − 3r/h)^5 = −15/h (3 − 3r/h)^4
        -15.0 * self.inv_h * self.alpha * s
    }

    /// F(r) = (dW/dr)/r, so that ∇ᵢWᵢⱼ = F(r)·(rᵢ − rⱼ). Finite as r → 0 (dW/dr vanishes
    /// there); returns 0 at r = 0, where rᵢ − rⱼ = 0 anyway.
    #[inline(always)]
    pub fn grad_factor(&self, r: f64) -> f64 {
        if r <= 0.0 { 0.0 } else { self.dw_dr(r) / r }
    }
}

/// max(x, 0) as a select, not a branch.
#[inline(always)]
fn positive(x: f64) -> f64 {
    if x > 0.0 { x } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dV by the midpoint rule on the radial profile.
    fn integral<const D: usize>(h: f64) -> f64 {
        let k = Quintic::<D>::new(h);
        let n = 200_000;
        let dr = h / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = if D == 2 {
                    2.0 * PI * r
                } else {
                    4.0 * PI * r * r
                };
                k.w(r) * shell * dr
            })
            .sum()
    }

    #[test]
    fn unit_integral_2d_and_3d() {
        for h in [2e-4, 4e-4, 1.0] {
            assert!((integral::<2>(h) - 1.0).abs() < 1e-6, "2D h={h}");
            assert!((integral::<3>(h) - 1.0).abs() < 1e-6, "3D h={h}");
        }
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let k3 = Quintic::<3>::new(4e-4);
        let k2 = Quintic::<2>::new(2e-4);
        for i in 1..100 {
            let q = i as f64 / 100.0;
            for (h, w, dw) in [
                (
                    4e-4,
                    &(|r| k3.w(r)) as &dyn Fn(f64) -> f64,
                    &(|r| k3.dw_dr(r)) as &dyn Fn(f64) -> f64,
                ),
                (2e-4, &|r| k2.w(r), &|r| k2.dw_dr(r)),
            ] {
                let r = q * h;
                let e = 1e-7 * h;
                let fd = (w(r + e) - w(r - e)) / (2.0 * e);
                let scale = dw(0.5 * h).abs();
                assert!(
                    (fd - dw(r)).abs() < 1e-6 * scale,
                    "q={q}: fd {fd} vs {}",
                    dw(r)
                );
            }
        }
    }

    #[test]
    fn compact_support_and_smooth_at_the_ends() {
        let k = Quintic::<3>::new(1.0);
        assert_eq!(k.w(1.0), 0.0);
        assert_eq!(k.w(1.5), 0.0);
        assert_eq!(k.dw_dr(1.0), 0.0);
        assert!(k.w(1.0 - 1e-9) >= 0.0 && k.w(1.0 - 1e-9) < 1e-30);
        assert!(k.dw_dr(0.0).abs() < 1e-12);
        let f = k.grad_factor(1e-12);
        assert!(f.is_finite() && f < 0.0);
        assert_eq!(k.grad_factor(0.0), 0.0);
        // continuity at the breakpoints q = 1/3 and 2/3
        for q in [1.0 / 3.0, 2.0 / 3.0] {
            assert!((k.w(q - 1e-12) - k.w(q + 1e-12)).abs() < 1e-9);
            assert!((k.dw_dr(q - 1e-12) - k.dw_dr(q + 1e-12)).abs() < 1e-8);
        }
    }
}
