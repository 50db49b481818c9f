//! Free drops (no wall, no gravity): σ_eff from the Laplace pressure against 1/R (mechanical and EOS centre pressures) and from each drop's surface energy.

use super::*;
use crate::stats::{LineFit, batch_means, weighted_line};

/// The centre of mass of equal-mass particles.
pub(super) use crate::measure::motion::mean as com;

/// The particles within half the equivalent radius `r_eq` of the centre of mass: the
/// interior, away from the surface, where pressures and densities are read.
pub(super) fn interior<const D: usize>(pos: &[Vector<D>], r_eq: f64) -> Vec<usize> {
    let c = com(pos);
    (0..pos.len())
        .filter(|&i| (0..D).map(|d| (pos[i][d] - c[d]).powi(2)).sum::<f64>() < (0.5 * r_eq).powi(2))
        .collect()
}

/// The l = 2 deformation: (I_up − mean of the other second moments) / trace, about the centre.
pub fn deformation<const D: usize>(pos: &[Vector<D>]) -> f64 {
    let c = com(pos);
    let mut m = [0.0; D];
    for p in pos {
        for d in 0..D {
            m[d] += (p[d] - c[d]).powi(2);
        }
    }
    let tr: f64 = m.iter().sum();
    let others = m[..D - 1].iter().sum::<f64>() / (D - 1) as f64;
    (m[D - 1] - others) / tr
}

/// One free drop: its radius and time-averaged centre pressures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FreeDrop {
    pub mass_mg: f64,
    pub n_fluid: usize,
    /// equivalent radius from the particle volume N·m/ρ₀ (m)
    pub radius_m: f64,
    /// equation-of-state pressure within R/2 of the centre (Pa)
    pub p_eos_pa: f64,
    /// the mechanical pressure P_press + P_pair + P_kin there (Pa): the virials of the
    /// pressure and pair forces and the kinetic part
    pub p_mech_pa: f64,
    /// the pressure force's virial P_press there ([`pressure_virial_pressure`]; Pa): P where
    /// the discrete kernel identity holds
    #[serde(default = "nan")]
    pub p_press_pa: f64,
    /// its kinetic part ρ|v − v̄|²/D, the agitation's momentum flux (Pa)
    #[serde(default = "nan")]
    pub p_kin_pa: f64,
    /// the standard errors of the two means over the samples (batch means; Pa)
    #[serde(default = "nan")]
    pub p_mech_se_pa: f64,
    #[serde(default = "nan")]
    pub p_eos_se_pa: f64,
    /// how many samples the means are over
    #[serde(default)]
    pub samples: usize,
    /// mean ρ/ρ₀ − 1 within R/2 of the centre
    pub centre_density_error: f64,
    pub stable: bool,
    /// σ from the drop's energy at the end of the run ([`surface_energy`]; N/m), NaN if it
    /// blew up or the strengths have no SI reading
    #[serde(default = "nan")]
    pub sigma_energy: f64,
    /// σ from the drop's pressure tensor, ∫(P_N − P_T) dV over its surface
    /// ([`drop_pressure_tensor`]; N/m), the mean over the same samples as the pressures, and its
    /// batch-mean standard error
    #[serde(default = "nan")]
    pub sigma_virial: f64,
    #[serde(default = "nan")]
    pub sigma_virial_se: f64,
    /// the normal pressure at R/2 from the same tensor's anisotropy outside R/2
    /// ([`normal_pressure_at`]; Pa): the surface's account of the centre's pressure, to set
    /// beside `p_mech_pa`; the mean over the same samples and its batch-mean standard error
    #[serde(default = "nan")]
    pub p_normal_pa: f64,
    #[serde(default = "nan")]
    pub p_normal_se_pa: f64,
    /// σ_V and P_N(R/2) with each pair's share laid along the segment between its particles
    /// (the Irving–Kirkwood contour, [`contour_readings`]) instead of split between its ends,
    /// means over the same samples and their batch-mean standard errors
    #[serde(default = "nan")]
    pub sigma_virial_contour: f64,
    #[serde(default = "nan")]
    pub sigma_virial_contour_se: f64,
    #[serde(default = "nan")]
    pub p_normal_contour_pa: f64,
    #[serde(default = "nan")]
    pub p_normal_contour_se_pa: f64,
}

impl FreeDrop {
    /// Whether the drop enters the Laplace line: it stayed stable and its mechanical
    /// pressure was sampled.
    pub fn fitted(&self) -> bool {
        self.stable && self.p_mech_pa.is_finite()
    }

    /// The pressure tensor's σ (N/m) and its standard error as the rows read it: on the
    /// contour, whose tensor is the one the momentum balance holds for ([`contour_readings`];
    /// docs/physics.md, finding 35), or at the pairs' ends where a record of an older build has
    /// no contour reading.
    pub fn tensor_sigma(&self) -> (f64, f64) {
        if self.sigma_virial_contour.is_finite() {
            (self.sigma_virial_contour, self.sigma_virial_contour_se)
        } else {
            (self.sigma_virial, self.sigma_virial_se)
        }
    }

    /// P_N(R/2) (Pa) and its standard error as the rows read it: on the contour, or at the
    /// pairs' ends for a record without it (as [`FreeDrop::tensor_sigma`]).
    pub fn tensor_p_normal(&self) -> (f64, f64) {
        if self.p_normal_contour_pa.is_finite() {
            (self.p_normal_contour_pa, self.p_normal_contour_se_pa)
        } else {
            (self.p_normal_pa, self.p_normal_se_pa)
        }
    }
}

pub(super) fn free_config(base: &Config, mass_mg: f64, t_end: f64) -> Config {
    let mut c = base.without_wall();
    c.scene.mass_mg = mass_mg;
    c.fluid.g = 0.0;
    c.run.t_end = t_end;
    c
}

pub(super) fn equivalent_radius(dim: usize, n: usize, cfg: &Config) -> f64 {
    ball_radius(dim, n as f64 * cfg.scene.particle_mass_kg / cfg.fluid.rho0)
}

/// The radius of the sphere of volume `v` (3D) or the circle of area `v` (2D).
pub(super) fn ball_radius(dim: usize, v: f64) -> f64 {
    if dim == 3 {
        (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt()
    } else {
        (v / std::f64::consts::PI).sqrt()
    }
}

/// Run a free drop and average its centre pressures over the second half of the run after an
/// agitated start (`sph.nu_start_until_s`; the whole run's second half without one).
fn free_drop<const D: usize>(base: &Config, mass_mg: f64, t_end: f64) -> Result<FreeDrop, String> {
    let cfg = free_config(base, mass_mg, t_end);
    let (mut sim, _) = run::setup::<D>(&cfg).map_err(|e| e.to_string())?;
    let n = sim.fluid.len();
    let r_eq = equivalent_radius(D, n, &cfg);
    let (mut next, every) = pressure_samples(t_end, cfg.sph.nu_start_until_s, cfg.sph.dt);
    let (mut pe, mut pm, mut pk, mut de, mut pv) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut sv, mut pn, mut svc, mut pnc) = (vec![], vec![], vec![], vec![]);
    let mut stable = true;
    while sim.time() < t_end - 1e-6 * cfg.sph.dt {
        if sim.step().is_err() {
            stable = false;
            break;
        }
        if sim.time() >= next {
            next += every;
            let grid = CellGrid::build(&sim.fluid.pos, sim.params.kernel.h());
            let c = centre_pressures(&sim, &grid, r_eq);
            pe.push(c.eos);
            pv.push(c.press);
            pm.push(c.mech);
            pk.push(c.kinetic);
            de.push(c.density_error);
            let t = drop_pressure_tensor(&sim, &grid, r_eq);
            sv.push(t.sigma);
            pn.push(t.p_normal_half);
            svc.push(t.sigma_contour);
            pnc.push(t.p_normal_half_contour);
        }
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len().max(1) as f64;
    let se = |x: &[f64]| batch_means(x, PRESSURE_BATCHES).map_or(f64::NAN, |b| b.1);
    let sigma_energy = if stable {
        drop_sigma_energy(&sim, &cfg, r_eq)
    } else {
        f64::NAN
    };
    Ok(FreeDrop {
        mass_mg,
        n_fluid: n,
        radius_m: r_eq,
        p_eos_pa: mean(&pe),
        p_mech_pa: mean(&pm),
        p_kin_pa: mean(&pk),
        p_press_pa: mean(&pv),
        p_mech_se_pa: se(&pm),
        p_eos_se_pa: se(&pe),
        samples: pm.len(),
        centre_density_error: mean(&de),
        stable,
        sigma_energy,
        sigma_virial: mean(&sv),
        sigma_virial_se: se(&sv),
        p_normal_pa: mean(&pn),
        p_normal_se_pa: se(&pn),
        sigma_virial_contour: mean(&svc),
        sigma_virial_contour_se: se(&svc),
        p_normal_contour_pa: mean(&pnc),
        p_normal_contour_se_pa: se(&pnc),
    })
}

/// Samples per free drop's run after its agitated start: the second half of them is kept. An
/// agitated liquid's centre pressure fluctuates, with a correlation time near R/c; 400 samples
/// put several in each correlation time at the thesis's sizes, so the mean uses all the run has
/// (docs/physics.md, finding 22: 20 samples left the 3D fit at r² 0.64).
pub const PRESSURE_SAMPLES: f64 = 400.0;

/// The widest spacing of a free drop's pressure samples (s): the full plan's (its 0.03 s over
/// [`PRESSURE_SAMPLES`]). A longer run takes more samples at this spacing, so its mean gains
/// what the longer series holds (`validate --laplace-t`).
pub const PRESSURE_SAMPLE_SPACING: f64 = 0.03 / PRESSURE_SAMPLES;

/// The batches of a free drop's pressure series for its standard error ([`batch_means`]).
pub const PRESSURE_BATCHES: usize = 10;

/// When a free drop's pressures are sampled: (first sample, interval) over the run after an
/// agitated start that lasts `settle` (s), the second half of them kept: [`PRESSURE_SAMPLES`]
/// of them, or as many more as keep them [`PRESSURE_SAMPLE_SPACING`] apart.
fn pressure_samples(t_end: f64, settle: f64, dt: f64) -> (f64, f64) {
    let settle = settle.min(t_end);
    let span = t_end - settle;
    let n = PRESSURE_SAMPLES.max((span / PRESSURE_SAMPLE_SPACING).round());
    (settle + 0.5 * span, (span / n).max(dt))
}

/// A free drop's centre at one instant: the means over the particles within R/2 of the centre
/// of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Centre {
    /// the equation of state's pressure P (Pa)
    eos: f64,
    /// the pressure force's virial P_press ([`pressure_virial_pressure`]; Pa)
    press: f64,
    /// P_press + P_pair + P_kin (Pa)
    mech: f64,
    /// ρ|v − v̄|²/D of the staggered velocity v(t − Δt/2), v̄ the drop's mean (Pa)
    kinetic: f64,
    /// ρ/ρ₀ − 1
    density_error: f64,
}

/// The kinetic pressure ρᵢ|vᵢ − v̄|²/D at each particle in `at`, v̄ the mean velocity of all:
/// the momentum flux of the motion about the drop's, which the mechanical (Irving–Kirkwood)
/// pressure includes beside the forces' virial. The drops pass the leapfrog's staggered
/// velocity v(t − Δt/2), the one that moved the particles to where the virial is read: the
/// leapfrog's stationary virial theorem balances ⟨Σ m v(t + Δt/2)²⟩ against −⟨Σ xᵢ·Fᵢ(t)⟩
/// exactly, while the synchronised v(t) = v(t − Δt/2) + a(t − Δt)Δt/2 carries ¾⟨a²⟩Δt² more
/// (3 % of the kinetic part in the thermostatted 2D cell; docs/physics.md, finding 29).
fn kinetic_pressure<const D: usize>(vel: &[Vector<D>], rho: &[f64], at: &[usize]) -> Vec<f64> {
    let vm = com(vel);
    at.iter()
        .map(|&i| {
            let v2: f64 = (0..D).map(|d| (vel[i][d] - vm[d]).powi(2)).sum();
            rho[i] * v2 / D as f64
        })
        .collect()
}

/// The volume mean Σ Vᵢ xᵢ / Σ Vᵢ (Vᵢ = m/ρᵢ) of per-particle pressures `x` at the particles
/// `at` (x[k] belongs to at[k]): the region's total virial over its volume. The plain mean
/// over particles, (1/n) Σ xᵢ with xᵢ = (ρᵢ/m)·(virial of i), adds the covariance of ρᵢ with
/// the virial, which the agitation's density and pressure fluctuations make positive.
fn volume_mean(x: &[f64], rho: &[f64], at: &[usize]) -> f64 {
    let (mut sum, mut volume) = (0.0, 0.0);
    for (v, &i) in x.iter().zip(at) {
        sum += v / rho[i];
        volume += 1.0 / rho[i];
    }
    sum / volume
}

/// The centre's pressures of `sim`, `grid` a cell grid over its fluid (one per sample serves
/// these and [`drop_pressure_tensor`]).
fn centre_pressures<const D: usize>(sim: &Simulation<D>, grid: &CellGrid<D>, r_eq: f64) -> Centre {
    let f = &sim.fluid;
    let inner = interior(&f.pos, r_eq);
    if inner.is_empty() {
        return Centre {
            eos: f64::NAN,
            press: f64::NAN,
            mech: f64::NAN,
            kinetic: f64::NAN,
            density_error: f64::NAN,
        };
    }
    let pp = pair_virial_pressure(
        grid,
        &f.pos,
        &f.rho,
        sim.params.k_ff,
        sim.params.ff_profile,
        sim.params.kernel.h(),
        &inner,
    );
    let pv = pressure_virial_pressure(
        grid,
        &f.pos,
        &f.rho,
        &f.p,
        sim.params.m_fluid,
        &sim.params.kernel,
        &inner,
    );
    let n = inner.len() as f64;
    let eos_i: Vec<f64> = inner.iter().map(|&i| f.p[i]).collect();
    let kin_i = kinetic_pressure(&f.vel_half, &f.rho, &inner);
    let mean = |x: &[f64]| volume_mean(x, &f.rho, &inner);
    let (eos, press, pair, kinetic) = (mean(&eos_i), mean(&pv), mean(&pp), mean(&kin_i));
    let density_error = inner
        .iter()
        .map(|&i| f.rho[i] / sim.params.eos.rho0 - 1.0)
        .sum::<f64>()
        / n;
    Centre {
        eos,
        press,
        mech: press + pair + kinetic,
        kinetic,
        density_error,
    }
}

/// The fluid–fluid pair potential of `sim` in SI units, None if the strengths have no SI
/// reading.
pub(super) fn drop_pair_potential<const D: usize>(
    sim: &Simulation<D>,
    cfg: &Config,
) -> Option<PairPotential> {
    s_ff_si(cfg).map(|s| PairPotential {
        s,
        profile: sim.params.ff_profile,
        h: sim.params.kernel.h(),
    })
}

/// The energy route's σ (N/m) of the free drop `sim` as it is now ([`surface_energy`]; `r_eq`
/// its equivalent radius), NaN if the strengths have no SI reading or the drop has no interior.
pub(super) fn drop_sigma_energy<const D: usize>(
    sim: &Simulation<D>,
    cfg: &Config,
    r_eq: f64,
) -> f64 {
    drop_pair_potential(sim, cfg)
        .and_then(|pair| {
            let f = &sim.fluid;
            surface_energy(
                &f.pos,
                &f.rho,
                sim.params.m_fluid,
                &pair,
                &sim.params.eos,
                r_eq,
            )
        })
        .map_or(f64::NAN, |e| e.0)
}

/// One free drop as a farm task ([`free_drop`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FreeDropTask {
    pub base: Config,
    pub mass_mg: f64,
    pub t_end: f64,
}

impl crate::farm::Work for FreeDropTask {
    type Out = Result<FreeDrop, String>;
    const KIND: &'static str = "validate-free-drop";
    fn label(&self) -> String {
        format!(
            "the free drop of {}D {} mg",
            self.base.scene.dim, self.mass_mg
        )
    }
    fn run(&self) -> Self::Out {
        match self.base.scene.dim {
            2 => free_drop::<2>(&self.base, self.mass_mg, self.t_end),
            _ => free_drop::<3>(&self.base, self.mass_mg, self.t_end),
        }
    }
}

/// The Laplace check's result.
#[derive(Clone, Debug, Serialize)]
pub struct Laplace {
    pub drops: Vec<FreeDrop>,
    /// the mechanical centre pressures against 1/R: σ_mech, its intercept (which should
    /// vanish), their errors from the drops' sampling errors ([`line_se`]) and the drops'
    /// scatter about the line ([`LineFit::chi2_nu`]; each drop keeps a tension of its own over a
    /// run; docs/physics.md, finding 31)
    pub mech: LaplaceLine,
    /// the same from the EOS pressure (its intercept the bulk's cohesive compression)
    pub eos: LaplaceLine,
    /// the same mechanical pressures on a line through the origin, P = (D − 1)σ/R: Laplace's
    /// law with no pressure outside a drop, one parameter where `mech` fits two, so each
    /// drop's scatter moves it far less ([`crate::stats::weighted_line_through_origin`];
    /// docs/physics.md, finding 33); meaningful where `mech`'s intercept vanishes
    pub mech_0: LaplaceLine,
    /// the same mechanical pressures against the surface of tension, 1/(R − δ) with
    /// δ = `tension_depth_m` ([`tension_line`]); NaN where no drop has a tension radius
    pub mech_st: LaplaceLine,
    /// δ = the fitted drops' mean R − r_t, how far inside the equivalent radius the tension
    /// acts ([`tension_radius_ratio`]; m), and the lattice spacing Δx (m) it is quoted in
    pub tension_depth_m: f64,
    pub dx_m: f64,
    /// the mean-field prediction (N/m)
    pub sigma_kb: f64,
    /// the energy route's σ (N/m) of the largest drop that stayed stable ([`surface_energy`])
    pub sigma_energy: f64,
    /// the pressure tensor's σ (N/m) of the largest drop that stayed stable
    /// ([`drop_pressure_tensor`], on the contour: [`FreeDrop::tensor_sigma`]) and its standard
    /// error
    pub sigma_virial: f64,
    pub sigma_virial_se: f64,
}

/// A Laplace line read as a tension: P = (D − 1)σ/r + P₀ over the drops.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LaplaceLine {
    /// σ (N/m) and its standard error from the drops' sampling errors
    pub sigma: f64,
    pub sigma_se: f64,
    /// the intercept P₀ (Pa) and its standard error
    pub intercept_pa: f64,
    pub intercept_se_pa: f64,
    pub r2: f64,
    /// the drops' scatter about the line ([`LineFit::chi2_nu`])
    pub chi2_nu: f64,
}

impl LaplaceLine {
    /// The line `fit` of pressure against 1/r, its slope over `factor` = D − 1.
    fn of(fit: &LineFit, factor: f64) -> Self {
        LaplaceLine {
            sigma: fit.slope / factor,
            sigma_se: fit.slope_se / factor,
            intercept_pa: fit.intercept,
            intercept_se_pa: fit.intercept_se,
            r2: fit.r2,
            chi2_nu: fit.chi2_nu,
        }
    }
}

/// The SI pair strength of the fluid–fluid force (N, or N/m in 2D), if the reading has one.
pub fn s_ff_si(cfg: &Config) -> Option<f64> {
    cfg.surface
        .s_unit
        .to_si(cfg.scene.dim)
        .map(|k| k * cfg.surface.s_ff)
}

/// Free drops of `masses` (mg) over `t_end` (s), in parallel, and the fits of their centre
/// pressures against 1/R ([`Laplace::of_drops`]). With `answers`, each drop is kept there as
/// it finishes and a drop kept before is not run again.
pub fn laplace(
    base: &Config,
    masses: &[f64],
    t_end: f64,
    answers: Option<&crate::farm::Answers>,
) -> Result<Laplace, String> {
    let drops = free_drops(std::slice::from_ref(base), masses, t_end, answers)?;
    let drops = drops.into_iter().next().unwrap_or_default();
    Ok(Laplace::of_drops(drops, base))
}

/// The free drops of `masses` (mg) over `t_end` (s) on each parameter set of `bases`, all in
/// one parallel batch: one list per base, in the order of `masses`. The first failed drop is
/// the error.
pub fn free_drops(
    bases: &[Config],
    masses: &[f64],
    t_end: f64,
    answers: Option<&crate::farm::Answers>,
) -> Result<Vec<Vec<FreeDrop>>, String> {
    let tasks: Vec<FreeDropTask> = bases
        .iter()
        .flat_map(|base| {
            masses.iter().map(move |&mass_mg| FreeDropTask {
                base: base.without_wall(),
                mass_mg,
                t_end,
            })
        })
        .collect();
    let drops: Vec<FreeDrop> = crate::farm::map_kept(&tasks, answers, |_, _| {})
        .into_iter()
        .collect::<Result<_, _>>()?;
    Ok(drops
        .chunks(masses.len().max(1))
        .map(<[FreeDrop]>::to_vec)
        .collect())
}

impl Laplace {
    /// The Laplace lines and the surface routes' σ of `drops` run on the parameter set `base`
    /// (its dimension, lattice spacing and mean-field σ): a pure function of the drops, so
    /// that a saved record's drops give the same lines again ([`laplace_seeds_of_folders`]).
    pub fn of_drops(drops: Vec<FreeDrop>, base: &Config) -> Laplace {
        let dim = base.scene.dim;
        let ok: Vec<&FreeDrop> = drops.iter().filter(|d| d.fitted()).collect();
        let inv_r: Vec<f64> = ok.iter().map(|d| 1.0 / d.radius_m).collect();
        let factor = if dim == 3 { 2.0 } else { 1.0 };
        let p_mech: Vec<f64> = ok.iter().map(|d| d.p_mech_pa).collect();
        let p_mech_se: Vec<f64> = ok.iter().map(|d| d.p_mech_se_pa).collect();
        let mech = pressure_line(&inv_r, &p_mech, &p_mech_se);
        let mech_0 = crate::stats::weighted_line_through_origin(&inv_r, &p_mech, &p_mech_se)
            .unwrap_or(LineFit::NAN);
        let eos = pressure_line(
            &inv_r,
            &ok.iter().map(|d| d.p_eos_pa).collect::<Vec<_>>(),
            &ok.iter().map(|d| d.p_eos_se_pa).collect::<Vec<_>>(),
        );
        let (depth, st) = tension_line(dim, &ok, &p_mech, &p_mech_se);
        let kb = mean_field_sigma(base).unwrap_or(f64::NAN);
        let sigma_energy =
            largest_with(&drops, |d| d.sigma_energy).map_or(f64::NAN, |d| d.sigma_energy);
        let (sigma_virial, sigma_virial_se) = largest_with(&drops, |d| d.tensor_sigma().0)
            .map_or((f64::NAN, f64::NAN), FreeDrop::tensor_sigma);
        Laplace {
            sigma_energy,
            sigma_virial,
            sigma_virial_se,
            drops,
            mech: LaplaceLine::of(&mech, factor),
            mech_0: LaplaceLine::of(&mech_0, factor),
            eos: LaplaceLine::of(&eos, factor),
            mech_st: LaplaceLine::of(&st, factor),
            tension_depth_m: depth,
            dx_m: base.dx(),
            sigma_kb: kb,
        }
    }
}

/// The largest of the fitted `drops` whose `value` is a number.
fn largest_with(drops: &[FreeDrop], value: fn(&FreeDrop) -> f64) -> Option<&FreeDrop> {
    drops
        .iter()
        .filter(|d| d.fitted() && value(d).is_finite())
        .max_by(|a, b| a.radius_m.total_cmp(&b.radius_m))
}

/// Where a drop's tension acts, as r_t/R: the radius at which an anisotropy of total
/// ∫(P_N − P_T) dV = σ_V·S(R) holds the normal pressure P_N inside,
/// P_N = (D − 1)σ_V R^{D−1}/r_t^D ([`normal_pressure_at`]).
pub fn tension_radius_ratio(dim: usize, sigma_v: f64, p_normal: f64, r: f64) -> f64 {
    ((dim - 1) as f64 * sigma_v / (r * p_normal)).powf(1.0 / dim as f64)
}

/// A drop's R − r_t (m), how far inside its equivalent radius its tension acts
/// ([`tension_radius_ratio`]); NaN without a positive σ_V and P_N(R/2).
fn tension_depth(dim: usize, d: &FreeDrop) -> f64 {
    let (sigma, p_normal) = (d.tensor_sigma().0, d.tensor_p_normal().0);
    if !(sigma > 0.0 && p_normal > 0.0) {
        return f64::NAN;
    }
    d.radius_m * (1.0 - tension_radius_ratio(dim, sigma, p_normal, d.radius_m))
}

/// The mechanical centre pressures `p` (± `se`) of the fitted drops `ok` against the surface of tension:
/// P = (D − 1)σ/(R − δ), δ the drops' mean [`tension_depth`] (returned, with the line). The
/// mechanical Laplace jump belongs to the radius where the tension acts; the equivalent
/// radius R lies δ outside it, and a line against 1/R over R = 8–25Δx reads the slope
/// 1 + O(δ/R) too steep (docs/physics.md, finding 31). One δ for all drops: each drop's own
/// r_t carries its σ_V's and P_N's noise into x. NaN where no drop has a tension radius.
fn tension_line(dim: usize, ok: &[&FreeDrop], p: &[f64], se: &[f64]) -> (f64, LineFit) {
    let depths = ok
        .iter()
        .map(|d| tension_depth(dim, d))
        .filter(|x| x.is_finite());
    let depth = crate::stats::mean_and_variance(depths).map_or(f64::NAN, |(mean, _)| mean);
    let inv_rs: Vec<f64> = ok.iter().map(|d| 1.0 / (d.radius_m - depth)).collect();
    (depth, pressure_line(&inv_rs, p, se))
}

/// The centre pressures `p` (Pa, ± `se`) against 1/R, each drop weighted by 1/se²
/// ([`weighted_line`]): a small drop's centre holds few particles and its mean is several times
/// noisier than a large drop's, and an unweighted fit lets it set the slope (docs/physics.md,
/// finding 28). Where an error is missing (NaN, zero) the unweighted fit, its errors by
/// [`line_se`]; all NaN with fewer than two drops.
fn pressure_line(inv_r: &[f64], p: &[f64], se: &[f64]) -> LineFit {
    weighted_line(inv_r, p, se).unwrap_or_else(|| {
        let (intercept, slope, r2) = fit_line(inv_r, p).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let (intercept_se, slope_se) = line_se(inv_r, se);
        LineFit {
            intercept,
            slope,
            r2,
            intercept_se,
            slope_se,
            ..LineFit::NAN
        }
    })
}

/// The standard errors (intercept, slope) of a least-squares line over `x` whose values y
/// carry independent errors `se`: both are linear in y, a = Σ (1/n − x̄(xᵢ − x̄)/Sxx) yᵢ and
/// b = Σ (xᵢ − x̄)/Sxx yᵢ, so each error is √(Σ cᵢ² seᵢ²) with its weights cᵢ. NaN with fewer
/// than two points or an unknown error.
pub fn line_se(x: &[f64], se: &[f64]) -> (f64, f64) {
    if x.len() < 2 || se.iter().any(|s| !s.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let err = |c: &dyn Fn(f64) -> f64| {
        x.iter()
            .zip(se)
            .map(|(&v, s)| (c(v) * s).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    (
        err(&|v| 1.0 / n - mx * (v - mx) / sxx),
        err(&|v| (v - mx) / sxx),
    )
}

/// A value of every free drop to `digits` decimals, smallest first, for a row's note:
/// "0.0716 / 0.0722 / …".
fn each_drop(lap: &Laplace, digits: usize, value: impl Fn(&FreeDrop) -> f64) -> String {
    let each: Vec<String> = lap
        .drops
        .iter()
        .map(|d| format!("{:.*}", digits, value(d)))
        .collect();
    each.join(" / ")
}

/// A line's error `se` with the drops' scatter about it, for a row's note: × √χ²_ν where the
/// drops scatter more than their sampling errors say (the Birge ratio; never below `se`);
/// "" for a line through two drops, which shows no scatter.
fn scatter_note(chi2_nu: f64, se: f64, digits: usize, unit: &str) -> String {
    if !chi2_nu.is_finite() {
        return String::new();
    }
    let k = chi2_nu.sqrt();
    format!(
        ", ± {:.*} {unit} with the drops' scatter about the line (√χ²_ν = {k:.2})",
        digits,
        se * k.max(1.0)
    )
}

/// A line's σ against the energy route's σ_E, for its row's note ("" without a σ_E): the
/// liquid's tension read independently of its centre pressures and of the mean-field formula,
/// the second estimate a Laplace line may be judged against (the liquid issue's criterion).
fn energy_note(lap: &Laplace, sigma: f64) -> String {
    let e = lap.sigma_energy;
    if !(e.is_finite() && e > 0.0 && sigma.is_finite()) {
        return String::new();
    }
    format!("; {:.3} of the energy route's σ_E ({e:.4} N/m)", sigma / e)
}

/// The kinetic pressure's range over the drops, for the mechanical row's note ("" when no
/// drop has one: a record of an older build).
fn kinetic_note(lap: &Laplace) -> String {
    let k: Vec<f64> = lap
        .drops
        .iter()
        .map(|d| d.p_kin_pa)
        .filter(|p| p.is_finite())
        .collect();
    if k.is_empty() {
        return String::new();
    }
    let lo = k.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = k.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("; its kinetic part ρ (v − v̄)²/D {lo:.1}–{hi:.1} Pa")
}

/// The smallest drop's Laplace jump (D − 1)|σ_mech|/R (Pa), the scale the mechanical line's
/// intercept is judged against (issue's bar: below 10 % of it).
pub fn smallest_jump(lap: &Laplace, dim: usize) -> f64 {
    lap.drops
        .iter()
        .map(|d| (dim - 1) as f64 * lap.mech.sigma.abs() / d.radius_m)
        .fold(f64::INFINITY, f64::min)
}

/// The names of the Laplace rows, shared by one run's rows ([`laplace_checks`]) and the rows
/// over seeds (`laplace_seeds::ROUTES`), which add ", mean over N seeds".
pub mod row {
    /// the mechanical centre pressures against 1/R
    pub const MECH_LINE: &str =
        "σ_eff from the mechanical centre pressure (Laplace fit against 1/R) / mean-field σ";
    /// the same pressures through the origin
    pub const MECH_ORIGIN: &str = "σ_eff from the mechanical centre pressure through the origin, P = (D − 1)σ/R / mean-field σ";
    /// the same pressures against the surface of tension
    pub const MECH_TENSION_SURFACE: &str = "σ_eff from the mechanical centre pressure against the surface of tension 1/(R − δ) / mean-field σ";
    /// the EOS centre pressures against 1/R
    pub const EOS_LINE: &str = "σ_eff from the EOS centre pressure / mean-field σ";
    /// the energy route's σ_E
    pub const ENERGY_ROUTE: &str =
        "σ_eff from the free drops' surface energy (energy route) / mean-field σ";
    /// the virial route's σ_V
    pub const VIRIAL_ROUTE: &str =
        "σ_eff from the free drops' pressure tensor ∫(P_N − P_T) (virial route) / mean-field σ";
    /// the mechanical line's intercept
    pub const MECH_INTERCEPT: &str =
        "intercept of the mechanical pressure fit / smallest Laplace jump";
}

/// The Laplace check's rows: σ_eff from the mechanical centre pressures (the line against 1/R,
/// the line through the origin, the line against the surface of tension) and the EOS ones
/// against the mean-field σ, the mechanical fit's intercept against the smallest Laplace
/// jump, σ_eff against water's.
pub fn laplace_checks(lap: &Laplace, dim: usize) -> Vec<Check> {
    let mut checks = Vec::new();
    let sigma = lap.mech.sigma;
    checks.push(Check::ratio(
        row::MECH_LINE,
        sigma,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "{} of {} drops fitted (the stable ones, each weighted by 1/se²), r² = {:.3}; ± {:.4} N/m from the drops' sampling errors{}{}{}",
            lap.drops.iter().filter(|d| d.fitted()).count(),
            lap.drops.len(),
            lap.mech.r2,
            lap.mech.sigma_se,
            scatter_note(lap.mech.chi2_nu, lap.mech.sigma_se, 4, "N/m"),
            kinetic_note(lap),
            energy_note(lap, sigma)
        ),
    ));
    let zero = &lap.mech_0;
    checks.push(Check::ratio(
        row::MECH_ORIGIN,
        zero.sigma,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "Laplace's law without an offset: the drops' P_mech R/(D − 1) weighted by 1/se², each, smallest first: {} of the mean field; ± {:.4} N/m from the drops' sampling errors{}{}; holds where the line's intercept vanishes (its row)",
            each_drop(lap, 3, |d| d.p_mech_pa * d.radius_m / (dim - 1) as f64 / lap.sigma_kb),
            zero.sigma_se,
            scatter_note(zero.chi2_nu, zero.sigma_se, 4, "N/m"),
            energy_note(lap, zero.sigma),
        ),
    ));
    let st = &lap.mech_st;
    if st.sigma.is_finite() {
        let dx = lap.dx_m;
        checks.push(Check::ratio(
            row::MECH_TENSION_SURFACE,
            st.sigma,
            lap.sigma_kb,
            "N/m",
            (0.9, 1.1),
            format!(
                "δ = the drops' mean R − r_t = {:.2}Δx (each, smallest first: {}Δx), the depth at which the tension acts; r² = {:.3}; ± {:.4} N/m{}; intercept {:.1} ± {:.1} Pa{}",
                lap.tension_depth_m / dx,
                each_drop(lap, 2, |d| tension_depth(dim, d) / dx),
                st.r2,
                st.sigma_se,
                scatter_note(st.chi2_nu, st.sigma_se, 4, "N/m"),
                st.intercept_pa,
                st.intercept_se_pa,
                energy_note(lap, st.sigma)
            ),
        ));
    }
    checks.push(Check::ratio(
        row::EOS_LINE,
        lap.eos.sigma,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "r² = {:.3}; ± {:.4} N/m from the drops' sampling errors; intercept {:.1} Pa (the bulk's cohesive compression){}",
            lap.eos.r2,
            lap.eos.sigma_se,
            lap.eos.intercept_pa,
            energy_note(lap, lap.eos.sigma)
        ),
    ));
    checks.push(Check::ratio(
        row::ENERGY_ROUTE,
        lap.sigma_energy,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "the largest stable drop's excess energy over its bulk's per area; each drop, smallest first: {} N/m",
            each_drop(lap, 4, |d| d.sigma_energy)
        ),
    ));
    checks.push(Check::ratio(
        row::VIRIAL_ROUTE,
        lap.sigma_virial,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "the largest stable drop's, each pair's share along its segment (the Irving–Kirkwood contour), ± {:.4} N/m (batch means); the Laplace slope σ_mech is {:.2}× it; each drop, smallest first: {} N/m; with the shares at the pairs' ends: {} N/m",
            lap.sigma_virial_se,
            sigma / lap.sigma_virial,
            each_drop(lap, 4, |d| d.tensor_sigma().0),
            each_drop(lap, 4, |d| d.sigma_virial)
        ),
    ));
    if let Some(d) = largest_with(&lap.drops, |d| d.tensor_p_normal().0) {
        let each: Vec<String> = lap
            .drops
            .iter()
            .map(|d| {
                let (sigma, p_normal) = (d.tensor_sigma().0, d.tensor_p_normal().0);
                format!(
                    "{:.3} (at the ends {:.3}) at r_t/R {:.3}",
                    p_normal / d.p_mech_pa,
                    d.p_normal_pa / d.p_mech_pa,
                    tension_radius_ratio(dim, sigma, p_normal, d.radius_m)
                )
            })
            .collect();
        let (p_normal, p_normal_se) = d.tensor_p_normal();
        checks.push(Check::ratio(
            "mechanical balance: the surface's normal pressure P_N(R/2) / the centre's P_mech",
            p_normal,
            d.p_mech_pa,
            "Pa",
            (0.9, 1.1),
            format!(
                "the largest stable drop's, {:.1} ± {:.1} against {:.1} ± {:.1} Pa; P_N(R/2) = (D − 1)∫(P_N − P_T)/r dr outside R/2, each pair's share along its segment (the Irving–Kirkwood contour); each drop, smallest first, with the shares at the pairs' ends in brackets and the radius r_t where its tension acts: {}",
                p_normal,
                p_normal_se,
                d.p_mech_pa,
                d.p_mech_se_pa,
                each.join(" / ")
            ),
        ));
    }
    checks.push(Check::within(
        row::MECH_INTERCEPT,
        lap.mech.intercept_pa / smallest_jump(lap, dim),
        (-0.1, 0.1),
        format!(
            "{:.1} ± {:.1} Pa (the drops' sampling errors){}; should vanish: no pressure outside a drop",
            lap.mech.intercept_pa,
            lap.mech.intercept_se_pa,
            scatter_note(lap.mech.chi2_nu, lap.mech.intercept_se_pa, 1, "Pa")
        ),
    ));
    checks.push(Check::ratio(
        "σ_eff / water's surface tension",
        sigma,
        WATER_SIGMA,
        "N/m",
        (0.5, 2.0),
        "what the strengths mean physically",
    ));
    checks
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tension T·S(r_t) held at r_t = 0.9R reads σ_V = T (r_t/R)^{D−1} over S(R) and holds
    /// P_N = (D − 1)T/r_t inside: the two give r_t back.
    #[test]
    fn the_tension_radius_is_where_the_anisotropy_holds_the_jump() {
        let (t, r, r_t): (f64, f64, f64) = (0.07, 2e-3, 1.8e-3);
        for dim in [2usize, 3] {
            let sigma_v = t * (r_t / r).powi(dim as i32 - 1);
            let p_normal = (dim - 1) as f64 * t / r_t;
            let got = tension_radius_ratio(dim, sigma_v, p_normal, r);
            assert!((got - 0.9).abs() < 1e-12, "{dim}D: {got}");
        }
    }

    /// A free drop of radius `r` whose tension `t` acts at r − δ: its centre holds
    /// (D − 1)t/(r − δ), its anisotropy reads σ_V = t((r − δ)/r)^{D−1}, and P_N(R/2) is the
    /// centre's pressure.
    fn drop_held_at(dim: usize, r: f64, t: f64, delta: f64, se: f64) -> FreeDrop {
        let p = (dim - 1) as f64 * t / (r - delta);
        FreeDrop {
            mass_mg: 1.0,
            n_fluid: 100,
            radius_m: r,
            p_eos_pa: f64::NAN,
            p_mech_pa: p,
            p_press_pa: f64::NAN,
            p_kin_pa: f64::NAN,
            p_mech_se_pa: se,
            p_eos_se_pa: f64::NAN,
            samples: 200,
            centre_density_error: 0.0,
            stable: true,
            sigma_energy: f64::NAN,
            sigma_virial: t * ((r - delta) / r).powi(dim as i32 - 1),
            sigma_virial_se: f64::NAN,
            p_normal_pa: p,
            p_normal_se_pa: f64::NAN,
            sigma_virial_contour: f64::NAN,
            sigma_virial_contour_se: f64::NAN,
            p_normal_contour_pa: f64::NAN,
            p_normal_contour_se_pa: f64::NAN,
        }
    }

    /// The rows read the pressure tensor on the contour where a record has it, at the pairs'
    /// ends where it does not (a record of an older build), and the tension radius with it.
    #[test]
    fn the_tensor_rows_read_the_contour_where_the_record_has_it() {
        let ends = drop_held_at(3, 2e-3, 0.07, 1e-4, 1.0);
        assert_eq!(ends.tensor_sigma().0, ends.sigma_virial);
        assert_eq!(ends.tensor_p_normal().0, ends.p_normal_pa);
        let contour = FreeDrop {
            sigma_virial_contour: 0.07,
            sigma_virial_contour_se: 0.001,
            p_normal_contour_pa: 2.0 * 0.07 / 2e-3,
            p_normal_contour_se_pa: 0.5,
            ..ends.clone()
        };
        assert_eq!(contour.tensor_sigma(), (0.07, 0.001));
        assert_eq!(contour.tensor_p_normal(), (70.0, 0.5));
        // a tension 0.07 holding 2σ/R acts at R itself
        assert!(tension_depth(3, &contour).abs() < 1e-15);
        assert!((tension_depth(3, &ends) - 1e-4).abs() < 1e-15);
    }

    /// Drops whose tension acts δ inside R give δ back and, against 1/(R − δ), the slope
    /// (D − 1)t with no intercept; against 1/R the same pressures read a steeper line with a
    /// negative intercept. A drop without a tensor reading is left out of δ.
    #[test]
    fn the_surface_of_tension_line_holds_the_tension_where_it_acts() {
        let (t, delta) = (0.07, 1.3e-4);
        let se = [4.0, 3.0, 2.0, 1.5];
        for dim in [2usize, 3] {
            let k = (dim - 1) as f64;
            let mut drops: Vec<FreeDrop> = [1.2e-3, 1.6e-3, 2.4e-3, 3.2e-3]
                .iter()
                .zip(se)
                .map(|(&r, se)| drop_held_at(dim, r, t, delta, se))
                .collect();
            drops[1].p_normal_pa = f64::NAN;
            let ok: Vec<&FreeDrop> = drops.iter().collect();
            let p: Vec<f64> = drops.iter().map(|d| d.p_mech_pa).collect();
            let (depth, line) = tension_line(dim, &ok, &p, &se);
            assert!((depth - delta).abs() < 1e-15, "{dim}D: δ {depth}");
            assert!(
                line.chi2_nu < 1e-12,
                "{dim}D: on the line, no scatter: {line:?}"
            );
            assert!((line.slope / k - t).abs() < 1e-12, "{dim}D: {line:?}");
            assert!(line.intercept.abs() < 1e-9, "{dim}D: {line:?}");
            let inv_r: Vec<f64> = drops.iter().map(|d| 1.0 / d.radius_m).collect();
            let plain = pressure_line(&inv_r, &p, &se);
            assert!(
                plain.slope / k > 1.05 * t && plain.intercept < 0.0,
                "{plain:?}"
            );
        }
        let cold = drop_held_at(3, 1e-3, t, delta, 1.0);
        let none = FreeDrop {
            sigma_virial: f64::NAN,
            ..cold
        };
        assert!(
            tension_line(3, &[&none, &none], &[1.0; 2], &[1.0; 2])
                .0
                .is_nan()
        );
    }

    /// Every route read over seeds is one row of a single run's table, by the same name, so a
    /// seed row and the run's row it averages are found by one string.
    #[test]
    fn each_route_over_seeds_names_a_row_of_one_run() {
        let base = Config::defaults(3).unwrap();
        let drops = [1.2e-3, 1.6e-3, 2.4e-3]
            .iter()
            .map(|&r| FreeDrop {
                sigma_energy: 0.05,
                ..drop_held_at(3, r, 0.07, 1e-4, 1.0)
            })
            .collect();
        let checks = laplace_checks(&Laplace::of_drops(drops, &base), 3);
        for route in &super::super::laplace_seeds::ROUTES {
            let n = checks.iter().filter(|c| c.check == route.name).count();
            assert_eq!(n, 1, "{}", route.name);
        }
    }

    /// Each Laplace line's row gives its σ as a multiple of the energy route's σ_E too (the
    /// largest drop's), and says nothing of it without one.
    #[test]
    fn the_laplace_lines_are_read_against_the_energy_route_too() {
        let base = Config::defaults(3).unwrap();
        let t = 0.07;
        let drops: Vec<FreeDrop> = [1.2e-3, 1.6e-3, 2.4e-3]
            .iter()
            .map(|&r| FreeDrop {
                sigma_energy: t / 1.25,
                p_eos_pa: 1000.0 + 2.0 * t / r,
                p_eos_se_pa: 1.0,
                ..drop_held_at(3, r, t, 0.0, 1.0)
            })
            .collect();
        let lines = [
            row::MECH_LINE,
            row::MECH_ORIGIN,
            row::MECH_TENSION_SURFACE,
            row::EOS_LINE,
        ];
        let lap = Laplace::of_drops(drops.clone(), &base);
        let checks = laplace_checks(&lap, 3);
        for name in lines {
            let c = checks.iter().find(|c| c.check == name).expect(name);
            assert!(
                c.note
                    .contains("; 1.250 of the energy route's σ_E (0.0560 N/m)"),
                "{name}: {}",
                c.note
            );
        }
        let without: Vec<FreeDrop> = drops
            .into_iter()
            .map(|d| FreeDrop {
                sigma_energy: f64::NAN,
                ..d
            })
            .collect();
        let lap = Laplace::of_drops(without, &base);
        assert!(
            laplace_checks(&lap, 3)
                .iter()
                .all(|c| !c.note.contains("σ_E (")),
            "no σ_E, no comparison"
        );
    }

    /// The scatter's note: √χ²_ν = 2 doubles the error, a line closer than its errors keeps
    /// it, two drops add nothing.
    #[test]
    fn the_scatter_note_widens_the_error_by_the_birge_ratio() {
        assert_eq!(
            scatter_note(4.0, 0.01, 4, "N/m"),
            ", ± 0.0200 N/m with the drops' scatter about the line (√χ²_ν = 2.00)"
        );
        assert!(scatter_note(0.25, 1.5, 1, "Pa").starts_with(", ± 1.5 Pa "));
        assert_eq!(scatter_note(f64::NAN, 0.01, 4, "N/m"), "");
    }

    #[test]
    fn free_drop_pressures_are_sampled_after_an_agitated_start() {
        // no agitated start: the second half of the run, 1/400 of it apart
        assert_eq!(pressure_samples(0.03, 0.0, 1e-6), (0.015, 0.03 / 400.0));
        // ν_start until 0.05 s, then 0.03 s: from 0.065 s on
        let (t0, every) = pressure_samples(0.08, 0.05, 1e-6);
        assert!((t0 - 0.065).abs() < 1e-15 && (every - 0.03 / 400.0).abs() < 1e-15);
        // an agitated start longer than the run: samples at the end only, one step apart
        assert_eq!(pressure_samples(0.01, 0.05, 1e-6), (0.01, 1e-6));
        // a short run keeps 400 samples, closer together
        assert_eq!(pressure_samples(0.06, 0.05, 1e-6).1, (0.06 - 0.05) / 400.0);
        // five times the full plan's 0.03 s: five times the samples at its spacing
        let (t0, every) = pressure_samples(0.2, 0.05, 1e-6);
        assert!((t0 - 0.125).abs() < 1e-15, "{t0}");
        assert!((every - 0.03 / 400.0).abs() < 1e-15, "{every}");
        assert_eq!(((0.2 - 0.05) / every).round(), 2000.0);
    }

    /// ρ|v − v̄|²/D: zero for a drop that moves as a whole, and the formula for two particles
    /// moving apart along one axis (3D: |v − v̄|² = 1 m²/s², ρ = 1000 → 333.3 Pa).
    #[test]
    fn the_kinetic_pressure_is_the_motion_about_the_drops() {
        let vel = vec![[0.3, -0.2, 0.1]; 4];
        let rho = vec![1000.0; 4];
        assert!(
            kinetic_pressure::<3>(&vel, &rho, &[0, 1, 2, 3])
                .iter()
                .all(|p| p.abs() < 1e-12)
        );
        let vel = vec![[1.5, 0.0, 0.0], [-0.5, 0.0, 0.0]];
        let p = kinetic_pressure::<3>(&vel, &[1000.0, 1000.0], &[0, 1]);
        assert!(p.iter().all(|p| (p - 1000.0 / 3.0).abs() < 1e-9), "{p:?}");
    }

    /// The volume mean weights each particle by m/ρ: equal densities give the plain mean; a
    /// denser particle (a smaller volume) counts less. Two particles of ρ 1000 and 1010 kg/m³
    /// whose pressures are (ρ/m)·X with one virial X read X/V̄ exactly, where the plain mean of
    /// the pressures reads more (the covariance of ρ with the pressure).
    #[test]
    fn the_volume_mean_is_the_regions_virial_over_its_volume() {
        assert!((volume_mean(&[1.0, 3.0], &[1000.0, 1000.0], &[0, 1]) - 2.0).abs() < 1e-15);
        let rho = [7.0, 1000.0, 1010.0];
        let got = volume_mean(&[1.0, 2.0], &rho, &[1, 2]);
        let want = (1.0 / 1000.0 + 2.0 / 1010.0) / (1.0 / 1000.0 + 1.0 / 1010.0);
        assert!((got - want).abs() < 1e-15, "{got} {want}");
        assert!(got < 1.5);
        // one virial X = 1 at both particles: pressures ρ·X; the volume mean is 2/(1/1000 +
        // 1/1010), the harmonic mean of the densities, below their plain mean
        let (a, b) = (1000.0, 1010.0);
        let got = volume_mean(&[a, b], &rho, &[1, 2]);
        assert!((got - 2.0 / (1.0 / a + 1.0 / b)).abs() < 1e-9, "{got}");
        assert!(got < 0.5 * (a + b));
    }

    /// The line's standard errors: two points at x = ±1 with errors 3 and 4 give 5/2 for both
    /// (a and b are the half sum and half difference); equal errors s at n points give the
    /// textbook s/√Sxx and s √(1/n + x̄²/Sxx); an unknown error gives NaN.
    #[test]
    fn the_line_errors_propagate_the_points_errors() {
        let (a, b) = line_se(&[-1.0, 1.0], &[3.0, 4.0]);
        assert!(
            (a - 2.5).abs() < 1e-12 && (b - 2.5).abs() < 1e-12,
            "{a} {b}"
        );
        let x = [1.0, 2.0, 3.0, 4.0];
        let sxx: f64 = 5.0;
        let (a, b) = line_se(&x, &[2.0; 4]);
        assert!((b - 2.0 / sxx.sqrt()).abs() < 1e-12, "{b}");
        assert!(
            (a - 2.0 * (0.25 + 2.5f64.powi(2) / sxx).sqrt()).abs() < 1e-12,
            "{a}"
        );
        assert!(line_se(&x, &[2.0, f64::NAN, 2.0, 2.0]).1.is_nan());
        assert!(line_se(&[1.0], &[1.0]).0.is_nan());
    }
}
