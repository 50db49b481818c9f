//! The run loop: one explicit step is neighbours → wet update → density (fluid, then the
//! wall particles that fluid can see) → pressure → forces → integrate, then the blow-up checks.
//!
//! The [`Plan`] is fixed when the simulation is built from its parameters: a term whose
//! coefficients are zero is compiled out of the pair loop (const generics), there is no wall
//! code without wall particles, and gravity is not applied before `t_gravity`.

use super::density::{DensityKind, continuity_rate, delta_diffusion, lane_sum};
use super::eos::Tait;
use super::integrate;
use super::kernel::{Kernel, KernelChoice};
use super::lane_forces::{LaneInputs, LaneTerms};
use super::momentum::pair_scalar;
use super::neighbours::{CHUNK, CellGrid, PairList, grow};
use super::pairwise::{PairProfile, ProfileFn};
use super::particles::{Fluid, Wall};
use super::thermostat::{Thermostat, pair_noise};
use super::vector::{Vector, axpy, dot, is_finite, norm2, sub};
use super::viscosity::Monaghan;
use super::wall::{
    WallPressure, WetRule, extrapolated_pressure, wets_by_coverage, wets_by_distance,
};
pub use crate::results::simulation::{Cause, Instability, Plan};
use rayon::prelude::*;

/// Everything the solver needs, in SI units, already resolved from the configuration.
#[derive(Clone, Debug)]
pub struct Params<const D: usize> {
    pub kernel: KernelChoice<D>,
    pub eos: Tait,
    pub visc: Monaghan,
    /// the viscosity until `visc_start_until` (s) (`sph.nu_start`), `visc` after
    pub visc_start: Monaghan,
    pub visc_start_until: f64,
    /// the pairwise force's profiles: fluid–fluid and fluid–wall
    pub ff_profile: PairProfile,
    pub fw_profile: PairProfile,
    /// the fluid–wall pair force's support over h, β ∈ [0.25, 1] (`surface.fw_support`): the
    /// profile is read at q = r/(βh)
    pub fw_support: f64,
    /// Per-pair acceleration coefficients (m/s²) of the pairwise force: fluid–fluid,
    /// fluid–wetted wall, fluid–non-wetted wall (scale·s/m, see [`super::pairwise::SUnit`]).
    pub k_ff: f64,
    pub k_fw: f64,
    pub k_fn: f64,
    /// particle masses (kg, or kg/m per unit depth in 2D)
    pub m_fluid: f64,
    pub m_wall: f64,
    /// gravity vector (m/s²), switched on at `t_gravity` (s)
    pub gravity: Vector<D>,
    pub t_gravity: f64,
    /// gravity rises linearly over this time from `t_gravity` (s; 0 = switched on)
    pub gravity_ramp: f64,
    /// the damped start: until this time (s) the velocities decay with time constant
    /// `relax_tau` (s) ([`integrate::damp`]); 0 = none
    pub relax_until: f64,
    pub relax_tau: f64,
    /// summation or continuity density, and the δ-SPH coefficient of the latter
    pub density: DensityKind,
    pub delta: f64,
    /// particle shifting coefficient A (0 = none; see [`super::shifting`])
    pub shifting: f64,
    /// XSPH coefficient ε (0 = none; see [`super::xsph`])
    pub xsph: f64,
    /// the pairwise (DPD) thermostat on the fluid pairs (None = none; see [`super::thermostat`])
    pub thermostat: Option<Thermostat>,
    pub wet_rule: WetRule,
    /// wet radius of the distance rule (m)
    pub wet_radius: f64,
    /// the coverage rule's filled fraction φ ([`super::wall::wets_by_coverage`])
    pub wet_coverage: f64,
    /// clamp wall pressures at zero (see `WallConfig::clamp_negative_pressure`)
    pub wall_pressure_floor: bool,
    /// the wall's own pressure or the fluid's extrapolated ([`super::wall`])
    pub wall_pressure: super::wall::WallPressure,
    /// factors on the wall's pressure push: wetted and non-wetted wall particles (1 and 1: the
    /// thesis's; s_fw/s_ff and s_fn/s_ff with `wall.scaled_push`)
    pub push_fw: f64,
    pub push_fn: f64,
    /// the wall particles' mass in the fluid's summation density: m_wall, or 0 when the
    /// wall does not count in it (`wall.in_density = false`)
    pub m_wall_density: f64,
    /// Monaghan's boundary force on the wall's face x = 0: (r₀, D) (`wall.boundary_*`)
    pub boundary: Option<(f64, f64)>,
    /// a free-slip wall: no viscous fluid–wall term (`wall.slip`)
    pub wall_slip: bool,
    /// the fluid–wall profile's repulsive part at k_ff (`surface.fw_fixed_core`)
    pub fw_fixed_core: bool,
    /// clamp the fluid's pressure at zero (`sph.clamp_negative_pressure`)
    pub fluid_pressure_floor: bool,
    /// the summation density's kernel sums in list order (`sph.exact_sums`), else in lanes
    /// ([`super::density::lane_sum`])
    pub exact_sums: bool,
    /// the fluid–fluid forces summed in four lanes with gᵢⱼ evaluated inside the sum
    /// (`sph.lane_forces`, [`super::lane_forces`]; the thesis's numerics only), else stored
    /// once per pair and added in list order
    pub lane_forces: bool,
    /// Verlet skin as a fraction of h (0 = search every step)
    pub skin: f64,
    /// fixed time step, or the upper bound of the adaptive one (s)
    pub dt: f64,
    pub adaptive_dt: bool,
    /// CFL coefficients of the acoustic and the force limit (0.25 in the thesis)
    pub cfl_sound: f64,
    pub cfl_force: f64,
    pub limits: Limits<D>,
}

impl<const D: usize> Params<D> {
    /// The viscosity acting at time `t`: the start's until `visc_start_until`, then `visc`.
    #[inline]
    pub fn visc_at(&self, t: f64) -> Monaghan {
        if t < self.visc_start_until {
            self.visc_start
        } else {
            self.visc
        }
    }
}

/// What counts as a blown-up run, and where the wall ends.
#[derive(Clone, Debug)]
pub struct Limits<const D: usize> {
    /// largest allowed ρ/ρ₀ − 1 (compression; a free surface reads low densities by design)
    pub max_compression: f64,
    /// the box a fluid particle must stay in (m)
    pub domain_lo: Vector<D>,
    pub domain_hi: Vector<D>,
    /// a fluid particle with x below this has crossed into the wall (m)
    pub wall_cross_x: Option<f64>,
    /// the lower end of the wall along the last axis: a fluid particle below it ends the run
    /// normally (the droplet has slid off the modelled wall)
    pub wall_end: Option<f64>,
}

/// The phases of a step ([`Simulation::run_phase`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// cell grid and Verlet candidate lists (done only when a particle moved skin/2)
    Neighbours,
    /// this step's pairs within h, filtered from the candidates
    Pairs,
    /// summation density and pressure (fluid, and the wall from the fluid–wall pairs)
    Density,
    /// pressure, viscosity and pairwise forces, fluid and wall, and gravity once it is on
    Forces,
    /// the leapfrog's kick and drift
    Integrate,
}

/// What a completed step reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepEvent {
    Continue,
    /// the droplet reached the lower end of the wall: the run ends here, stable
    ReachedWallEnd,
}

/// One chunk's scratch for the pair passes: the inputs of its fluid–fluid pairs (i, j > i)
/// gathered contiguous and their scalars, the kernel values of the density pass, and the
/// fluid–wall pairs' inputs and scalars.
#[derive(Clone, Debug, Default)]
struct PairScratch {
    /// pairs gathered (the buffers may be longer)
    n: usize,
    r: Vec<f64>,
    /// Pᵢ/ρᵢ² + Pⱼ/ρⱼ², replaced by gᵢⱼ
    coef: Vec<f64>,
    /// vᵢⱼ·rᵢⱼ (viscosity or thermostat) and ρᵢ + ρⱼ (viscosity only)
    vr: Vec<f64>,
    rho_sum: Vec<f64>,
    /// the thermostat's pair noise ξᵢⱼ ([`super::thermostat::pair_noise`])
    xi: Vec<f64>,
    /// the kernel values of the chunk's fluid–fluid and fluid–wall pairs (density pass)
    w_ff: Vec<f64>,
    w_fw: Vec<f64>,
    /// the fluid–wall pairs' inputs in the chunk's list order ([`WallPairs::scalars`]):
    /// Pᵢ/ρᵢ² + Pⱼ/ρⱼ² (then gᵢⱼ), vᵢ·rᵢⱼ, ρᵢ + ρⱼ, the push factor and the strength of the
    /// wall particle's wet state
    fw_coef: Vec<f64>,
    fw_vr: Vec<f64>,
    fw_rho_sum: Vec<f64>,
    fw_push: Vec<f64>,
    fw_k: Vec<f64>,
}

/// W(r) of every distance in `rs`, into `buf` (grown to fit): a loop over contiguous inputs
/// without branches, which the compiler vectorises.
#[inline(always)]
fn kernel_values<'a, const D: usize, K: Kernel<D>>(
    k: K,
    rs: &[f64],
    buf: &'a mut Vec<f64>,
) -> &'a [f64] {
    grow(buf, rs.len());
    let out = &mut buf[..rs.len()];
    super::lanes::wide(|| {
        for (w, &r) in out.iter_mut().zip(rs) {
            *w = k.w(r);
        }
    });
    out
}

impl PairScratch {
    fn gather<const D: usize, const VISC: bool>(
        &mut self,
        c: usize,
        ff: &super::neighbours::PairChunk,
        fluid: &Fluid<D>,
    ) {
        let (pos, vel, rho, p_rho2) = (&fluid.pos, &fluid.vel, &fluid.rho, &fluid.p_rho2);
        // the buffers only grow: refilling them each step would cost a memset per pass
        let up = ff.upper();
        let n = up.len();
        self.n = n;
        grow(&mut self.r, n);
        grow(&mut self.coef, n);
        let base = c * CHUNK;
        for ((r, coef), &[e, k]) in self.r.iter_mut().zip(&mut self.coef).zip(up) {
            let (i, e) = (base + k as usize, e as usize);
            *r = ff.r[e];
            *coef = p_rho2[i] + p_rho2[ff.j[e] as usize];
        }
        if VISC {
            grow(&mut self.vr, n);
            grow(&mut self.rho_sum, n);
            for ((vr, rho_sum), &[e, k]) in self.vr.iter_mut().zip(&mut self.rho_sum).zip(up) {
                let (i, j) = (base + k as usize, ff.j[e as usize] as usize);
                *vr = dot(&sub(&vel[i], &vel[j]), &sub(&pos[i], &pos[j]));
                *rho_sum = rho[i] + rho[j];
            }
        }
    }
}

impl PairScratch {
    /// Adds the thermostat's pair term to the gathered pairs' gᵢⱼ: each pair's noise (and,
    /// without the viscosity's gather, its vᵢⱼ·rᵢⱼ) into the scratch, then the terms in one
    /// vectorised loop ([`Thermostat::add_pair_scalars`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn thermostat<const D: usize, const VISC: bool>(
        &mut self,
        t: &Thermostat,
        c: usize,
        ff: &super::neighbours::PairChunk,
        fluid: &Fluid<D>,
        step: u64,
        inv_h: f64,
        inv_sqrt_dt: f64,
    ) {
        let (pos, vel) = (&fluid.pos, &fluid.vel);
        let (up, n, base) = (ff.upper(), self.n, c * CHUNK);
        grow(&mut self.xi, n);
        for (xi, &[e, k]) in self.xi.iter_mut().zip(up) {
            *xi = pair_noise(t.seed, step, base + k as usize, ff.j[e as usize] as usize);
        }
        if !VISC {
            grow(&mut self.vr, n);
            for (vr, &[e, k]) in self.vr.iter_mut().zip(up) {
                let (i, j) = (base + k as usize, ff.j[e as usize] as usize);
                *vr = dot(&sub(&vel[i], &vel[j]), &sub(&pos[i], &pos[j]));
            }
        }
        let (g, vr, r, xi) = (&mut self.coef[..n], &self.vr, &self.r, &self.xi);
        super::lanes::wide(|| t.add_pair_scalars(g, vr, r, xi, inv_h, inv_sqrt_dt));
    }
}

/// The coefficients of the fluid–fluid pair scalar gᵢⱼ.
struct PairTerms<const D: usize, K: Kernel<D>> {
    kernel: K,
    visc: Monaghan,
    m: f64,
    k_ff: f64,
    inv_h: f64,
}

impl<const D: usize, K: Kernel<D>> PairTerms<D, K> {
    /// gᵢⱼ of every gathered pair ([`pair_scalar`], eq. 3.22, with s_ff): a loop over
    /// contiguous inputs without branches, which the compiler vectorises.
    fn scalars<P: ProfileFn, const VISC: bool, const COHESION: bool>(
        &self,
        sc: &mut PairScratch,
        profile: P,
    ) {
        let n = sc.n;
        let (r, coef) = (&sc.r[..n], &mut sc.coef[..n]);
        let (vr, rho_sum) = if VISC {
            (&sc.vr[..n], &sc.rho_sum[..n])
        } else {
            (&[][..], &[][..])
        };
        for e in 0..n {
            let r = r[e];
            let mut c = coef[e];
            if VISC {
                c += self.visc.pi_of_sum(vr[e], r * r, rho_sum[e]);
            }
            let pair = if COHESION {
                self.k_ff * profile.f(r * self.inv_h)
            } else {
                0.0
            };
            coef[e] = pair_scalar(self.m, c, self.kernel.dw_dr(r), 1.0, pair, r);
        }
    }
}

/// A running simulation.
pub struct Simulation<const D: usize> {
    pub params: Params<D>,
    pub plan: Plan,
    pub fluid: Fluid<D>,
    pub wall: Wall<D>,
    fluid_grid: CellGrid<D>,
    wall_grid: CellGrid<D>,
    /// Verlet candidates within h + skin, and this step's pairs within h
    ff_cand: PairList,
    fw_cand: PairList,
    ff: PairList,
    fw: PairList,
    /// positions at the last candidate build
    pos_at_build: Vec<Vector<D>>,
    rebuilds: u64,
    scratch: Vec<PairScratch>,
    /// gᵢⱼ of the fluid–fluid pairs (j > i) by their slot in the candidate list, all chunks
    /// in one array ([`super::neighbours::PairChunk::upper_slot`])
    g: Vec<f64>,
    /// wall particles within h of a fluid particle this step, in order of first appearance
    active_wall: Vec<u32>,
    /// the wall-density pass in which each wall particle was last found active
    wall_seen: Vec<u64>,
    /// per wall particle: Σ (Pᵢ + ρᵢ g·r) W and Σ W of the extrapolated pressure
    wall_weight: Vec<(f64, f64)>,
    wall_pass: u64,
    t: f64,
    step: u64,
    dt: f64,
    max_acc: f64,
}

impl<const D: usize> Simulation<D> {
    /// Set up particles, compute a(0) and the staggered start v(−Δt/2) = v₀ − a₀Δt/2.
    pub fn new(
        params: Params<D>,
        fluid_pos: Vec<Vector<D>>,
        fluid_vel: Vec<Vector<D>>,
        wall_pos: Vec<Vector<D>>,
    ) -> Result<Self, Instability> {
        let h = params.kernel.h();
        let plan = Plan {
            viscosity: params.visc.is_active() || params.visc_start_until > 0.0,
            cohesion: params.k_ff != 0.0,
            wall: !wall_pos.is_empty(),
            adhesion: !wall_pos.is_empty() && (params.k_fw != 0.0 || params.k_fn != 0.0),
            continuity: params.density == DensityKind::Continuity,
            shifting: params.shifting > 0.0,
            xsph: params.xsph > 0.0,
            thermostat: params.thermostat.is_some(),
        };
        let mut wall = Wall::new(wall_pos);
        let wall_grid = CellGrid::build(&wall.pos, h * (1.0 + params.skin));
        // The wall's own density contribution (self included) never changes: computed once.
        let rho_wall: Vec<f64> = wall
            .pos
            .par_iter()
            .map(|p| {
                let mut s = 0.0;
                wall_grid.for_each_within(p, h, |_, r| s += params.kernel.w(r));
                params.m_wall * s
            })
            .collect();
        wall.rho.clone_from(&rho_wall);
        wall.p = wall.rho.iter().map(|&r| params.eos.pressure(r)).collect();
        wall.p_rho2 = wall
            .p
            .iter()
            .zip(&wall.rho)
            .map(|(p, r)| p / (r * r))
            .collect();
        wall.rho_wall = rho_wall;
        // layers lie at least h/4 apart, so a hundredth of h separates the face from the next
        let face_x = wall
            .pos
            .iter()
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max);
        wall.face = wall.pos.iter().map(|p| p[0] > face_x - 0.01 * h).collect();
        let dt = params.dt;
        let mut sim = Self {
            fluid: Fluid::new(fluid_pos, fluid_vel),
            wall,
            fluid_grid: CellGrid::default(),
            wall_grid,
            ff_cand: PairList::default(),
            fw_cand: PairList::default(),
            ff: PairList::default(),
            fw: PairList::default(),
            pos_at_build: Vec::new(),
            rebuilds: 0,
            scratch: Vec::new(),
            g: Vec::new(),
            active_wall: Vec::new(),
            wall_seen: Vec::new(),
            wall_weight: Vec::new(),
            wall_pass: 0,
            plan,
            params,
            t: 0.0,
            step: 0,
            dt,
            max_acc: 0.0,
        };
        sim.check_domain()?;
        sim.accelerations();
        sim.check()?;
        if sim.params.adaptive_dt {
            sim.dt = sim.stable_dt();
        }
        integrate::start(
            &mut sim.fluid.vel_half,
            &sim.fluid.vel,
            &sim.fluid.acc,
            sim.dt,
        );
        Ok(sim)
    }

    /// Simulated time t (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// The step size Δt used by the last step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Largest |aᵢ| at the current time (m/s²).
    pub fn max_acceleration(&self) -> f64 {
        self.max_acc
    }

    /// Neighbour pairs found this step: (fluid–fluid, fluid–wall).
    pub fn pair_counts(&self) -> (usize, usize) {
        (self.ff.len(), self.fw.len())
    }

    /// Which wall particles fluid could see this step.
    pub fn active_wall_mask(&self) -> Vec<bool> {
        let mut m = vec![false; self.wall.len()];
        for &j in &self.active_wall {
            m[j as usize] = true;
        }
        m
    }

    /// Wall particles that fluid could see this step.
    pub fn active_wall_count(&self) -> usize {
        self.active_wall.len()
    }

    /// The largest stable step by both CFL limits, capped by the configured Δt.
    pub fn stable_dt(&self) -> f64 {
        let p = &self.params;
        let h = p.kernel.h();
        let limit = integrate::dt_sound(h, p.eos.c, p.cfl_sound).min(integrate::dt_force(
            h,
            self.max_acc,
            p.cfl_force,
        ));
        limit.min(p.dt)
    }

    /// Advance one step.
    pub fn step(&mut self) -> Result<StepEvent, Instability> {
        let dt_prev = self.dt;
        if self.params.adaptive_dt {
            self.dt = self.stable_dt();
        }
        let kick = 0.5 * (dt_prev + self.dt);
        if self.t < self.params.relax_until {
            integrate::damp(
                &mut self.fluid.vel_half,
                (-self.dt / self.params.relax_tau).exp(),
            );
        }
        integrate::kick_drift(
            &mut self.fluid.pos,
            &mut self.fluid.vel_half,
            &self.fluid.acc,
            kick,
            self.dt,
        );
        if self.plan.continuity {
            for (rho, drho) in self.fluid.rho.iter_mut().zip(&self.fluid.drho) {
                *rho += self.dt * drho;
            }
        }
        if self.plan.shifting || self.plan.xsph {
            for (p, u) in self.fluid.pos.iter_mut().zip(&self.fluid.shift) {
                axpy(p, self.dt, u);
            }
        }
        self.step += 1;
        // a fixed step keeps t = nΔt exact instead of accumulating round-off
        self.t = if self.params.adaptive_dt {
            self.t + self.dt
        } else {
            self.step as f64 * self.dt
        };
        if let Some(end) = self.params.limits.wall_end
            && self.fluid.pos.iter().any(|p| p[D - 1] < end)
        {
            return Ok(StepEvent::ReachedWallEnd);
        }
        self.check_domain()?;
        integrate::synchronise(
            &mut self.fluid.vel,
            &self.fluid.vel_half,
            &self.fluid.acc,
            self.dt,
        );
        self.accelerations();
        self.check()?;
        Ok(StepEvent::Continue)
    }

    fn unstable(&self, i: usize, cause: Cause) -> Instability {
        Instability {
            step: self.step,
            time_s: self.t,
            cause,
            particle: i,
            position_m: self.fluid.pos[i].to_vec(),
        }
    }

    /// Positions must be finite and inside the domain before the grid is built over them.
    fn check_domain(&self) -> Result<(), Instability> {
        let lim = &self.params.limits;
        for (i, p) in self.fluid.pos.iter().enumerate() {
            if !is_finite(p) {
                return Err(self.unstable(i, Cause::NonFinite));
            }
            if let Some(x) = lim.wall_cross_x
                && p[0] < x
            {
                return Err(self.unstable(i, Cause::CrossedWall));
            }
            if (0..D).any(|d| p[d] < lim.domain_lo[d] || p[d] > lim.domain_hi[d]) {
                return Err(self.unstable(i, Cause::LeftDomain));
            }
        }
        Ok(())
    }

    /// Densities and accelerations must be finite, compression bounded.
    fn check(&mut self) -> Result<(), Instability> {
        let rho0 = self.params.eos.rho0;
        let limit = self.params.limits.max_compression;
        let mut max_a2: f64 = 0.0;
        for i in 0..self.fluid.len() {
            let a = &self.fluid.acc[i];
            let rho = self.fluid.rho[i];
            if !is_finite(a) || !rho.is_finite() {
                return Err(self.unstable(i, Cause::NonFinite));
            }
            let e = rho / rho0 - 1.0;
            if e > limit {
                return Err(self.unstable(i, Cause::Compression { value: e, limit }));
            }
            max_a2 = max_a2.max(norm2(a));
        }
        self.max_acc = max_a2.sqrt();
        Ok(())
    }

    /// Run one phase of a step on the current state: the step is built from them, and
    /// benchmarks call them one by one to see where a step's time goes.
    pub fn run_phase(&mut self, phase: Phase) {
        let h = self.params.kernel.h();
        match phase {
            Phase::Neighbours => {
                let hs = h * (1.0 + self.params.skin);
                self.fluid_grid.rebuild(&self.fluid.pos, hs);
                self.ff_cand
                    .rebuild(&self.fluid.pos, &self.fluid_grid, hs, true);
                // the mates' slots serve the stored gᵢⱼ; the lane form reads none, and without
                // them the pair filter records only neighbours and distances
                if lane_kernel(&self.params).is_none() {
                    self.ff_cand.link_mates(&self.fluid_grid);
                }
                if self.plan.wall {
                    self.fw_cand
                        .rebuild(&self.fluid.pos, &self.wall_grid, hs, false);
                }
            }
            Phase::Pairs => {
                self.ff
                    .filter_from(&self.ff_cand, &self.fluid.pos, &self.fluid.pos, h);
                if self.plan.wall {
                    self.fw
                        .filter_from(&self.fw_cand, &self.fluid.pos, &self.wall.pos, h);
                }
            }
            Phase::Density => {
                let kernel = self.params.kernel;
                crate::with_kernel!(kernel, k => {
                    if self.plan.continuity {
                        // a continuity density starts at ρ₀: a block at rest is uncompressed
                        // at its faces too, where a summation density falls
                        if self.step == 0 {
                            let rho0 = self.params.eos.rho0;
                            self.fluid.rho.iter_mut().for_each(|r| *r = rho0);
                        }
                        self.pressure();
                    } else {
                        self.density(k);
                    }
                    if self.plan.wall {
                        self.wall_density(k);
                    }
                    if self.plan.continuity {
                        self.density_rate(k);
                    }
                    if self.plan.shifting || self.plan.xsph {
                        self.shift_velocities(k);
                    }
                })
            }
            Phase::Forces => {
                let kernel = self.params.kernel;
                crate::with_kernel!(kernel, k => match (self.plan.viscosity, self.plan.cohesion) {
                    (true, true) => self.forces::<_, true, true>(k),
                    (true, false) => self.forces::<_, true, false>(k),
                    (false, true) => self.forces::<_, false, true>(k),
                    (false, false) => self.forces::<_, false, false>(k),
                })
            }
            Phase::Integrate => {
                // a zero-length kick and drift: the same memory traffic, the state unchanged
                integrate::kick_drift(
                    &mut self.fluid.pos,
                    &mut self.fluid.vel_half,
                    &self.fluid.acc,
                    0.0,
                    0.0,
                );
            }
        }
    }

    /// a(t) from r(t) and v(t): the phases of [`Self::run_phase`] in order, with the
    /// candidate lists rebuilt only when needed and the wet state updated after the pairs.
    fn accelerations(&mut self) {
        if self.needs_rebuild() {
            self.run_phase(Phase::Neighbours);
            self.pos_at_build.clone_from(&self.fluid.pos);
            self.rebuilds += 1;
        }
        self.run_phase(Phase::Pairs);
        if self.plan.wall {
            self.update_wet();
        }
        self.run_phase(Phase::Density);
        self.run_phase(Phase::Forces);
    }

    /// Whether some particle moved more than skin/2 since the candidate lists were built.
    fn needs_rebuild(&self) -> bool {
        if self.pos_at_build.len() != self.fluid.len() || self.params.skin <= 0.0 {
            return true;
        }
        let half = 0.5 * self.params.skin * self.params.kernel.h();
        let lim2 = half * half;
        self.fluid
            .pos
            .iter()
            .zip(&self.pos_at_build)
            .any(|(p, q)| norm2(&sub(p, q)) > lim2)
    }

    /// How many times the candidate lists were built.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn update_wet(&mut self) {
        match self.params.wet_rule {
            WetRule::Distance => {
                let radius = self.params.wet_radius;
                for chunk in &self.fw.chunks {
                    for (j, r) in chunk.pairs() {
                        if wets_by_distance(r, radius) {
                            self.wall.wet[j as usize] = true;
                        }
                    }
                }
            }
            WetRule::Cell => {
                for p in &self.fluid.pos {
                    self.wall_grid
                        .for_each_in_stencil(p, |j, _| self.wall.wet[j as usize] = true);
                }
            }
            // read from the wall's summation density in `wall_density`
            WetRule::Coverage => {}
        }
    }

    /// Summation density ρᵢ = Σⱼ mⱼWᵢⱼ, self included (thesis eq. 3.15), and from it the Tait
    /// pressure and Pᵢ/ρᵢ² in the same pass.
    fn density<K: Kernel<D>>(&mut self, k: K) {
        let (mf, mw) = (self.params.m_fluid, self.params.m_wall_density);
        let w0 = k.w(0.0);
        let fw = &self.fw;
        let wall = self.plan.wall;
        let eos = self.params.eos;
        let floor = self.params.fluid_pressure_floor;
        let exact = self.params.exact_sums;
        self.scratch
            .resize_with(self.ff.chunks.len(), PairScratch::default);
        self.fluid
            .rho
            .par_chunks_mut(CHUNK)
            .zip(self.fluid.p.par_chunks_mut(CHUNK))
            .zip(self.fluid.p_rho2.par_chunks_mut(CHUNK))
            .zip(self.ff.chunks.par_iter())
            .zip(self.scratch.par_iter_mut())
            .enumerate()
            .for_each(|(c, ((((rho, p), p_rho2), ff), sc))| {
                // the kernel values of the chunk's pairs first, a loop the compiler
                // vectorises, then each particle's sum of them in its list's order
                let w_ff = kernel_values(k, &ff.r[..ff.len()], &mut sc.w_ff);
                let w_fw = if wall {
                    let fw = &fw.chunks[c];
                    kernel_values(k, &fw.r[..fw.len()], &mut sc.w_fw)
                } else {
                    &[][..]
                };
                for (kk, rho_i) in rho.iter_mut().enumerate() {
                    let ws = &w_ff[ff.start[kk] as usize..ff.start[kk + 1] as usize];
                    let s = if exact {
                        let mut s = w0;
                        for &w in ws {
                            s += w;
                        }
                        s
                    } else {
                        w0 + lane_sum(ws, |w| w)
                    };
                    let mut sw = 0.0;
                    if wall {
                        let fw = &fw.chunks[c];
                        for &w in &w_fw[fw.start[kk] as usize..fw.start[kk + 1] as usize] {
                            sw += w;
                        }
                    }
                    *rho_i = mf * s + mw * sw;
                }
                for ((p, pr), &r) in p.iter_mut().zip(p_rho2.iter_mut()).zip(rho.iter()) {
                    (*p, *pr) = pressure_terms(&eos, r, floor);
                }
            });
    }

    /// Density and pressure of the wall particles within h of fluid: their fixed wall part
    /// plus the fluid's, scattered from the fluid–wall pairs in a fixed order.
    fn wall_density<K: Kernel<D>>(&mut self, k: K) {
        let mf = self.params.m_fluid;
        self.wall_pass += 1;
        let now = self.wall_pass;
        let wall = &mut self.wall;
        self.wall_seen.resize(wall.len(), 0);
        self.active_wall.clear();
        let extrapolated = self.params.wall_pressure == WallPressure::Extrapolated;
        if extrapolated {
            self.wall_weight.resize(wall.len(), (0.0, 0.0));
        }
        let (fpos, fp, frho, g) = (
            &self.fluid.pos,
            &self.fluid.p,
            &self.fluid.rho,
            self.params.gravity,
        );
        // the summation density's pass has the kernel values of these pairs already
        let reuse = !self.plan.continuity;
        for (c, chunk) in self.fw.chunks.iter().enumerate() {
            let w_fw: &[f64] = if reuse { &self.scratch[c].w_fw } else { &[] };
            for (kk, (js, rs)) in (0..chunk.particles()).map(|kk| (kk, chunk.of(kk))) {
                let i = c * CHUNK + kk;
                let first = chunk.start[kk] as usize;
                for (e, (&j, &r)) in js.iter().zip(rs).enumerate() {
                    let j = j as usize;
                    let w = if reuse { w_fw[first + e] } else { k.w(r) };
                    if self.wall_seen[j] != now {
                        self.wall_seen[j] = now;
                        self.active_wall.push(j as u32);
                        wall.rho[j] = wall.rho_wall[j];
                        if extrapolated {
                            self.wall_weight[j] = (0.0, 0.0);
                        }
                    }
                    wall.rho[j] += mf * w;
                    if extrapolated {
                        let hydro = frho[i] * dot(&g, &sub(&wall.pos[j], &fpos[i]));
                        let e = &mut self.wall_weight[j];
                        e.0 += (fp[i] + hydro) * w;
                        e.1 += w;
                    }
                }
            }
        }
        let eos = self.params.eos;
        let coverage =
            (self.params.wet_rule == WetRule::Coverage).then_some(self.params.wet_coverage);
        for &j in &self.active_wall {
            let j = j as usize;
            if let Some(phi) = coverage
                && wall.face[j]
                && wets_by_coverage(
                    wall.rho[j] - wall.rho_wall[j],
                    wall.rho_wall[j],
                    eos.rho0,
                    phi,
                )
            {
                wall.wet[j] = true;
            }
            let p = match self.params.wall_pressure {
                WallPressure::Extrapolated => {
                    let (a, b) = self.wall_weight[j];
                    extrapolated_pressure(a, b)
                }
                WallPressure::Summation => eos.pressure(wall.rho[j]),
                WallPressure::Zero => 0.0,
            };
            wall.p[j] = floored(p, self.params.wall_pressure_floor);
            if extrapolated {
                wall.rho[j] = eos.density(wall.p[j]);
            }
            wall.p_rho2[j] = wall.p[j] / (wall.rho[j] * wall.rho[j]);
        }
    }

    /// The Tait pressure and Pᵢ/ρᵢ² of the integrated (continuity) density.
    fn pressure(&mut self) {
        let eos = self.params.eos;
        let floor = self.params.fluid_pressure_floor;
        self.fluid
            .p
            .par_iter_mut()
            .zip(self.fluid.p_rho2.par_iter_mut())
            .zip(self.fluid.rho.par_iter())
            .for_each(|((p, pr), &r)| (*p, *pr) = pressure_terms(&eos, r, floor));
    }

    /// dρᵢ/dt of the continuity equation over the fluid and wall neighbours, with the δ-SPH
    /// diffusion over the fluid ones ([`super::density`]).
    fn density_rate<K: Kernel<D>>(&mut self, k: K) {
        let (mf, mw) = (self.params.m_fluid, self.params.m_wall);
        let delta_hc2 = 2.0 * self.params.delta * k.h() * self.params.eos.c;
        let (pos, vel, rho) = (&self.fluid.pos, &self.fluid.vel, &self.fluid.rho);
        let wall_pos = &self.wall.pos;
        let (ff, fw, wall) = (&self.ff, &self.fw, self.plan.wall);
        self.fluid
            .drho
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, drho)| {
                for (kk, d) in drho.iter_mut().enumerate() {
                    let i = c * CHUNK + kk;
                    let mut s = 0.0;
                    let (js, rs) = ff.chunks[c].of(kk);
                    for (&j, &r) in js.iter().zip(rs) {
                        let j = j as usize;
                        if r <= 0.0 {
                            continue;
                        }
                        let rij = sub(&pos[i], &pos[j]);
                        let vr = dot(&sub(&vel[i], &vel[j]), &rij);
                        let dw = k.dw_dr(r);
                        s += continuity_rate(mf, vr, dw, r);
                        s += delta_diffusion(delta_hc2, rho[i], rho[j], mf, dw, r);
                    }
                    if wall {
                        let (js, rs) = fw.chunks[c].of(kk);
                        for (&j, &r) in js.iter().zip(rs) {
                            if r <= 0.0 {
                                continue;
                            }
                            let rij = sub(&pos[i], &wall_pos[j as usize]);
                            s += continuity_rate(mw, dot(&vel[i], &rij), k.dw_dr(r), r);
                        }
                    }
                    *d = s;
                }
            });
    }

    /// Each fluid particle's drift correction: the shifting velocity from its concentration,
    /// its gradient and its centroid offset over fluid and wall neighbours
    /// ([`super::shifting`]), plus the XSPH velocity over its fluid neighbours
    /// ([`super::xsph`]; v as synchronised at the end of the last step).
    fn shift_velocities<K: Kernel<D>>(&mut self, k: K) {
        let (mf, mw) = (self.params.m_fluid, self.params.m_wall);
        let a_ch2 = self.params.shifting * self.params.eos.c * k.h() * k.h();
        let w0 = k.w(0.0);
        let eps_m = self.params.xsph * mf;
        let shifting = self.plan.shifting;
        let (pos, rho, vel) = (&self.fluid.pos, &self.fluid.rho, &self.fluid.vel);
        let (wall_pos, wall_rho) = (&self.wall.pos, &self.wall.rho);
        let (ff, fw, wall) = (&self.ff, &self.fw, self.plan.wall);
        self.fluid
            .shift
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, shift)| {
                for (kk, u) in shift.iter_mut().enumerate() {
                    let i = c * CHUNK + kk;
                    let (js, rs) = ff.chunks[c].of(kk);
                    // the shifting's sums only when it is on: XSPH alone needs none of them
                    *u = if shifting {
                        let mut conc = mf / rho[i] * w0;
                        let mut grad = [0.0; D];
                        let mut offset = [0.0; D];
                        let mut add = |rij: &Vector<D>, v: f64, r: f64| {
                            let w = k.w(r);
                            conc += v * w;
                            axpy(&mut grad, v * k.dw_dr(r) / r, rij);
                            axpy(&mut offset, v * w, rij);
                        };
                        for (&j, &r) in js.iter().zip(rs) {
                            let j = j as usize;
                            if r > 0.0 {
                                add(&sub(&pos[i], &pos[j]), mf / rho[j], r);
                            }
                        }
                        if wall {
                            let (js, rs) = fw.chunks[c].of(kk);
                            for (&j, &r) in js.iter().zip(rs) {
                                let j = j as usize;
                                if r > 0.0 {
                                    add(&sub(&pos[i], &wall_pos[j]), mw / wall_rho[j], r);
                                }
                            }
                        }
                        super::shifting::shift_velocity(conc, &grad, &offset, a_ch2)
                    } else {
                        [0.0; D]
                    };
                    if eps_m > 0.0 {
                        for (&j, &r) in js.iter().zip(rs) {
                            let j = j as usize;
                            let t = super::xsph::xsph_term(
                                eps_m,
                                rho[i],
                                rho[j],
                                k.w(r),
                                &vel[i],
                                &vel[j],
                            );
                            for d in 0..D {
                                u[d] += t[d];
                            }
                        }
                    }
                }
            });
    }

    /// Fluid–fluid pair forces (thesis eq. 3.22): pressure, artificial viscosity, cohesion, and
    /// the thermostat's dissipative and random pair terms when it is on ([`super::thermostat`]).
    /// Every pair term lies along rᵢⱼ, so it is one scalar gᵢⱼ times rᵢⱼ, and gᵢⱼ = gⱼᵢ
    /// (Newton's third law): it is evaluated once per pair, for j > i, then each particle sums
    /// gᵢⱼrᵢⱼ over its own list in the list's order, taking gⱼᵢ from its mate's evaluation.
    /// Every operand of gⱼᵢ is the mirror of gᵢⱼ's (sums commute, differences only change
    /// sign), so the accelerations are bit for bit those of evaluating every pair twice.
    fn forces<K: Kernel<D>, const VISC: bool, const COHESION: bool>(&mut self, k: K) {
        let prm = &self.params;
        let inv_h = 1.0 / k.h();
        let visc = prm.visc_at(self.t);
        let (m, k_ff, profile) = (prm.m_fluid, prm.k_ff, prm.ff_profile);
        let pos = &self.fluid.pos;
        let (ff, cand) = (&self.ff, &self.ff_cand);
        self.scratch
            .resize_with(ff.chunks.len(), PairScratch::default);
        let terms = PairTerms {
            kernel: k,
            visc,
            m,
            k_ff,
            inv_h,
        };
        let wall = self.plan.wall.then_some(WallPairs {
            kernel: k,
            params: prm,
            wall: &self.wall,
            adhesion: self.plan.adhesion,
            visc,
            inv_h_pair: inv_h / prm.fw_support,
        });
        let (fw, fluid) = (&self.fw, &self.fluid);
        let (thermostat, step, inv_sqrt_dt) = (prm.thermostat, self.step, 1.0 / self.dt.sqrt());
        // the lane form of the fluid pairs (the thesis's kernel and profile, which the
        // configuration checks)
        let lanes = lane_kernel(prm).map(|kernel| LaneTerms {
            kernel,
            visc,
            m,
            k_ff,
        });
        // each chunk writes its own part of the list-wide g
        let offsets = cand.offsets();
        grow(&mut self.g, offsets[offsets.len() - 1]);
        let mut parts = Vec::with_capacity(cand.chunks.len());
        let mut rest = &mut self.g[..];
        for w in offsets.windows(2) {
            let (part, tail) = rest.split_at_mut(w[1] - w[0]);
            parts.push(part);
            rest = tail;
        }
        self.scratch
            .par_iter_mut()
            .zip(ff.chunks.par_iter())
            .zip(parts.into_par_iter())
            .enumerate()
            .for_each(|(c, ((sc, ff), g))| {
                // the lane form evaluates the fluid pairs inside its sums instead
                if lanes.is_none() {
                    sc.gather::<D, VISC>(c, ff, fluid);
                    super::lanes::wide(|| {
                        crate::with_profile!(profile, p => terms.scalars::<_, VISC, COHESION>(sc, p))
                    });
                    if let Some(t) = &thermostat {
                        sc.thermostat::<D, VISC>(t, c, ff, fluid, step, inv_h, inv_sqrt_dt);
                    }
                    for (&[e, _], &v) in ff.upper().iter().zip(&sc.coef[..sc.n]) {
                        g[ff.cand[e as usize] as usize] = v;
                    }
                }
                if let Some(w) = &wall {
                    w.scalars::<VISC>(sc, c, &fw.chunks[c], fluid);
                }
            });
        let (scratch, g_all) = (&self.scratch, &self.g);
        let boundary = if self.plan.wall { prm.boundary } else { None };
        let inputs = LaneInputs {
            pos,
            vel: &self.fluid.vel,
            rho: &self.fluid.rho,
            p_rho2: &self.fluid.p_rho2,
        };
        // 1.0 · g is g to the bit, so the full gravity needs no branch of its own
        let gravity = gravity_factor(self.t, prm.t_gravity, prm.gravity_ramp)
            .map(|f| std::array::from_fn(|d| f * prm.gravity[d]));
        self.fluid
            .acc
            .par_chunks_mut(CHUNK)
            .zip(ff.chunks.par_iter())
            .enumerate()
            .for_each(|(c, (acc, ff))| {
                let upper = &cand.chunks[c].upper_slot;
                for (kk, a) in acc.iter_mut().enumerate() {
                    let i = c * CHUNK + kk;
                    let pi = &pos[i];
                    let (lo, hi) = (ff.start[kk] as usize, ff.start[kk + 1] as usize);
                    *a = if let Some(t) = &lanes {
                        let (js, rs) = (&ff.j[lo..hi], &ff.r[lo..hi]);
                        super::lane_forces::sum::<D, VISC, COHESION>(t, i, js, rs, inputs)
                    } else {
                        let mut sum = [0.0; D];
                        for e in lo..hi {
                            if ff.r[e] <= 0.0 {
                                continue;
                            }
                            let j = ff.j[e] as usize;
                            let g = g_all[upper[ff.cand[e] as usize] as usize];
                            axpy(&mut sum, g, &sub(pi, &pos[j]));
                        }
                        sum
                    };
                    if let Some(w) = &wall {
                        let fw = &fw.chunks[c];
                        let (lo, hi) = (fw.start[kk] as usize, fw.start[kk + 1] as usize);
                        w.add(a, pi, lo..hi, fw, &scratch[c].fw_coef);
                    }
                    if let Some((r0, d)) = boundary {
                        a[0] += super::wall::boundary_acceleration(pi[0], r0, d);
                    }
                    if let Some(g) = &gravity {
                        axpy(a, 1.0, g);
                    }
                }
            });
    }
}

/// Fluid–wall pair forces: pressure and viscosity against a wall at rest, and adhesion with
/// the wetted or non-wetted strength.
struct WallPairs<'a, const D: usize, K: Kernel<D>> {
    kernel: K,
    params: &'a Params<D>,
    wall: &'a Wall<D>,
    adhesion: bool,
    /// the viscosity of this step ([`Params::visc_at`])
    visc: Monaghan,
    /// 1/(βh): the pair force's inverse support ([`Params::fw_support`])
    inv_h_pair: f64,
}

impl<const D: usize, K: Kernel<D>> WallPairs<'_, D, K> {
    /// gᵢⱼ of every fluid–wall pair of chunk `c` ([`pair_scalar`] with the wall's push
    /// factor and s_fw or s_fn), into `sc.fw_coef` in the list's order: the pairs' inputs are
    /// gathered first, then the scalars computed in a loop without branches, which the
    /// compiler vectorises. The same operations as evaluating each pair inside the
    /// accumulation, so the same bits.
    #[inline(always)]
    fn scalars<const VISC: bool>(
        &self,
        sc: &mut PairScratch,
        c: usize,
        fw: &super::neighbours::PairChunk,
        fluid: &Fluid<D>,
    ) {
        let (pos, vel, rho, p_rho2) = (&fluid.pos, &fluid.vel, &fluid.rho, &fluid.p_rho2);
        let (prm, wall) = (self.params, self.wall);
        let n = fw.len();
        let visc = VISC && !prm.wall_slip;
        for v in [
            &mut sc.fw_coef,
            &mut sc.fw_vr,
            &mut sc.fw_rho_sum,
            &mut sc.fw_push,
            &mut sc.fw_k,
        ] {
            grow(v, n);
        }
        for kk in 0..fw.particles() {
            let i = c * CHUNK + kk;
            for e in fw.start[kk] as usize..fw.start[kk + 1] as usize {
                let j = fw.j[e] as usize;
                sc.fw_coef[e] = p_rho2[i] + wall.p_rho2[j];
                if visc {
                    sc.fw_vr[e] = dot(&vel[i], &sub(&pos[i], &wall.pos[j]));
                    sc.fw_rho_sum[e] = rho[i] + wall.rho[j];
                }
                let wet = wall.wet[j];
                sc.fw_push[e] = if wet { prm.push_fw } else { prm.push_fn };
                sc.fw_k[e] = if wet { prm.k_fw } else { prm.k_fn };
            }
        }
        let (k, v, inv_h) = (self.kernel, self.visc, self.inv_h_pair);
        let (adhesion, fixed_core, k_ff, m) =
            (self.adhesion, prm.fw_fixed_core, prm.k_ff, prm.m_wall);
        let profile = prm.fw_profile;
        let (r, vr, rho_sum) = (&fw.r[..n], &sc.fw_vr[..], &sc.fw_rho_sum[..]);
        let (push, kw, coef) = (&sc.fw_push[..n], &sc.fw_k[..n], &mut sc.fw_coef[..n]);
        super::lanes::wide(|| {
            crate::with_profile!(profile, p => {
                for e in 0..n {
                    let r = r[e];
                    let mut c = coef[e];
                    if visc {
                        c += v.pi_of_sum(vr[e], r * r, rho_sum[e]);
                    }
                    let pair = if adhesion {
                        let f = p.f(r * inv_h);
                        // [`fw_strength`] as selects
                        let s = if fixed_core && f < 0.0 { k_ff } else { kw[e] };
                        s * f
                    } else {
                        0.0
                    };
                    coef[e] = pair_scalar(m, c, k.dw_dr(r), push[e], pair, r);
                }
            })
        });
    }

    /// Add to `a`, the acceleration of a fluid particle at `pi`, gᵢⱼ rᵢⱼ of its fluid–wall
    /// pairs `range` in `fw`, with the scalars `g` of [`Self::scalars`].
    #[inline(always)]
    fn add(
        &self,
        a: &mut Vector<D>,
        pi: &Vector<D>,
        range: std::ops::Range<usize>,
        fw: &super::neighbours::PairChunk,
        g: &[f64],
    ) {
        for e in range {
            if fw.r[e] <= 0.0 {
                continue;
            }
            axpy(a, g[e], &sub(pi, &self.wall.pos[fw.j[e] as usize]));
        }
    }
}

/// The lane form's kernel when `sph.lane_forces` asks for it and the numerics are the thesis's
/// (quintic kernel, cosine profile: the configuration checks); `None` means the stored form.
fn lane_kernel<const D: usize>(prm: &Params<D>) -> Option<super::kernel::Quintic<D>> {
    match (prm.lane_forces, prm.kernel, prm.ff_profile) {
        (true, KernelChoice::Quintic(kernel), PairProfile::Thesis(_)) => Some(kernel),
        _ => None,
    }
}

/// A pressure clamped at zero with `floor` (the wall's `wall.clamp_negative_pressure`, the
/// fluid's `sph.clamp_negative_pressure`).
#[inline(always)]
pub fn floored(p: f64, floor: bool) -> f64 {
    if floor { p.max(0.0) } else { p }
}

/// A fluid particle's pressure and Pᵢ/ρᵢ² at density `rho`.
#[inline(always)]
fn pressure_terms(eos: &Tait, rho: f64, floor: bool) -> (f64, f64) {
    let p = floored(eos.pressure(rho), floor);
    (p, p / (rho * rho))
}

/// The per-pair coefficient of the fluid–wall pair force at profile value `f`: k_fw on a
/// wetted wall particle, k_fn on a dry one, and k_ff for the repulsive part (f < 0) when
/// `fw_fixed_core` holds the wall's excluded volume at the fluid's own strength.
#[inline(always)]
pub fn fw_strength<const D: usize>(prm: &Params<D>, wet: bool, f: f64) -> f64 {
    if prm.fw_fixed_core && f < 0.0 {
        prm.k_ff
    } else if wet {
        prm.k_fw
    } else {
        prm.k_fn
    }
}

/// The fraction of gravity that acts at time `t`: none before `t_gravity`, then a linear ramp
/// over `ramp` seconds (`run.gravity_ramp`; 0 is the thesis's switch), then all of it. `None`
/// while gravity is off, so the step skips the term.
pub fn gravity_factor(t: f64, t_gravity: f64, ramp: f64) -> Option<f64> {
    if t < t_gravity {
        None
    } else if ramp > 0.0 && t < t_gravity + ramp {
        Some((t - t_gravity) / ramp)
    } else {
        Some(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn a_fixed_core_repels_at_the_fluid_strength_and_attracts_at_the_walls() {
        let mut cfg = Config::defaults(3).unwrap();
        cfg.surface.s_fw = 0.5 * cfg.surface.s_ff;
        cfg.surface.s_fn = 0.25 * cfg.surface.s_ff;
        let sc = crate::scene::build::<3>(&cfg).unwrap();
        let mut p = crate::run::params::<3>(&cfg, &sc);
        for (wet, k) in [(true, p.k_fw), (false, p.k_fn)] {
            assert_eq!(fw_strength(&p, wet, 0.7), k);
            assert_eq!(fw_strength(&p, wet, -0.7), k);
        }
        p.fw_fixed_core = true;
        for (wet, k) in [(true, p.k_fw), (false, p.k_fn)] {
            assert_eq!(fw_strength(&p, wet, 0.7), k, "attraction by wettability");
            assert_eq!(
                fw_strength(&p, wet, -0.7),
                p.k_ff,
                "repulsion at the fluid's"
            );
        }
        assert!((p.k_fw / p.k_ff - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_fluid_pressure_floor_clamps_tension_only() {
        assert_eq!(floored(-20571.0, false), -20571.0);
        assert_eq!(floored(-20571.0, true), 0.0);
        assert_eq!(floored(1600.0, true), 1600.0);
    }

    #[test]
    fn gravity_switches_on_or_ramps_linearly() {
        assert_eq!(gravity_factor(0.049, 0.05, 0.0), None);
        assert_eq!(gravity_factor(0.05, 0.05, 0.0), Some(1.0));
        assert_eq!(gravity_factor(0.05, 0.05, 0.01), Some(0.0));
        assert!((gravity_factor(0.0525, 0.05, 0.01).unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(gravity_factor(0.0601, 0.05, 0.01), Some(1.0));
        assert_eq!(gravity_factor(1.0, 0.05, 0.01), Some(1.0));
    }

    /// The accelerations the step computed, against every pair term evaluated twice, once from
    /// each side, summed in list order (the form of eq. 3.22 before the third-law pass): they
    /// must agree bit for bit, for both force profiles, viscosity on and the wall wetted; with
    /// `slip` the wall pairs have no viscous term (`wall.slip`); with `fw_support` β < 1 the wall
    /// pairs' profile is read at r/(βh) and pairs beyond βh carry no adhesion.
    fn third_law_pass_matches_the_double_evaluation(
        profile: &str,
        slip: bool,
        thermostat: bool,
        fw_support: f64,
    ) {
        let sets = [
            format!("surface.fw_support={fw_support}"),
            format!("sph.thermostat_v={}", if thermostat { 0.02 } else { 0.0 }),
            "sph.thermostat_rate=300".to_string(),
            format!("wall.slip={slip}"),
            "scene.mass_mg=10".to_string(),
            "sph.alpha_visc=0.3".to_string(),
            "fluid.c=12".to_string(),
            "sph.dt=6.666666666666667e-6".to_string(),
            format!("surface.profile={profile}"),
        ];
        let cfg = Config::resolve(Some(3), None, &sets).unwrap();
        let (mut sim, _) = crate::run::setup::<3>(&cfg).unwrap();
        for _ in 0..40 {
            sim.step().unwrap();
        }
        assert!(sim.plan.viscosity && sim.plan.cohesion && sim.plan.adhesion);
        assert!(
            sim.t < sim.params.t_gravity,
            "gravity would be added on top"
        );
        let (prm, f, w) = (&sim.params, &sim.fluid, &sim.wall);
        let (k, visc, inv_h) = (prm.kernel, prm.visc, 1.0 / prm.kernel.h());
        assert_eq!(sim.plan.thermostat, thermostat);
        let noise = |i: usize, j: usize, vr: f64, r: f64| match &prm.thermostat {
            Some(t) => t.pair_scalar(
                vr,
                r,
                inv_h,
                pair_noise(t.seed, sim.step, i, j),
                1.0 / sim.dt.sqrt(),
            ),
            None => 0.0,
        };
        let (mut moving, mut beyond) = (0, 0);
        for i in 0..f.len() {
            let mut sum = [0.0; 3];
            let (js, rs) = sim.ff.of(i);
            for (&j, &r) in js.iter().zip(rs) {
                let j = j as usize;
                let rij = sub(&f.pos[i], &f.pos[j]);
                let vr = dot(&sub(&f.vel[i], &f.vel[j]), &rij);
                moving += usize::from(vr < 0.0);
                let coef = f.p_rho2[i] + f.p_rho2[j] + visc.pi(vr, r * r, f.rho[i], f.rho[j]);
                let s = -prm.m_fluid * coef * k.dw_dr(r) - prm.k_ff * prm.ff_profile.f(r * inv_h);
                axpy(&mut sum, s / r + noise(i, j, vr, r), &rij);
            }
            let (js, rs) = sim.fw.of(i);
            for (&j, &r) in js.iter().zip(rs) {
                let j = j as usize;
                let rij = sub(&f.pos[i], &w.pos[j]);
                let viscous = if slip {
                    0.0
                } else {
                    visc.pi(dot(&f.vel[i], &rij), r * r, f.rho[i], w.rho[j])
                };
                let coef = f.p_rho2[i] + w.p[j] / (w.rho[j] * w.rho[j]) + viscous;
                let kk = if w.wet[j] { prm.k_fw } else { prm.k_fn };
                // the solver's operands: r · 1/(βh)
                let adhesion = kk * prm.fw_profile.f(r * (inv_h / fw_support));
                beyond += usize::from(r > fw_support / inv_h);
                let s = -prm.m_wall * coef * k.dw_dr(r) - adhesion;
                axpy(&mut sum, s / r, &rij);
            }
            assert_eq!(sum, f.acc[i], "particle {i} ({profile})");
        }
        assert!(
            moving > 1000,
            "the viscosity was exercised ({moving} approaching pairs)"
        );
        assert!(!sim.fw.is_empty() && w.wet.iter().any(|&x| x));
        if fw_support < 1.0 {
            assert!(
                beyond > 100,
                "{beyond} wall pairs beyond the pair force's support"
            );
        }
    }

    #[test]
    fn third_law_pass_matches_the_double_evaluation_thesis_profile() {
        third_law_pass_matches_the_double_evaluation("thesis", false, false, 1.0);
    }

    /// The thermostat's pair term ([`super::thermostat`]) rides on the same stored gᵢⱼ: the
    /// noise is the pair's, so the third law holds with it bit for bit.
    #[test]
    fn third_law_pass_matches_the_double_evaluation_with_the_thermostat() {
        third_law_pass_matches_the_double_evaluation("thesis", false, true, 1.0);
    }

    /// A fluid–wall pair force of support 0.6h (`surface.fw_support`): the pairs between 0.6h
    /// and h keep their pressure and viscosity and lose their adhesion.
    #[test]
    fn a_narrower_wall_support_reads_the_profile_at_r_over_beta_h() {
        third_law_pass_matches_the_double_evaluation("thesis", false, false, 0.6);
    }

    #[test]
    fn a_slip_wall_has_no_viscous_term() {
        third_law_pass_matches_the_double_evaluation("thesis", true, false, 1.0);
    }

    #[test]
    fn third_law_pass_matches_the_double_evaluation_tartakovsky_profile() {
        third_law_pass_matches_the_double_evaluation("tartakovsky", false, false, 1.0);
    }

    /// XSPH's drift correction is the pair sum of [`super::xsph`] over each particle's list,
    /// with the synchronised velocities, and moves the centre of mass nowhere (the pair term
    /// is antisymmetric); it reaches the positions only through the drift.
    #[test]
    fn the_xsph_correction_is_its_pair_sum_and_carries_no_momentum() {
        let sets = [
            "sph.xsph=0.5".to_string(),
            "wall.enabled=false".to_string(),
            "fluid.g=0".to_string(),
        ];
        let cfg = Config::resolve(Some(2), None, &sets).unwrap();
        let (mut sim, _) = crate::run::setup::<2>(&cfg).unwrap();
        assert!(sim.plan.xsph && !sim.plan.shifting);
        for _ in 0..20 {
            sim.step().unwrap();
        }
        sim.run_phase(Phase::Density);
        let f = &sim.fluid;
        let (m, eps) = (sim.params.m_fluid, sim.params.xsph);
        let (mut total, mut size) = ([0.0; 2], 0.0);
        for i in 0..f.len() {
            let mut want = [0.0; 2];
            let (js, rs) = sim.ff.of(i);
            for (&j, &r) in js.iter().zip(rs) {
                let j = j as usize;
                let w = sim.params.kernel.w(r);
                let c = eps * m / (0.5 * (f.rho[i] + f.rho[j])) * w;
                for (d, x) in want.iter_mut().enumerate() {
                    *x += c * (f.vel[j][d] - f.vel[i][d]);
                }
            }
            for d in 0..2 {
                assert!(
                    (f.shift[i][d] - want[d]).abs() <= 1e-12 * want[d].abs().max(1e-12),
                    "particle {i}: {:?} {want:?}",
                    f.shift[i]
                );
                total[d] += m * f.shift[i][d];
                size += m * f.shift[i][d].abs();
            }
        }
        assert!(size > 0.0, "the drop moves, so the correction is not zero");
        assert!(
            total.iter().all(|t| t.abs() < 1e-12 * size),
            "{total:?} against {size}"
        );
    }

    /// The thermostat holds the particles' agitation at its v_T (the fluctuation–dissipation
    /// relation of [`super::thermostat`]), whatever the drop's own start left in it, and moves
    /// the centre of mass nowhere: a free 2D W3 drop with almost no viscosity, whose start
    /// alone heats it to about 0.33 m/s, held at v_T = 0.02 m/s.
    #[test]
    fn the_thermostat_holds_its_temperature_and_conserves_momentum() {
        let sets = [
            "wall.enabled=false".to_string(),
            "fluid.g=0".to_string(),
            "sph.nu=1e-8".to_string(),
            "sph.nu_start=1e-8".to_string(),
            "sph.thermostat_v=0.02".to_string(),
            "sph.thermostat_rate=300".to_string(),
        ];
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/physics/W3-core-pack-anneal-2d.toml"
        );
        let cfg = Config::resolve(Some(2), Some(std::path::Path::new(path)), &sets).unwrap();
        let (mut sim, _) = crate::run::setup::<2>(&cfg).unwrap();
        assert!(sim.plan.thermostat);
        let m = sim.params.m_fluid;
        let momentum = |sim: &Simulation<2>| {
            let mut p = [0.0; 2];
            for v in &sim.fluid.vel {
                axpy(&mut p, m, v);
            }
            p
        };
        let p0 = momentum(&sim);
        let (mut var, mut samples) = (0.0, 0);
        while sim.t < 0.05 {
            sim.step().unwrap();
            if sim.t > 0.03 && sim.step % 100 == 0 {
                let n = sim.fluid.len() as f64;
                let mut mean = [0.0; 2];
                for v in &sim.fluid.vel {
                    axpy(&mut mean, 1.0 / n, v);
                }
                let s2: f64 = sim.fluid.vel.iter().map(|v| norm2(&sub(v, &mean))).sum();
                var += s2 / (2.0 * n);
                samples += 1;
            }
        }
        let v_rms = (var / samples as f64).sqrt();
        let p1 = momentum(&sim);
        let scale = m * sim.fluid.len() as f64 * 0.02;
        eprintln!(
            "v_rms {v_rms} over {samples} samples, momentum {p0:?} -> {p1:?} against {scale}"
        );
        assert!((v_rms / 0.02 - 1.0).abs() < 0.03, "v_rms {v_rms}");
        for d in 0..2 {
            assert!((p1[d] - p0[d]).abs() < 1e-12 * scale, "{p0:?} -> {p1:?}");
        }
    }
}
