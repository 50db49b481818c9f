//! Particle storage as structure-of-arrays.

use super::vector::Vector;

/// Fluid particles: positions, half-step velocities, accelerations, density, pressure.
#[derive(Clone, Debug, Default)]
pub struct Fluid<const D: usize> {
    /// r(t) (m)
    pub pos: Vec<Vector<D>>,
    /// v(t − Δt/2), the leapfrog's staggered velocity (m/s)
    pub vel_half: Vec<Vector<D>>,
    /// v(t) estimated as v(t − Δt/2) + a(t − Δt)Δt/2, used by the viscosity and diagnostics
    pub vel: Vec<Vector<D>>,
    /// a(t) (m/s²)
    pub acc: Vec<Vector<D>>,
    /// ρ (kg/m³)
    pub rho: Vec<f64>,
    /// P (Pa)
    pub p: Vec<f64>,
    /// P/ρ², the particle's share of the pressure term (m⁵/(kg s²))
    pub p_rho2: Vec<f64>,
    /// dρ/dt of the continuity equation (kg/(m³ s); continuity density only)
    pub drho: Vec<f64>,
    /// the velocity added to the positions' drift (m/s): particle shifting's and XSPH's
    pub shift: Vec<Vector<D>>,
}

impl<const D: usize> Fluid<D> {
    pub fn new(pos: Vec<Vector<D>>, vel: Vec<Vector<D>>) -> Self {
        let n = pos.len();
        assert_eq!(vel.len(), n);
        Self {
            pos,
            vel_half: vel.clone(),
            vel,
            acc: vec![[0.0; D]; n],
            rho: vec![0.0; n],
            p: vec![0.0; n],
            p_rho2: vec![0.0; n],
            drho: vec![0.0; n],
            shift: vec![[0.0; D]; n],
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// Fixed wall particles: they take part in density, pressure and every pair force but never
/// move (thesis §3.4.5). Only those within h of some fluid particle are updated each step.
#[derive(Clone, Debug, Default)]
pub struct Wall<const D: usize> {
    pub pos: Vec<Vector<D>>,
    /// The wall's own contribution to its density, Σ_wall m W, computed once (kg/m³).
    pub rho_wall: Vec<f64>,
    pub rho: Vec<f64>,
    pub p: Vec<f64>,
    /// P/ρ², the wall's share of the pressure term, computed once per step per particle
    /// instead of once per pair (m⁵/(kg s²)).
    pub p_rho2: Vec<f64>,
    /// Wetted for good once touched (thesis §3.4.5).
    pub wet: Vec<bool>,
    /// In the face layer, the one nearest the fluid (the largest x: the wall's normal is +x).
    pub face: Vec<bool>,
}

impl<const D: usize> Wall<D> {
    pub fn new(pos: Vec<Vector<D>>) -> Self {
        let n = pos.len();
        Self {
            pos,
            rho_wall: vec![0.0; n],
            rho: vec![0.0; n],
            p: vec![0.0; n],
            p_rho2: vec![0.0; n],
            wet: vec![false; n],
            face: vec![false; n],
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
