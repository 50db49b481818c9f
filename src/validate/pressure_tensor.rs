//! A free drop's surface tension from its pressure tensor (the virial, or Kirkwood–Buff, route):
//! the tension is the integral across the surface of the normal minus the tangential pressure,
//! σ = ∫ (P_N − P_T) dn, and over a drop of radius R, whose bulk is isotropic,
//! σ ≈ ∫_drop (P_N − P_T) dV / S with S = 2πR (2D, per unit depth) or 4πR² (3D).
//!
//! The Irving–Kirkwood tensor's volume integral needs no local volume: with the central pair
//! forces Fᵢⱼ = gᵢⱼ rᵢⱼ (rᵢⱼ = xᵢ − xⱼ) and the velocities uᵢ about the drop's mean,
//! ∫ P dV = Σ_{i<j} gᵢⱼ rᵢⱼ ⊗ rᵢⱼ + Σᵢ m uᵢ ⊗ uᵢ. Each pair's share is split between its two
//! particles and read along the radial direction êᵢ of each: the normal part (a·ê)², the
//! tangential (|a|² − (a·ê)²)/(D − 1). In a mechanically balanced drop whose tension acts at R
//! this σ equals the slope of the Laplace line (P = (D − 1)σ/R): a second estimate of the same
//! tension, read at the surface where the Laplace fit reads the centre, and from one drop.
//!
//! The same shares weighed by r^{−D} give the pressure inside: mechanical balance,
//! dP_N/dr = −(D − 1)(P_N − P_T)/r, makes the jump across the surface (D − 1) ∫ (P_N − P_T)/r dr.
//! If the anisotropy sits at a radius r_t inside R, this jump is (D − 1)σ_t/r_t where the
//! surface integral over S(R) reads σ_t (r_t/R)^{D−1}: the centre's pressure then exceeds
//! (D − 1)σ_V/R by (R/r_t)^D, so the two readings together say where the tension acts.

use super::*;
use crate::sph::momentum::pair_scalar;
use crate::sph::vector::{dot, norm2, sub};

/// Normal minus tangential part of the tensor a ⊗ a along the unit vector `e`:
/// (a·e)² − (|a|² − (a·e)²)/(D − 1).
fn anisotropy<const D: usize>(a: &Vector<D>, e: &Vector<D>) -> f64 {
    let along = dot(a, e);
    along * along - (norm2(a) - along * along) / (D - 1) as f64
}

/// A drop's particles as the tensor readings see them ([`anisotropies`],
/// [`contour_readings`]): particles at `pos` of mass `m` moving at `vel`, read about the drop's
/// `centre` and its mean velocity `v_mean`, their pairs within `h` found in `grid`.
#[derive(Clone, Copy)]
pub struct DropParticles<'a, const D: usize> {
    pub grid: &'a CellGrid<D>,
    pub pos: &'a [Vector<D>],
    pub vel: &'a [Vector<D>],
    pub m: f64,
    pub centre: Vector<D>,
    pub v_mean: Vector<D>,
    pub h: f64,
}

impl<const D: usize> DropParticles<'_, D> {
    /// Particle `i`'s distance from the centre, its radial direction and the anisotropy of its
    /// kinetic share m (u ⊗ u) along it (u its velocity about the mean); None at the centre
    /// itself, where there is no radial direction.
    fn radial(&self, i: usize) -> Option<(f64, Vector<D>, f64)> {
        let mut e = sub(&self.pos[i], &self.centre);
        let len = norm2(&e).sqrt();
        if len < 1e-12 * self.h {
            return None;
        }
        e.iter_mut().for_each(|x| *x /= len);
        let kinetic = self.m * anisotropy(&sub(&self.vel[i], &self.v_mean), &e);
        Some((len, e, kinetic))
    }
}

/// Each particle's share of ∫ (P_N − P_T) dV about the drop's centre (Pa·m³ in 3D, Pa·m² per
/// unit depth in 2D), with its distance from the centre: (rᵢ, Aᵢ) for the particles of `drop`,
/// whose pairs push each other with gᵢⱼ rᵢⱼ, g = `pair(i, j, r)` (negative for attraction),
/// each pair's share split between its two ends. A particle at the centre itself has no
/// radial direction and is left out. Σ Aᵢ is the anisotropy integral ([`anisotropy_total`]);
/// Σ Aᵢ w(rᵢ) weighs it by a function of radius ([`normal_pressure_at`]).
pub fn anisotropies<const D: usize>(
    drop: &DropParticles<D>,
    pair: impl Fn(usize, usize, f64) -> f64,
) -> Vec<(f64, f64)> {
    let pos = drop.pos;
    let mut shares = Vec::with_capacity(pos.len());
    for i in 0..pos.len() {
        let Some((len, e, mut a)) = drop.radial(i) else {
            continue;
        };
        drop.grid.for_each_within(&pos[i], drop.h, |j, r| {
            let j = j as usize;
            if j != i && r > 0.0 {
                a += 0.5 * pair(i, j, r) * anisotropy(&sub(&pos[i], &pos[j]), &e);
            }
        });
        shares.push((len, a));
    }
    shares
}

/// ∫ (P_N − P_T) dV: the sum of the particles' shares ([`anisotropies`]).
pub fn anisotropy_total(shares: &[(f64, f64)]) -> f64 {
    shares.iter().map(|s| s.1).sum()
}

/// The surface over which a drop of radius `r` spreads its tension: 2πR (2D), 4πR² (3D).
pub fn drop_surface(dim: usize, r: f64) -> f64 {
    if dim == 3 {
        4.0 * std::f64::consts::PI * r * r
    } else {
        2.0 * std::f64::consts::PI * r
    }
}

/// The normal pressure P_N(r_c) (Pa) of a spherically symmetric drop in mechanical balance,
/// from the anisotropy outside r_c alone: the balance dP_N/dr = −(D − 1)(P_N − P_T)/r with
/// P_N = 0 outside gives P_N(r_c) = (D − 1) ∫_{r_c}^∞ (P_N − P_T)/r dr
/// = (D − 1)/S_D ∫_{r>r_c} (P_N − P_T) r^{−D} dV, S_D = 2π (2D) or 4π (3D), the sum over
/// the particles' shares `shares` ([`anisotropies`]). Read at r_c = R/2 it is the pressure
/// the centre's region should hold: the surface's own account of the Laplace jump, to set
/// beside the centre's virial.
pub fn normal_pressure_at<const D: usize>(shares: &[(f64, f64)], r_c: f64) -> f64 {
    let weighed: f64 = shares
        .iter()
        .filter(|s| s.0 > r_c)
        .map(|&(r, a)| a / r.powi(D as i32))
        .sum();
    normal_pressure_of::<D>(weighed)
}

/// P_N = (D − 1)/S_D Σ Aᵢ rᵢ^{−D} from the weighed sum Σ Aᵢ rᵢ^{−D} of the shares beyond r_c
/// (S_D = 2π, 4π): the one step [`normal_pressure_at`] and [`contour_readings`] share.
fn normal_pressure_of<const D: usize>(weighed: f64) -> f64 {
    (D - 1) as f64 * weighed / drop_surface(D, 1.0)
}

/// Four-point Gauss–Legendre nodes and weights on [0, 1].
const GAUSS_4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// ∫ over [s0, s1] of the anisotropy of the tensor d ⊗ d along the radial direction at
/// x(s) = a + s·d, weighed by |x(s)|^(−p): four Gauss points.
fn along_segment<const D: usize>(
    a: &Vector<D>,
    d: &Vector<D>,
    (s0, s1): (f64, f64),
    p: i32,
) -> f64 {
    let dd = norm2(d);
    let mut sum = 0.0;
    for (t, w) in GAUSS_4 {
        let s = s0 + (s1 - s0) * t;
        let mut x = *a;
        x.iter_mut().zip(d).for_each(|(x, d)| *x += s * d);
        let xx = norm2(&x);
        if xx == 0.0 {
            continue;
        }
        let along2 = dot(d, &x).powi(2) / xx;
        sum += w * (along2 - (dd - along2) / (D - 1) as f64) * xx.powf(-0.5 * p as f64);
    }
    sum * (s1 - s0)
}

/// The pieces of [0, 1] on which x(s) = a + s·d lies beyond `r_c` from the origin (|x|² − r_c²,
/// a quadratic in s, is positive outside its two roots), each further cut where x passes
/// closest to the origin, so that the radial direction turns smoothly within every piece.
fn outside_pieces<const D: usize>(a: &Vector<D>, d: &Vector<D>, r_c: f64) -> Vec<(f64, f64)> {
    let (qa, qb, qc) = (norm2(d), 2.0 * dot(a, d), norm2(a) - r_c * r_c);
    let disc = qb * qb - 4.0 * qa * qc;
    let mut pieces = if disc <= 0.0 {
        vec![(0.0, 1.0)]
    } else {
        let (s1, s2) = (
            (-qb - disc.sqrt()) / (2.0 * qa),
            (-qb + disc.sqrt()) / (2.0 * qa),
        );
        let mut p = vec![];
        if s1 > 0.0 {
            p.push((0.0, s1.min(1.0)));
        }
        if s2 < 1.0 {
            p.push((s2.max(0.0), 1.0));
        }
        p
    };
    let closest = -qb / (2.0 * qa);
    if closest > 0.0 && closest < 1.0 {
        pieces = pieces
            .into_iter()
            .flat_map(|(s0, s1)| {
                if s0 < closest && closest < s1 {
                    vec![(s0, closest), (closest, s1)]
                } else {
                    vec![(s0, s1)]
                }
            })
            .collect();
    }
    pieces.retain(|(s0, s1)| s1 > s0);
    pieces
}

/// The two readings of [`drop_pressure_tensor`] with each pair's share of ∫ P dV laid along the
/// segment between its particles (the Irving–Kirkwood contour) instead of split between its two
/// ends: a pair's anisotropy is read along the radial direction at each point of its segment,
/// and for P_N(r_c) weighed there by r^{−D} over the part of the segment beyond `r_c`. The
/// contour's tensor is the one whose divergence is the momentum balance, so that the relation
/// [`normal_pressure_at`] uses holds for it exactly; a pair's ends, split half and half, put
/// its share off where the drop's radial direction and r^{−D} are read by about (separation /
/// R)², a few per cent across the surface of a drop a few supports wide. The kinetic part stays
/// at the particles. Returns (σ = ∫ (P_N − P_T) dV / S(`r_eq`), P_N(`r_c`)).
pub fn contour_readings<const D: usize>(
    drop: &DropParticles<D>,
    r_eq: f64,
    r_c: f64,
    pair: impl Fn(usize, usize, f64) -> f64,
) -> (f64, f64) {
    let pos = drop.pos;
    let (mut total, mut weighed) = (0.0, 0.0);
    for i in 0..pos.len() {
        if let Some((len, _, kinetic)) = drop.radial(i) {
            total += kinetic;
            if len > r_c {
                weighed += kinetic / len.powi(D as i32);
            }
        }
        drop.grid.for_each_within(&pos[i], drop.h, |j, r| {
            let j = j as usize;
            if j <= i || r <= 0.0 {
                return;
            }
            let g = pair(i, j, r);
            // the segment from particle j (s = 0) to particle i (s = 1)
            let a = sub(&pos[j], &drop.centre);
            let d = sub(&pos[i], &pos[j]);
            for piece in outside_pieces(&a, &d, 0.0) {
                total += g * along_segment(&a, &d, piece, 0);
            }
            for piece in outside_pieces(&a, &d, r_c) {
                weighed += g * along_segment(&a, &d, piece, D as i32);
            }
        });
    }
    (
        total / drop_surface(D, r_eq),
        normal_pressure_of::<D>(weighed),
    )
}

/// A free drop's two readings of its pressure tensor: σ (N/m) over its surface and the
/// normal pressure at half its radius (Pa) ([`drop_pressure_tensor`]), each with the pairs'
/// shares at their particles and along their segments ([`contour_readings`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TensorReading {
    /// ∫ (P_N − P_T) dV / S, S the surface of the equivalent radius
    pub sigma: f64,
    /// P_N(R/2) from the anisotropy outside R/2 ([`normal_pressure_at`])
    pub p_normal_half: f64,
    /// σ with the pairs' shares along their segments
    pub sigma_contour: f64,
    /// P_N(R/2) with the pairs' shares along their segments
    pub p_normal_half_contour: f64,
}

/// The pressure tensor of a free drop of equivalent radius `r_eq`, read as σ (the integral
/// over the surface 2πR or 4πR²) and as the normal pressure at R/2: the pressure force of the
/// SPH momentum equation (thesis eq. 3.22) and the fluid–fluid pair force
/// (the solver's own pair scalar [`pair_scalar`] times m: gᵢⱼ = −m² (Pᵢ/ρᵢ² + Pⱼ/ρⱼ²) W′(r)/r
/// − m k f(r/h)/r), and the agitation's momentum flux by the staggered velocity v(t − Δt/2),
/// as the centre's kinetic pressure. The thermostat's and the viscosity's pair forces are left
/// out: their virials average to zero in a steady drop (each is the time derivative of a
/// function of r). `grid` is a cell grid over the fluid with cells of at least the support.
pub fn drop_pressure_tensor<const D: usize>(
    sim: &Simulation<D>,
    grid: &CellGrid<D>,
    r_eq: f64,
) -> TensorReading {
    let f = &sim.fluid;
    let prm = &sim.params;
    let h = prm.kernel.h();
    let m = prm.m_fluid;
    let pair = |i: usize, j: usize, r: f64| {
        let coef = f.p[i] / (f.rho[i] * f.rho[i]) + f.p[j] / (f.rho[j] * f.rho[j]);
        let cohesion = prm.k_ff * prm.ff_profile.f(r / h);
        m * pair_scalar(m, coef, prm.kernel.dw_dr(r), 1.0, cohesion, r)
    };
    let drop = DropParticles {
        grid,
        pos: &f.pos,
        vel: &f.vel_half,
        m,
        centre: com(&f.pos),
        v_mean: com(&f.vel_half),
        h,
    };
    let shares = anisotropies(&drop, pair);
    let (sigma_contour, p_normal_half_contour) = contour_readings(&drop, r_eq, 0.5 * r_eq, pair);
    TensorReading {
        sigma: anisotropy_total(&shares) / drop_surface(D, r_eq),
        p_normal_half: normal_pressure_at::<D>(&shares, 0.5 * r_eq),
        sigma_contour,
        p_normal_half_contour,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles of mass `m` about the origin, their mean velocity zero, pairs within `h`.
    fn about_origin<'a, const D: usize>(
        grid: &'a CellGrid<D>,
        pos: &'a [[f64; D]],
        vel: &'a [[f64; D]],
        m: f64,
        h: f64,
    ) -> DropParticles<'a, D> {
        DropParticles {
            grid,
            pos,
            vel,
            m,
            centre: [0.0; D],
            v_mean: [0.0; D],
            h,
        }
    }

    /// N particles on a circle of `radius`, a support that reaches each one's two neighbours
    /// only, and a cell grid over them.
    fn ring(n: usize, radius: f64) -> (Vec<[f64; 2]>, f64, CellGrid<2>) {
        let pos: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect();
        let h = 1.5 * 2.0 * radius * (std::f64::consts::PI / n as f64).sin();
        let grid = CellGrid::build(&pos, h);
        (pos, h, grid)
    }

    /// A ring of N particles, each bonded to its two neighbours by a bond of tension T (force
    /// magnitude, attractive), is a line of tension T: the integral over S = 2πR gives
    /// σ = T (N/π) sin(π/N) cos(2π/N) → T (a chord's ends lie off its normal by π/N).
    /// Bonds along the radius instead push only the normal part: a pair on one ray at
    /// distance r with g reads g r² (both halves normal).
    #[test]
    fn a_ring_under_tension_has_that_tension() {
        let (n, radius, tension) = (720usize, 1e-3, 0.05);
        let (pos, h, grid) = ring(n, radius);
        let vel = vec![[0.0; 2]; n];
        let shares = anisotropies(&about_origin(&grid, &pos, &vel, 1.0, h), |_, _, r| {
            -tension / r
        });
        let sigma = anisotropy_total(&shares) / drop_surface(2, radius);
        let nf = n as f64;
        let expected = tension * nf / std::f64::consts::PI
            * (std::f64::consts::PI / nf).sin()
            * (2.0 * std::f64::consts::PI / nf).cos();
        assert!(
            (sigma - expected).abs() < 1e-12 * tension,
            "{sigma} {expected}"
        );
        assert!((sigma - tension).abs() < 1e-4 * tension, "{sigma}");
        // the ring's Laplace jump T/R inside it, nothing outside
        let inside = normal_pressure_at::<2>(&shares, 0.5 * radius);
        assert!(
            (inside - expected / radius).abs() < 1e-12 * tension / radius,
            "{inside}"
        );
        assert_eq!(normal_pressure_at::<2>(&shares, 1.01 * radius), 0.0);
        // a radial pair, and the kinetic part of radial and tangential motion
        let pos = vec![[1e-3, 0.0], [1.5e-3, 0.0]];
        let grid = CellGrid::build(&pos, 1e-3);
        let still = vec![[0.0; 2]; 2];
        let g = 3.0;
        let a = anisotropy_total(&anisotropies(
            &about_origin(&grid, &pos, &still, 1.0, 1e-3),
            |_, _, _| g,
        ));
        assert!((a - g * 0.25e-6).abs() < 1e-18, "{a}");
        let kinetic = |vel: &[[f64; 2]]| {
            anisotropy_total(&anisotropies(
                &about_origin(&grid, &pos, vel, 0.5, 1e-3),
                |_, _, _| 0.0,
            ))
        };
        let a = kinetic(&[[2.0, 0.0], [0.0, 0.0]]);
        assert!((a - 2.0).abs() < 1e-12, "radial: {a}");
        let a = kinetic(&[[0.0, 2.0], [0.0, 0.0]]);
        assert!((a + 2.0).abs() < 1e-12, "tangential: {a}");
    }

    /// In 3D the tangential part is the mean of the two tangential directions: a velocity
    /// along one tangent counts half against the normal.
    #[test]
    fn the_tangential_part_is_the_mean_over_the_tangent_plane() {
        let e = [0.0, 0.0, 1.0];
        assert!((anisotropy(&[0.0, 0.0, 2.0], &e) - 4.0).abs() < 1e-15);
        assert!((anisotropy(&[2.0, 0.0, 0.0], &e) + 2.0).abs() < 1e-15);
        // an isotropic set of directions has no anisotropy
        let iso: f64 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            .iter()
            .map(|a| anisotropy(a, &e))
            .sum();
        assert!(iso.abs() < 1e-15, "{iso}");
    }

    /// A shell of tension σ at radius R in 3D (its anisotropy σ·4πR² at R) holds 2σ/R inside,
    /// the 3D Laplace jump, whatever the radius r_c < R it is read at; an isotropic bulk
    /// (shares summing to zero at each radius) adds nothing.
    #[test]
    fn a_shell_holds_its_laplace_jump_inside() {
        let (sigma, r) = (0.07, 2e-3);
        let a = sigma * drop_surface(3, r);
        let mut shares = vec![(r, 0.25 * a), (r, 0.75 * a)];
        shares.extend([(0.8 * r, 1e-6), (0.8 * r, -1e-6)]);
        for r_c in [0.1 * r, 0.5 * r, 0.9 * r] {
            let p = normal_pressure_at::<3>(&shares, r_c);
            assert!(
                (p - 2.0 * sigma / r).abs() < 1e-12 * sigma / r,
                "{r_c}: {p}"
            );
        }
    }

    /// On the contour a ring of N bonds of tension T reads the pressure whose push on the
    /// circle through its vertices balances their inward pulls 2T sin(π/N): P_N = N T
    /// sin(π/N)/(π R) inside, where the bonds' ends read it cos(2π/N) lower; its σ is
    /// T (N/π)(2φ cos φ − sin φ), φ = π/N, the integral of the chord's anisotropy (both → T).
    #[test]
    fn on_the_contour_a_ring_holds_the_pressure_that_balances_its_vertices() {
        let (radius, tension) = (1e-3, 0.05);
        for n in [12usize, 720] {
            let (pos, h, grid) = ring(n, radius);
            let vel = vec![[0.0; 2]; n];
            let bond = |_: usize, _: usize, r: f64| -tension / r;
            let drop = about_origin(&grid, &pos, &vel, 1.0, h);
            let (sigma, inside) = contour_readings(&drop, radius, 0.5 * radius, bond);
            let (nf, phi) = (n as f64, std::f64::consts::PI / n as f64);
            let balance = nf * tension * phi.sin() / (std::f64::consts::PI * radius);
            assert!(
                (inside / balance - 1.0).abs() < 3e-9,
                "{n}: {inside} {balance}"
            );
            let expected =
                tension * nf / std::f64::consts::PI * (2.0 * phi * phi.cos() - phi.sin());
            assert!(
                (sigma / expected - 1.0).abs() < 1e-9,
                "{n}: {sigma} {expected}"
            );
            let ends = normal_pressure_at::<2>(&anisotropies(&drop, bond), 0.5 * radius);
            assert!(
                (ends / (balance * (2.0 * phi).cos()) - 1.0).abs() < 1e-12,
                "{n}: {ends}"
            );
        }
    }

    /// A pair along one ray: the contour weighs its anisotropy |d|² by r^{−D} over the part of
    /// the segment beyond r_c only, ∫ r^{−D} dr / |d| there; its σ share is the ends' g |d|².
    #[test]
    fn on_the_contour_a_radial_pair_counts_beyond_the_cut_only() {
        let pos = vec![[0.4, 0.0, 0.0], [0.6, 0.0, 0.0]];
        let grid = CellGrid::build(&pos, 1.0);
        let vel = vec![[0.0; 3]; 2];
        let g = 3.0;
        let drop = about_origin(&grid, &pos, &vel, 1.0, 1.0);
        let (sigma, p) = contour_readings(&drop, 1.0, 0.5, |_, _, _| g);
        // (D − 1)/(4π) · g |d|² · (1/|d|) ∫_{0.5}^{0.6} r^{−3} dr
        let expected = 2.0 / (4.0 * std::f64::consts::PI)
            * g
            * 0.2
            * 0.5
            * (0.5f64.powi(-2) - 0.6f64.powi(-2));
        assert!((p / expected - 1.0).abs() < 3e-9, "{p} {expected}");
        assert!(
            (sigma - g * 0.04 / drop_surface(3, 1.0)).abs() < 1e-15,
            "{sigma}"
        );
        let (_, beyond) = contour_readings(&drop, 1.0, 0.7, |_, _, _| g);
        assert_eq!(beyond, 0.0);
    }

    #[test]
    fn the_surface_is_the_drops_perimeter_or_area() {
        assert!((drop_surface(2, 1.0) - 2.0 * std::f64::consts::PI).abs() < 1e-15);
        assert!((drop_surface(3, 2.0) - 16.0 * std::f64::consts::PI).abs() < 1e-14);
    }
}
