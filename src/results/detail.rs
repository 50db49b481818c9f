//! What the figures of one simulation need, as plain data saved beside its outcome: the angles
//! against time (thesis figures 4.15–4.19) and the end state's side view with the fitted
//! profile and its tangents at both contact points (figures 4.1–4.12). Written by whoever ran the
//! simulation, read by the report without simulating.

use serde::{Deserialize, Serialize};

/// A fitted tangent: the angle through the liquid and where it touches the wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tangent {
    pub deg: f64,
    pub err_deg: f64,
    /// contact point (x, up) on the wall plane (m)
    pub contact_m: [f64; 2],
}

/// One time-series sample of the angles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleSample {
    pub t_s: f64,
    #[serde(flatten)]
    pub angles: crate::results::Readings,
}

/// Everything the time and side-view figures of one simulation show.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detail {
    pub dim: usize,
    pub mass_mg: f64,
    /// gravity switches on here (s)
    pub t_gravity_s: f64,
    /// the reported angles are the mean over samples from here to the end (s)
    pub t_window_s: f64,
    pub t_end_s: f64,
    /// the wall's liquid-side plane (m)
    pub wall_x_m: f64,
    pub series: Vec<AngleSample>,
    /// the particles of the side view at the end (x, up) (m): all of them in 2D, the measured
    /// mid-plane slab in 3D
    pub side: Vec<[f64; 2]>,
    /// the tangents fitted to the end state (None when it could not be measured)
    pub receding: Option<Tangent>,
    pub advancing: Option<Tangent>,
    /// the drop-shape reader's fitted interface of the end state's mid-plane section, from
    /// the lower to the upper contact point (x, up) (m); empty for the circle reader
    #[serde(default)]
    pub profile: Vec<[f64; 2]>,
    /// the retent/moving fit behind the status (speed, its 95 % interval, the window), so a
    /// reader can audit a status near the threshold
    #[serde(default)]
    pub status_fit: Option<crate::results::status::StatusResult>,
}

impl Detail {
    /// The end point of a tangent drawn `length` (m) from its contact point into the droplet's
    /// outside: at the upper (receding) contact the liquid lies below the contact point, so the
    /// tangent makes θR with the downward wall direction; at the lower (advancing) one θA with
    /// the upward one.
    pub fn tangent_end(t: &Tangent, receding: bool, length: f64) -> [f64; 2] {
        let a = t.deg.to_radians();
        let along = if receding { -a.cos() } else { a.cos() };
        [
            t.contact_m[0] + length * a.sin(),
            t.contact_m[1] + length * along,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_point_through_the_liquid_side_angle() {
        let t = Tangent {
            deg: 30.0,
            err_deg: 0.0,
            contact_m: [0.0, 1.0],
        };
        // receding 30°: close to the wall, heading down
        let e = Detail::tangent_end(&t, true, 1.0);
        assert!((e[0] - 0.5).abs() < 1e-12 && (e[1] - (1.0 - 0.75f64.sqrt())).abs() < 1e-12);
        // advancing 120°: leaning over the wall below the contact point, heading down
        let t = Tangent { deg: 120.0, ..t };
        let e = Detail::tangent_end(&t, false, 1.0);
        assert!((e[0] - 0.75f64.sqrt()).abs() < 1e-12 && (e[1] - 0.5).abs() < 1e-12);
    }
}
