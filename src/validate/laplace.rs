//! Free drops (no wall, no gravity): σ_eff from the Laplace pressure against 1/R (mechanical and EOS centre pressures) and from each drop's surface energy.

use super::*;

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
    /// the mechanical pressure P + P_pair there (Pa)
    pub p_mech_pa: f64,
    /// mean ρ/ρ₀ − 1 within R/2 of the centre
    pub centre_density_error: f64,
    pub stable: bool,
    /// σ from the drop's energy at the end of the run ([`surface_energy`]; N/m), NaN if it
    /// blew up or the strengths have no SI reading
    #[serde(default = "nan")]
    pub sigma_energy: f64,
}

pub(super) fn free_config(base: &Config, mass_mg: f64, t_end: f64) -> Config {
    let mut c = base.clone();
    c.scene.mass_mg = mass_mg;
    c.wall.enabled = false;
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
    let (mut pe, mut pm, mut de, mut k) = (0.0, 0.0, 0.0, 0usize);
    let mut stable = true;
    while sim.time() < t_end - 1e-6 * cfg.sph.dt {
        if sim.step().is_err() {
            stable = false;
            break;
        }
        if sim.time() >= next {
            next += every;
            let (a, b, c) = centre_pressures(&sim, r_eq);
            pe += a;
            pm += b;
            de += c;
            k += 1;
        }
    }
    let k = k.max(1) as f64;
    let sigma_energy = if stable {
        drop_sigma_energy(&sim, &cfg, r_eq)
    } else {
        f64::NAN
    };
    Ok(FreeDrop {
        mass_mg,
        n_fluid: n,
        radius_m: r_eq,
        p_eos_pa: pe / k,
        p_mech_pa: pm / k,
        centre_density_error: de / k,
        stable,
        sigma_energy,
    })
}

/// When a free drop's pressures are sampled: (first sample, interval), 40 samples over the run
/// after an agitated start that lasts `settle` (s), the second half of them kept.
fn pressure_samples(t_end: f64, settle: f64, dt: f64) -> (f64, f64) {
    let settle = settle.min(t_end);
    (
        settle + 0.5 * (t_end - settle),
        ((t_end - settle) / 40.0).max(dt),
    )
}

/// (EOS pressure, mechanical pressure, ρ/ρ₀ − 1) averaged over the particles within R/2 of the
/// centre of mass.
fn centre_pressures<const D: usize>(sim: &Simulation<D>, r_eq: f64) -> (f64, f64, f64) {
    let f = &sim.fluid;
    let inner = interior(&f.pos, r_eq);
    if inner.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let pp = pair_virial_pressure(
        &f.pos,
        &f.rho,
        sim.params.k_ff,
        sim.params.ff_profile,
        sim.params.kernel.h(),
        &inner,
    );
    let n = inner.len() as f64;
    let pe = inner.iter().map(|&i| f.p[i]).sum::<f64>() / n;
    let pm = pe + pp.iter().sum::<f64>() / n;
    let de = inner
        .iter()
        .map(|&i| f.rho[i] / sim.params.eos.rho0 - 1.0)
        .sum::<f64>()
        / n;
    (pe, pm, de)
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
    /// σ from the mechanical pressure's slope (N/m), its intercept (Pa) and r²
    pub sigma_mech: f64,
    pub intercept_mech_pa: f64,
    pub r2_mech: f64,
    /// the same from the EOS pressure
    pub sigma_eos: f64,
    pub intercept_eos_pa: f64,
    pub r2_eos: f64,
    /// the mean-field prediction (N/m)
    pub sigma_kb: f64,
    /// the energy route's σ (N/m) of the largest drop that stayed stable ([`surface_energy`])
    pub sigma_energy: f64,
}

/// The SI pair strength of the fluid–fluid force (N, or N/m in 2D), if the reading has one.
pub fn s_ff_si(cfg: &Config) -> Option<f64> {
    cfg.surface
        .s_unit
        .to_si(cfg.scene.dim)
        .map(|k| k * cfg.surface.s_ff)
}

/// Free drops of `masses` (mg) over `t_end` (s), in parallel, and the fits of their centre
/// pressures against 1/R. With `answers`, each drop is kept there as it finishes and a drop
/// kept before is not run again.
pub fn laplace(
    base: &Config,
    masses: &[f64],
    t_end: f64,
    answers: Option<&crate::farm::Answers>,
) -> Result<Laplace, String> {
    let dim = base.scene.dim;
    let tasks: Vec<FreeDropTask> = masses
        .iter()
        .map(|&mass_mg| FreeDropTask {
            base: base.clone(),
            mass_mg,
            t_end,
        })
        .collect();
    let drops: Vec<FreeDrop> = crate::farm::map_kept(&tasks, answers, |_, _| {})
        .into_iter()
        .collect::<Result<_, _>>()?;
    let ok: Vec<&FreeDrop> = drops
        .iter()
        .filter(|d| d.stable && d.p_mech_pa.is_finite())
        .collect();
    let inv_r: Vec<f64> = ok.iter().map(|d| 1.0 / d.radius_m).collect();
    let factor = if dim == 3 { 2.0 } else { 1.0 };
    let fit = |y: Vec<f64>| fit_line(&inv_r, &y).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let (am, bm, rm) = fit(ok.iter().map(|d| d.p_mech_pa).collect());
    let (ae, be, re) = fit(ok.iter().map(|d| d.p_eos_pa).collect());
    let kb = mean_field_sigma(base).unwrap_or(f64::NAN);
    let sigma_energy = ok
        .iter()
        .filter(|d| d.sigma_energy.is_finite())
        .max_by(|a, b| a.radius_m.total_cmp(&b.radius_m))
        .map_or(f64::NAN, |d| d.sigma_energy);
    Ok(Laplace {
        sigma_energy,
        drops,
        sigma_mech: bm / factor,
        intercept_mech_pa: am,
        r2_mech: rm,
        sigma_eos: be / factor,
        intercept_eos_pa: ae,
        r2_eos: re,
        sigma_kb: kb,
    })
}

/// The Laplace check's rows: σ_eff from the mechanical and the EOS centre pressures against the
/// mean-field σ, the mechanical fit's intercept against the smallest Laplace jump, σ_eff
/// against water's.
pub fn laplace_checks(lap: &Laplace, dim: usize) -> Vec<Check> {
    let mut checks = Vec::new();
    let sigma = lap.sigma_mech;
    checks.push(Check::ratio(
        "σ_eff from the mechanical centre pressure (Laplace fit) / mean-field σ",
        sigma,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!("{} drops, r² = {:.3}", lap.drops.len(), lap.r2_mech),
    ));
    checks.push(Check::ratio(
        "σ_eff from the EOS centre pressure / mean-field σ",
        lap.sigma_eos,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "r² = {:.3}; intercept {:.1} Pa (the bulk's cohesive compression)",
            lap.r2_eos, lap.intercept_eos_pa
        ),
    ));
    let each: Vec<String> = lap
        .drops
        .iter()
        .map(|d| format!("{:.4}", d.sigma_energy))
        .collect();
    checks.push(Check::ratio(
        "σ_eff from the free drops' surface energy (energy route) / mean-field σ",
        lap.sigma_energy,
        lap.sigma_kb,
        "N/m",
        (0.9, 1.1),
        format!(
            "the largest stable drop's excess energy over its bulk's per area; each drop, smallest first: {} N/m",
            each.join(" / ")
        ),
    ));
    let smallest_jump = lap
        .drops
        .iter()
        .map(|d| (dim - 1) as f64 * sigma.abs() / d.radius_m)
        .fold(f64::INFINITY, f64::min);
    let mut c = Check::ratio(
        "intercept of the mechanical pressure fit / smallest Laplace jump",
        lap.intercept_mech_pa / smallest_jump,
        0.0,
        "",
        (0.0, 0.0),
        format!(
            "{:.1} Pa; should vanish: no pressure outside a drop",
            lap.intercept_mech_pa
        ),
    );
    c.ratio = f64::NAN;
    c.verdict = Verdict::judge(c.measured.is_finite().then(|| c.measured.abs() < 0.1));
    checks.push(c);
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

    #[test]
    fn free_drop_pressures_are_sampled_after_an_agitated_start() {
        // no agitated start: the second half of the run, 1/40 of it apart
        assert_eq!(pressure_samples(0.03, 0.0, 1e-6), (0.015, 0.03 / 40.0));
        // ν_start until 0.05 s, then 0.03 s: from 0.065 s on
        let (t0, every) = pressure_samples(0.08, 0.05, 1e-6);
        assert!((t0 - 0.065).abs() < 1e-15 && (every - 0.03 / 40.0).abs() < 1e-15);
        // an agitated start longer than the run: samples at the end only, one step apart
        assert_eq!(pressure_samples(0.01, 0.05, 1e-6), (0.01, 1e-6));
    }
}
