//! Wet detection for wall particles (thesis §3.4.5): every wall particle starts non-wetted and
//! becomes wetted for good once a fluid particle comes close. "Close" has two readings:
//!
//! - [`WetRule::Cell`], the thesis's own: a fluid particle in the wall particle's cell of the
//!   h-grid or an adjacent one, i.e. anywhere up to 2h away along an axis. In practice this wets
//!   a band about two cells wide ahead of the contact line before any fluid arrives, so the
//!   non-wetted strength s_fn hardly ever acts and a drop spreads down the wall.
//! - [`WetRule::Distance`] (the default): a fluid particle within `wet_radius` (default 1.2Δx,
//!   just over the lattice spacing) of the wall particle, i.e. only where the liquid actually
//!   touches. With it the contact line is pinned by the weaker s_fn ahead of it, which is what
//!   lets a droplet be retained.

use serde::{Deserialize, Serialize};

/// Which fluid particles wet a wall particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WetRule {
    /// fluid in the same or an adjacent cell of the h-grid (the thesis's rule)
    Cell,
    /// fluid within the wet radius
    Distance,
}

/// The distance rule: wetted if a fluid particle is within `radius`.
#[inline]
pub fn wets_by_distance(r: f64, radius: f64) -> bool {
    r <= radius
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_rule() {
        assert!(wets_by_distance(1e-4, 1.2e-4));
        assert!(wets_by_distance(1.2e-4, 1.2e-4));
        assert!(!wets_by_distance(1.3e-4, 1.2e-4));
    }
}
