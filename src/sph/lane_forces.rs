//! The fluid–fluid force sum of eq. 3.22 in four lanes (`sph.lane_forces = true`): each pair's
//! gᵢⱼ evaluated inside its particle's sum, from both of its particles, four pairs at a time,
//! the sum kept in four interleaved partial sums, ((s₀ + s₁) + (s₂ + s₃)). The stored path
//! (the default) evaluates gᵢⱼ once per pair, stores it and adds it to both particles in list
//! order; this path stores nothing and reads no gᵢⱼ back, at the price of evaluating each pair
//! twice, the way a tuned C kernel does it (`benches/ckernel`).
//!
//! gᵢⱼ is the same from either particle to the bit (Pᵢ/ρᵢ² + Pⱼ/ρⱼ², ρᵢ + ρⱼ, vᵢⱼ·rᵢⱼ and r
//! enter symmetrically) and the same as the stored path's, so each pair still conserves
//! momentum; only the order of the additions differs, so a run rounds differently and is
//! judged by seed ensembles (docs/performance.md). For the thesis's numerics only: the quintic
//! kernel, the thesis's cosine profile and Monaghan's viscosity.
//!
//! On a CPU with AVX2 (and `DROPCAL_NO_AVX2` unset) the four lanes are one AVX2 register each;
//! elsewhere [`sum_scalar`] runs the same IEEE operations lane by lane, in the same order and
//! without fused multiply–adds, so both give the same bits.

use super::kernel::Quintic;
use super::momentum::pair_scalar;
use super::pairwise::{ProfileFn, ThesisCos};
use super::vector::{Vector, dot, sub};
use super::viscosity::Monaghan;

/// The coefficients of gᵢⱼ at the thesis's numerics.
#[derive(Clone, Copy, Debug)]
pub struct LaneTerms<const D: usize> {
    pub kernel: Quintic<D>,
    pub visc: Monaghan,
    /// the fluid particle mass (kg)
    pub m: f64,
    /// s_ff as an acceleration per pair (m/s²)
    pub k_ff: f64,
}

/// What gᵢⱼ reads of the fluid: r, v, ρ and P/ρ² of every particle.
#[derive(Clone, Copy)]
pub struct LaneInputs<'a, const D: usize> {
    pub pos: &'a [Vector<D>],
    pub vel: &'a [Vector<D>],
    pub rho: &'a [f64],
    pub p_rho2: &'a [f64],
}

/// Σⱼ gᵢⱼ rᵢⱼ over particle `i`'s fluid pairs `js` at distances `rs`, in four lanes: the AVX2
/// form when the CPU has it, else [`sum_scalar`] (the same bits).
#[inline(always)]
pub fn sum<const D: usize, const VISC: bool, const COHESION: bool>(
    t: &LaneTerms<D>,
    i: usize,
    js: &[u32],
    rs: &[f64],
    x: LaneInputs<'_, D>,
) -> Vector<D> {
    #[cfg(target_arch = "x86_64")]
    if super::lanes::avx2() {
        // SAFETY: `avx2()` checked that the CPU has AVX2 (the lanes' loads are bounds-checked)
        return unsafe { avx2::sum::<D, VISC, COHESION>(t, i, js, rs, x) };
    }
    sum_scalar::<D, VISC, COHESION>(t, i, js, rs, x)
}

/// gᵢⱼ of one pair from i's side, 0 for a lane that holds no pair (`live` false) or a pair at
/// r = 0: [`pair_scalar`] with the quintic's W′, Monaghan's Πᵢⱼ and the cosine profile.
#[inline(always)]
fn lane_g<const D: usize, const VISC: bool, const COHESION: bool>(
    t: &LaneTerms<D>,
    rij: &Vector<D>,
    vij: &Vector<D>,
    coef: f64,
    rho_sum: f64,
    r: f64,
    live: bool,
) -> f64 {
    let mut c = coef;
    if VISC {
        c += t.visc.pi_of_sum(dot(vij, rij), r * r, rho_sum);
    }
    let pair = if COHESION {
        t.k_ff * ThesisCos.f(r * t.kernel.inv_h())
    } else {
        0.0
    };
    let g = pair_scalar(t.m, c, t.kernel.dw_dr(r), 1.0, pair, r);
    if live && r > 0.0 { g } else { 0.0 }
}

/// [`sum`] lane by lane in scalar arithmetic.
// the lanes are indexed as the AVX2 form's registers are, to keep the two visibly the same
#[allow(clippy::needless_range_loop)]
pub fn sum_scalar<const D: usize, const VISC: bool, const COHESION: bool>(
    t: &LaneTerms<D>,
    i: usize,
    js: &[u32],
    rs: &[f64],
    x: LaneInputs<'_, D>,
) -> Vector<D> {
    let (pi, vi, rho_i, pr_i) = (x.pos[i], x.vel[i], x.rho[i], x.p_rho2[i]);
    let n = js.len();
    let mut acc = [[0.0f64; 4]; D];
    let mut base = 0;
    while base < n {
        for l in 0..4 {
            let e = (base + l).min(n - 1);
            let j = js[e] as usize;
            let rij = sub(&pi, &x.pos[j]);
            let vij = sub(&vi, &x.vel[j]);
            let g = lane_g::<D, VISC, COHESION>(
                t,
                &rij,
                &vij,
                pr_i + x.p_rho2[j],
                rho_i + x.rho[j],
                rs[e],
                base + l < n,
            );
            for d in 0..D {
                acc[d][l] += g * rij[d];
            }
        }
        base += 4;
    }
    std::array::from_fn(|d| (acc[d][0] + acc[d][1]) + (acc[d][2] + acc[d][3]))
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{LaneInputs, LaneTerms};
    use crate::sph::pairwise::COS_HALF_PI_TAYLOR as C;
    use crate::sph::vector::Vector;
    use std::arch::x86_64::*;

    /// [`super::sum`] with the four lanes in AVX2 registers: each operation of
    /// [`super::lane_g`] and of the accumulation on all four at once, in the same order.
    #[target_feature(enable = "avx2")]
    pub unsafe fn sum<const D: usize, const VISC: bool, const COHESION: bool>(
        t: &LaneTerms<D>,
        i: usize,
        js: &[u32],
        rs: &[f64],
        x: LaneInputs<'_, D>,
    ) -> Vector<D> {
        let n = js.len();
        let (pi, vi) = (x.pos[i], x.vel[i]);
        let splat = |v: f64| _mm256_set1_pd(v);
        let zero = _mm256_setzero_pd();
        let (rho_i, pr_i) = (splat(x.rho[i]), splat(x.p_rho2[i]));
        // the quintic's W′ (kernel.rs): −15/h · α · Σ of the clamped bases' fourth powers
        let (inv_h, k_alpha) = t.kernel.coefficients();
        let dw_scale = splat(-15.0 * inv_h * k_alpha);
        let (three, two, one, six, fifteen) =
            (splat(3.0), splat(2.0), splat(1.0), splat(6.0), splat(15.0));
        let inv_h = splat(inv_h);
        // Monaghan's Πᵢⱼ (viscosity.rs)
        let v = t.visc;
        let (vh, veps) = (splat(v.h), splat(0.01 * v.h * v.h));
        let (nac, beta, half) = (splat(-v.alpha * v.c), splat(v.beta), splat(0.5));
        let all_pairs = v.all_pairs;
        let (neg_m, k_ff) = (splat(-t.m), splat(t.k_ff));
        let half_pi = splat(0.5 * std::f64::consts::PI);
        let mut acc = [zero; D];
        let mut base = 0;
        while base < n {
            // the four pairs' indices (the last repeated past the end) and distances
            let idx: [usize; 4] = std::array::from_fn(|l| (base + l).min(n - 1));
            let j: [usize; 4] = idx.map(|e| js[e] as usize);
            // four scalar loads into one register (AVX2's gathers are slower here)
            macro_rules! lanes4 {
                ($a:expr, $($f:tt)*) => {
                    _mm256_set_pd($a[j[3]]$($f)*, $a[j[2]]$($f)*, $a[j[1]]$($f)*, $a[j[0]]$($f)*)
                };
            }
            let r = _mm256_set_pd(rs[idx[3]], rs[idx[2]], rs[idx[1]], rs[idx[0]]);
            let lane = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
            let live = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(
                    _mm256_add_pd(splat(base as f64), lane),
                    splat(n as f64),
                ),
                _mm256_cmp_pd::<_CMP_GT_OQ>(r, zero),
            );
            let mut rij = [zero; D];
            let mut vij = [zero; D];
            for d in 0..D {
                rij[d] = _mm256_sub_pd(splat(pi[d]), lanes4!(x.pos, [d]));
                if VISC {
                    vij[d] = _mm256_sub_pd(splat(vi[d]), lanes4!(x.vel, [d]));
                }
            }
            let prj = lanes4!(x.p_rho2,);
            let mut c = _mm256_add_pd(pr_i, prj);
            if VISC {
                let rhoj = lanes4!(x.rho,);
                let rho_sum = _mm256_add_pd(rho_i, rhoj);
                // vᵢⱼ·rᵢⱼ as `dot`: ((0 + v₀r₀) + v₁r₁) + …
                let mut vr = zero;
                for d in 0..D {
                    vr = _mm256_add_pd(vr, _mm256_mul_pd(vij[d], rij[d]));
                }
                let r2 = _mm256_mul_pd(r, r);
                let phi = _mm256_div_pd(_mm256_mul_pd(vh, vr), _mm256_add_pd(r2, veps));
                let num = _mm256_add_pd(
                    _mm256_mul_pd(nac, phi),
                    _mm256_mul_pd(_mm256_mul_pd(beta, phi), phi),
                );
                let pi_ij = _mm256_div_pd(num, _mm256_mul_pd(half, rho_sum));
                let pi_ij = if all_pairs {
                    pi_ij
                } else {
                    _mm256_and_pd(pi_ij, _mm256_cmp_pd::<_CMP_LT_OQ>(vr, zero))
                };
                c = _mm256_add_pd(c, pi_ij);
            }
            // W′(r): t = 3(r/h), bases (3 − t)₊, (2 − t)₊, (1 − t)₊
            let tq = _mm256_mul_pd(three, _mm256_mul_pd(r, inv_h));
            let a = _mm256_max_pd(_mm256_sub_pd(three, tq), zero);
            let b = _mm256_max_pd(_mm256_sub_pd(two, tq), zero);
            let cc = _mm256_max_pd(_mm256_sub_pd(one, tq), zero);
            let p4 = |k: __m256d, x: __m256d| {
                _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(k, x), x), x), x)
            };
            let a4 = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(a, a), a), a);
            let s = _mm256_add_pd(_mm256_sub_pd(a4, p4(six, b)), p4(fifteen, cc));
            let dw = _mm256_mul_pd(dw_scale, s);
            // the pair force s_ff cos(πq/2), zero beyond q = 1
            let pair = if COHESION {
                let q = _mm256_mul_pd(r, inv_h);
                let xx = _mm256_mul_pd(half_pi, q);
                let y = _mm256_mul_pd(xx, xx);
                let y2 = _mm256_mul_pd(y, y);
                let y4 = _mm256_mul_pd(y2, y2);
                let poly = |c0: f64, c1: f64, c2: f64, c3: f64| {
                    _mm256_add_pd(
                        _mm256_add_pd(splat(c0), _mm256_mul_pd(splat(c1), y)),
                        _mm256_mul_pd(y2, _mm256_add_pd(splat(c2), _mm256_mul_pd(splat(c3), y))),
                    )
                };
                let lo = poly(C[0], C[1], C[2], C[3]);
                let hi = poly(C[4], C[5], C[6], C[7]);
                let f = _mm256_add_pd(
                    lo,
                    _mm256_mul_pd(y4, _mm256_add_pd(hi, _mm256_mul_pd(y4, splat(C[8])))),
                );
                let f = _mm256_and_pd(f, _mm256_cmp_pd::<_CMP_LE_OQ>(q, one));
                _mm256_mul_pd(k_ff, f)
            } else {
                zero
            };
            // gᵢⱼ = (−m · coef · W′ − pair)/r
            let g = _mm256_div_pd(
                _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(neg_m, c), dw), pair),
                r,
            );
            let g = _mm256_and_pd(g, live);
            for d in 0..D {
                acc[d] = _mm256_add_pd(acc[d], _mm256_mul_pd(g, rij[d]));
            }
            base += 4;
        }
        std::array::from_fn(|d| {
            let mut l = [0.0f64; 4];
            // SAFETY: four f64 into a four-f64 array
            unsafe { _mm256_storeu_pd(l.as_mut_ptr(), acc[d]) };
            (l[0] + l[1]) + (l[2] + l[3])
        })
    }
}
