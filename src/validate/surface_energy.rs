//! The energy route to the liquid's surface tension: a free drop at rest holds the potential
//! energy E = Σᵢ m e(ρᵢ) + Σ_{i<j} U(rᵢⱼ) (the Tait internal energy of each particle at its
//! summation density and the pair force's potential, whose gradients are the pressure and the
//! pairwise forces of eq. 3.22), and its surface tension is the excess of E over the bulk's
//! per unit area. Each particle's share (its Tait energy and half of each of its pairs') in
//! the interior, within R/2 of the centre, gives the bulk energy per particle ε; the excess
//! E − Nε over the area of the equimolar sphere (circle in 2D) of the interior's density is
//! σ_E. Unlike the Laplace fit it needs no pressure difference of a few percent of the bulk's
//! and no fit over sizes: one drop at rest gives it (docs/physics.md, finding 15). Exact for
//! the summation density; with a continuity density (integrated, so not the kernel sum of the
//! positions) the pressure force is the energy's gradient only as far as the two densities
//! agree.

use super::*;
use crate::sph::eos::Tait;

/// ∫_q^1 f(t) dt of a pair profile by eight-point Gauss–Legendre quadrature on [q, 1] (exact for
/// the core's cubic; the quadrature's error bound is about 1e-20 for the thesis's cosine and
/// 1e-11 for Tartakovsky's cos 3x): the pair potential is U(r) = −s h ∫_{r/h}^1 f, the
/// energy whose negative gradient is the attraction s f(r/h) (negative where f pulls).
pub fn profile_integral(profile: PairProfile, q: f64) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let q = q.clamp(0.0, 1.0);
    let (mid, half) = (0.5 * (1.0 + q), 0.5 * (1.0 - q));
    half * X
        .iter()
        .zip(&W)
        .map(|(x, w)| w * (profile.f(mid - half * x) + profile.f(mid + half * x)))
        .sum::<f64>()
}

/// The fluid–fluid pair potential: strength `s` (N, N/m in 2D), profile and support `h` (m).
#[derive(Clone, Copy, Debug)]
pub struct PairPotential {
    pub s: f64,
    pub profile: PairProfile,
    pub h: f64,
}

impl PairPotential {
    /// U(r) = −s h ∫_{r/h}^1 f (J, J/m in 2D), zero beyond the support.
    pub fn u(&self, r: f64) -> f64 {
        -self.s * self.h * profile_integral(self.profile, r / self.h)
    }
}

/// A free drop's energy route: σ_E (N/m), the bulk energy per particle ε (J, J/m in 2D) and
/// the equimolar radius (m) of the interior's density; `m` the particle mass, `r_eq` the
/// radius whose inner half is the interior. None with an empty interior or a position that is
/// not finite.
pub fn surface_energy<const D: usize>(
    pos: &[Vector<D>],
    rho: &[f64],
    m: f64,
    pair: &PairPotential,
    eos: &Tait,
    r_eq: f64,
) -> Option<(f64, f64, f64)> {
    if pos.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    let inner = interior(pos, r_eq);
    if inner.is_empty() {
        return None;
    }
    let share = energy_shares(pos, rho, m, pair, eos);
    let n = inner.len() as f64;
    let eps = inner.iter().map(|&i| share[i]).sum::<f64>() / n;
    let rho_bulk = inner.iter().map(|&i| rho[i]).sum::<f64>() / n;
    let radius = ball_radius(D, pos.len() as f64 * m / rho_bulk);
    let area = if D == 3 {
        4.0 * std::f64::consts::PI * radius * radius
    } else {
        2.0 * std::f64::consts::PI * radius
    };
    let excess = share.iter().sum::<f64>() - pos.len() as f64 * eps;
    Some((excess / area, eps, radius))
}

/// Each particle's share of the potential energy (J, J/m in 2D): its Tait energy m e(ρᵢ) and
/// half of each of its pairs' U(rᵢⱼ), so that the shares add up to the whole.
pub fn energy_shares<const D: usize>(
    pos: &[Vector<D>],
    rho: &[f64],
    m: f64,
    pair: &PairPotential,
    eos: &Tait,
) -> Vec<f64> {
    let grid = CellGrid::build(pos, pair.h);
    (0..pos.len())
        .map(|i| {
            let mut u = 0.0;
            grid.for_each_within(&pos[i], pair.h, |j, r| {
                if j as usize != i {
                    u += pair.u(r);
                }
            });
            m * eos.internal_energy(rho[i]) + 0.5 * u
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::pairwise::{Core, Profile};

    #[test]
    fn the_profile_integral_is_the_potentials_closed_form() {
        // the thesis's cosine: ∫_q^1 cos(πt/2) dt = (2/π)(1 − sin(πq/2))
        let thesis = PairProfile::new(Profile::Thesis, 0.0);
        for q in [0.0, 0.3, 0.77, 1.0] {
            let want = 2.0 / std::f64::consts::PI * (1.0 - (std::f64::consts::FRAC_PI_2 * q).sin());
            assert!((profile_integral(thesis, q) - want).abs() < 1e-9, "{q}");
        }
        // the core's cubic c (t − q₀)(1 − t)², integrated exactly by the polynomial's antiderivative
        let q0 = 0.3333;
        let core = PairProfile::Core(Core::new(q0));
        let c = 27.0 / (4.0 * (1.0 - q0).powi(3));
        let prim = |t: f64| {
            c * (t.powi(4) / 4.0 - (2.0 + q0) * t.powi(3) / 3.0 + (1.0 + 2.0 * q0) * t * t / 2.0
                - q0 * t)
        };
        for q in [0.0, 0.2, q0, 0.6, 0.95] {
            let want = prim(1.0) - prim(q);
            assert!((profile_integral(core, q) - want).abs() < 1e-12, "{q}");
        }
        // the derivative is −f: U′(r) = s f(r/h), the pair's pull
        let (q, e) = (0.55, 1e-6);
        let d = (profile_integral(core, q + e) - profile_integral(core, q - e)) / (2.0 * e);
        assert!((d + core.f(q)).abs() < 1e-6);
    }

    /// A ball of simple-cubic lattice at ρ₀ (radius 12Δx) with the core profile: each
    /// particle's share is half its pairs' potentials (Tait energy zero), the bulk's ε is the
    /// lattice sum of a full neighbourhood, and σ_E, the missing neighbours' energy per area of
    /// a sharp surface of uniform density, is the mean field's (measured: 1.0021 of it).
    #[test]
    fn a_lattice_ball_has_its_missing_neighbours_energy() {
        let dx = 1e-4;
        let h = 3.0 * dx;
        let rho0 = 1000.0;
        let m = rho0 * dx * dx * dx;
        let s = 1e-6;
        let profile = PairProfile::Core(Core::new(0.3333));
        let eos = Tait::new(10.0, rho0, 7);
        let mut pos = Vec::new();
        let r = 12.0;
        for i in -12..=12 {
            for j in -12..=12 {
                for k in -12..=12 {
                    let (x, y, z) = (i as f64, j as f64, k as f64);
                    if x * x + y * y + z * z <= r * r {
                        pos.push([x * dx, y * dx, z * dx]);
                    }
                }
            }
        }
        let rho = vec![rho0; pos.len()];
        let r_eq = (3.0 * pos.len() as f64 / (4.0 * std::f64::consts::PI)).cbrt() * dx;
        let pair = PairPotential { s, profile, h };
        let (sigma, eps, radius) = surface_energy(&pos, &rho, m, &pair, &eos, r_eq).unwrap();
        // ε is the centre particle's share: half its pairs' potentials
        let mut centre = 0.0;
        for p in &pos {
            let d = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            if d > 0.0 && d < h {
                centre += 0.5 * pair.u(d);
            }
        }
        assert!(
            (eps - centre).abs() < 1e-9 * centre.abs(),
            "{eps} vs {centre}"
        );
        assert!((radius - r_eq).abs() < 1e-12);
        let kb = kirkwood_buff_sigma(3, profile, s, h, dx);
        assert!(
            (sigma / kb - 1.0).abs() < 0.005,
            "σ_E {sigma} vs mean field {kb}"
        );
        // a position that is not finite gives none
        let mut bad = pos.clone();
        bad[0][1] = f64::NAN;
        assert!(surface_energy(&bad, &rho, m, &pair, &eos, r_eq).is_none());
    }
}
