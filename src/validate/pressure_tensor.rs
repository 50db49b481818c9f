//! A free drop's surface tension from its pressure tensor (the virial, or Kirkwood–Buff, route):
//! the tension is the integral across the surface of the normal minus the tangential pressure,
//! σ = ∫ (P_N − P_T) dn, and over a drop of radius R, whose bulk is isotropic,
//! σ ≈ ∫_drop (P_N − P_T) dV / S with S = 2πR (2D, per unit depth) or 4πR² (3D).
//!
//! The Irving–Kirkwood tensor's volume integral needs no local volume: with the central pair
//! forces Fᵢⱼ = gᵢⱼ rᵢⱼ (rᵢⱼ = xᵢ − xⱼ) and the velocities uᵢ about the drop's mean,
//! ∫ P dV = Σ_{i<j} gᵢⱼ rᵢⱼ ⊗ rᵢⱼ + Σᵢ m uᵢ ⊗ uᵢ. Each pair's share is split between its two
//! particles and read along the radial direction êᵢ of each: the normal part (a·ê)², the
//! tangential (|a|² − (a·ê)²)/(D − 1). In a mechanically balanced drop this σ equals the slope
//! of the Laplace line (P = (D − 1)σ/R): a second estimate of the same tension, read at the
//! surface where the Laplace fit reads the centre, and from one drop.

use super::*;
use crate::sph::momentum::pair_scalar;
use crate::sph::vector::{dot, norm2, sub};

/// Normal minus tangential part of the tensor a ⊗ a along the unit vector `e`:
/// (a·e)² − (|a|² − (a·e)²)/(D − 1).
fn anisotropy<const D: usize>(a: &Vector<D>, e: &Vector<D>) -> f64 {
    let along = dot(a, e);
    along * along - (norm2(a) - along * along) / (D - 1) as f64
}

/// ∫ (P_N − P_T) dV about `centre` (Pa·m³ in 3D, Pa·m² per unit depth in 2D) of particles at
/// `pos` of mass `m` moving at `vel` about `v_mean`, whose pairs within `h` push each other
/// with gᵢⱼ rᵢⱼ, g = `pair(i, j, r)` (negative for attraction). A particle at the centre
/// itself has no radial direction and is left out.
#[allow(clippy::too_many_arguments)]
pub fn anisotropy_integral<const D: usize>(
    grid: &CellGrid<D>,
    pos: &[Vector<D>],
    vel: &[Vector<D>],
    m: f64,
    centre: &Vector<D>,
    v_mean: &Vector<D>,
    h: f64,
    pair: impl Fn(usize, usize, f64) -> f64,
) -> f64 {
    let mut total = 0.0;
    for i in 0..pos.len() {
        let mut e = sub(&pos[i], centre);
        let len = norm2(&e).sqrt();
        if len < 1e-12 * h {
            continue;
        }
        e.iter_mut().for_each(|x| *x /= len);
        total += m * anisotropy(&sub(&vel[i], v_mean), &e);
        grid.for_each_within(&pos[i], h, |j, r| {
            let j = j as usize;
            if j != i && r > 0.0 {
                total += 0.5 * pair(i, j, r) * anisotropy(&sub(&pos[i], &pos[j]), &e);
            }
        });
    }
    total
}

/// The surface over which a drop of radius `r` spreads its tension: 2πR (2D), 4πR² (3D).
pub fn drop_surface(dim: usize, r: f64) -> f64 {
    if dim == 3 {
        4.0 * std::f64::consts::PI * r * r
    } else {
        2.0 * std::f64::consts::PI * r
    }
}

/// σ (N/m) of a free drop of equivalent radius `r_eq` from its pressure tensor: the pressure
/// force of the SPH momentum equation (thesis eq. 3.22) and the fluid–fluid pair force
/// (the solver's own pair scalar [`pair_scalar`] times m: gᵢⱼ = −m² (Pᵢ/ρᵢ² + Pⱼ/ρⱼ²) W′(r)/r
/// − m k f(r/h)/r), and the agitation's momentum flux by the staggered velocity v(t − Δt/2),
/// as the centre's kinetic pressure. The thermostat's and the viscosity's pair forces are left
/// out: their virials average to zero in a steady drop (each is the time derivative of a
/// function of r). `grid` is a cell grid over the fluid with cells of at least the support.
pub fn drop_sigma_virial<const D: usize>(
    sim: &Simulation<D>,
    grid: &CellGrid<D>,
    r_eq: f64,
) -> f64 {
    let f = &sim.fluid;
    let prm = &sim.params;
    let h = prm.kernel.h();
    let m = prm.m_fluid;
    let pair = |i: usize, j: usize, r: f64| {
        let coef = f.p[i] / (f.rho[i] * f.rho[i]) + f.p[j] / (f.rho[j] * f.rho[j]);
        let cohesion = prm.k_ff * prm.ff_profile.f(r / h);
        m * pair_scalar(m, coef, prm.kernel.dw_dr(r), 1.0, cohesion, r)
    };
    let integral = anisotropy_integral(
        grid,
        &f.pos,
        &f.vel_half,
        m,
        &com(&f.pos),
        &com(&f.vel_half),
        h,
        pair,
    );
    integral / drop_surface(D, r_eq)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring of N particles, each bonded to its two neighbours by a bond of tension T (force
    /// magnitude, attractive), is a line of tension T: the integral over S = 2πR gives
    /// σ = T (N/π) sin(π/N) cos(2π/N) → T (a chord's ends lie off its normal by π/N).
    /// Bonds along the radius instead push only the normal part: a pair on one ray at
    /// distance r with g reads g r² (both halves normal).
    #[test]
    fn a_ring_under_tension_has_that_tension() {
        let (n, radius, tension) = (720usize, 1e-3, 0.05);
        let pos: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect();
        let chord = 2.0 * radius * (std::f64::consts::PI / n as f64).sin();
        let h = 1.5 * chord;
        let grid = CellGrid::build(&pos, h);
        let vel = vec![[0.0; 2]; n];
        let integral = anisotropy_integral(
            &grid,
            &pos,
            &vel,
            1.0,
            &[0.0, 0.0],
            &[0.0, 0.0],
            h,
            |_, _, r| -tension / r,
        );
        let sigma = integral / drop_surface(2, radius);
        let nf = n as f64;
        let expected = tension * nf / std::f64::consts::PI
            * (std::f64::consts::PI / nf).sin()
            * (2.0 * std::f64::consts::PI / nf).cos();
        assert!(
            (sigma - expected).abs() < 1e-12 * tension,
            "{sigma} {expected}"
        );
        assert!((sigma - tension).abs() < 1e-4 * tension, "{sigma}");
        // a radial pair, and the kinetic part of radial and tangential motion
        let pos = vec![[1e-3, 0.0], [1.5e-3, 0.0]];
        let grid = CellGrid::build(&pos, 1e-3);
        let still = vec![[0.0; 2]; 2];
        let g = 3.0;
        let a = anisotropy_integral(
            &grid,
            &pos,
            &still,
            1.0,
            &[0.0; 2],
            &[0.0; 2],
            1e-3,
            |_, _, _| g,
        );
        assert!((a - g * 0.25e-6).abs() < 1e-18, "{a}");
        let kinetic = |vel: &[[f64; 2]]| {
            anisotropy_integral(
                &grid,
                &pos,
                vel,
                0.5,
                &[0.0; 2],
                &[0.0; 2],
                1e-3,
                |_, _, _| 0.0,
            )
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

    #[test]
    fn the_surface_is_the_drops_perimeter_or_area() {
        assert!((drop_surface(2, 1.0) - 2.0 * std::f64::consts::PI).abs() < 1e-15);
        assert!((drop_surface(3, 2.0) - 16.0 * std::f64::consts::PI).abs() < 1e-14);
    }
}
