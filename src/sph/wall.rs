//! Wet detection for wall particles (thesis §3.4.5): every wall particle starts non-wetted and
//! becomes wetted for good once a fluid particle comes close. "Close" has three readings:
//!
//! - [`WetRule::Cell`], the thesis's own: a fluid particle in the wall particle's cell of the
//!   h-grid or an adjacent one, i.e. anywhere up to 2h away along an axis. In practice this wets
//!   a band about two cells wide ahead of the contact line before any fluid arrives, so the
//!   non-wetted strength s_fn hardly ever acts and a drop spreads down the wall.
//! - [`WetRule::Distance`] (the default): a fluid particle within `wet_radius` (default 1.2Δx,
//!   just over the lattice spacing) of the wall particle, i.e. only where the liquid actually
//!   touches. With it the contact line is pinned by the weaker s_fn ahead of it, which is what
//!   lets a droplet be retained.
//! - [`WetRule::Coverage`]: the fluid fills at least `wet_coverage` of what the wall leaves
//!   empty in the wall particle's summation density, (ρ − ρ_wall) ≥ φ (ρ₀ − ρ_wall), i.e. the
//!   liquid covers the wall there rather than reaching it with an edge particle. Under a
//!   contact line about half the support's fluid side is filled, so at φ above one half the
//!   advancing edge rests on dry wall until it has moved over it; the rule does not depend on
//!   how close a single agitated particle comes. It reads the face layer only (docs/physics.md,
//!   finding 25).
//!
//! The wall particles' pressure (`wall.pressure`) is either their own equation of state at
//! their summation density ([`WallPressure::Summation`], the thesis's dynamic boundary) or the
//! pressure of the fluid next to them ([`WallPressure::Extrapolated`], Adami et al. 2012):
//! P_w = Σᵢ (Pᵢ + ρᵢ g·(r_w − rᵢ)) Wᵢw / Σᵢ Wᵢw over the fluid neighbours, with ρ_w from the
//! inverted equation of state. A summation wall reads the lattice's density, about ρ₀ and so a
//! pressure near zero, while the fluid beside it holds the positive pressure that balances its
//! cohesion: such a wall pushes back less than fluid would, and strong adhesion pulls fluid
//! particles into it. An extrapolated wall pushes back as the fluid does. A zero wall pressure
//! ([`WallPressure::Zero`]) leaves the fluid's own Pᵢ/ρᵢ² term, the derivative of its Tait
//! energy at a summation density that counts the wall, so the fluid–wall forces conserve the
//! potential energy that a damped drop then minimises.

use serde::{Deserialize, Serialize};

/// Monaghan's (1994) repulsive boundary force per unit mass on a fluid particle at distance r
/// from the wall's face, along its normal: f(r) = D[(r₀/r)¹² − (r₀/r)⁴]/r for r < r₀, zero
/// beyond (`wall.boundary_d` = D in m²/s², `wall.boundary_r0_dx` = r₀/Δx). A hard wall that
/// does not depend on the wall particles' pressure, so the fluid is kept out without the
/// push that does not scale with the wettability (docs/physics.md, finding 13). A particle
/// at or behind the face feels the force of r = r₀/100.
pub fn boundary_acceleration(r: f64, r0: f64, d: f64) -> f64 {
    if r >= r0 {
        return 0.0;
    }
    let q = r0 / r.max(0.01 * r0);
    let q4 = q * q * q * q;
    d * (q4 * q4 * q4 - q4) / r.max(0.01 * r0)
}

/// How a wall particle's pressure is found (`wall.pressure`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallPressure {
    /// its own equation of state at its summation density (the thesis's)
    #[default]
    Summation,
    /// the kernel-weighted pressure of the fluid beside it, plus the hydrostatic term
    Extrapolated,
    /// none: the wall acts on the fluid only through the fluid's own pressure at its summation
    /// density (wall particles included), the pair and the boundary force, which all derive
    /// from one potential energy (docs/physics.md, finding 15)
    Zero,
}

/// The extrapolated wall pressure from the sums Σᵢ (Pᵢ + ρᵢ g·(r_w − rᵢ)) Wᵢw and Σᵢ Wᵢw.
#[inline]
pub fn extrapolated_pressure(weighted: f64, weights: f64) -> f64 {
    if weights > 0.0 {
        weighted / weights
    } else {
        0.0
    }
}

/// Which fluid particles wet a wall particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WetRule {
    /// fluid in the same or an adjacent cell of the h-grid (the thesis's rule)
    Cell,
    /// fluid within the wet radius
    Distance,
    /// fluid filling at least the wet coverage of the wall particle's empty density share
    Coverage,
}

/// The distance rule: wetted if a fluid particle is within `radius`.
#[inline]
pub fn wets_by_distance(r: f64, radius: f64) -> bool {
    r <= radius
}

/// The coverage rule: wetted when the fluid's share of the wall particle's summation density,
/// `fluid_share` = Σ_fluid m W, fills at least `phi` of what its wall share `wall_share` leaves
/// of ρ₀. The solver asks it of the face layer only (the layers below, whose fluid share is set
/// by the gap to the liquid more than by the liquid's cover, stay dry, as the distance rule at
/// radii short of the second layer leaves them); a particle whose wall share alone reaches ρ₀
/// is never wetted.
#[inline]
pub fn wets_by_coverage(fluid_share: f64, wall_share: f64, rho0: f64, phi: f64) -> bool {
    let empty = rho0 - wall_share;
    empty > 0.0 && fluid_share >= phi * empty
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Zero at and beyond r₀, repulsive and growing towards the face, the formula at r₀/2:
    /// D(2¹² − 2⁴)/(r₀/2).
    #[test]
    fn the_boundary_force_repels_inside_its_range_only() {
        let (r0, d) = (1e-4, 2.0);
        assert_eq!(boundary_acceleration(r0, r0, d), 0.0);
        assert_eq!(boundary_acceleration(2.0 * r0, r0, d), 0.0);
        let half = boundary_acceleration(0.5 * r0, r0, d);
        assert!((half / (d * (4096.0 - 16.0) / (0.5 * r0)) - 1.0).abs() < 1e-12);
        let (a, b) = (
            boundary_acceleration(0.9 * r0, r0, d),
            boundary_acceleration(0.8 * r0, r0, d),
        );
        assert!(0.0 < a && a < b && b < half);
        assert!(boundary_acceleration(-r0, r0, d).is_finite());
        assert_eq!(
            boundary_acceleration(-r0, r0, d),
            boundary_acceleration(0.0, r0, d)
        );
    }

    #[test]
    fn the_extrapolated_pressure_is_the_fluids_weighted_mean() {
        // two fluid neighbours at 100 and 300 Pa, weights 3 and 1
        assert_eq!(extrapolated_pressure(3.0 * 100.0 + 300.0, 4.0), 150.0);
        assert_eq!(extrapolated_pressure(0.0, 0.0), 0.0);
    }

    /// The face of the 2D W3 wall at 3Δx (four layers, m = 0.9757 ρ₀Δx²) has a wall share of
    /// 733.4 kg/m³: half its empty 266.6 wets it, less does not; a full wall share never wets.
    #[test]
    fn coverage_rule_reads_the_filled_fraction_of_the_face() {
        let (face, rho0) = (733.4, 1000.0);
        assert!(wets_by_coverage(0.5 * 266.6, face, rho0, 0.5));
        assert!(!wets_by_coverage(0.49 * 266.6, face, rho0, 0.5));
        assert!(wets_by_coverage(0.9 * 266.6, face, rho0, 0.9));
        assert!(!wets_by_coverage(0.8 * 266.6, face, rho0, 0.9));
        assert!(!wets_by_coverage(500.0, 1000.0, rho0, 0.05));
        assert!(!wets_by_coverage(500.0, 1000.1, rho0, 0.05));
    }

    #[test]
    fn distance_rule() {
        assert!(wets_by_distance(1e-4, 1.2e-4));
        assert!(wets_by_distance(1.2e-4, 1.2e-4));
        assert!(!wets_by_distance(1.3e-4, 1.2e-4));
    }
}
