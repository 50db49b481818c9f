//! The Rayleigh oscillation over drop sizes and kick strengths (`dropcal validate --rayleigh`):
//! whether the l = 2 frequency approaches the one the drop's own tension predicts as the drop
//! grows in supports (a surface layer about a support thick is a large part of a drop a few
//! supports across), whether it depends on the kick (a linear mode does not), and how fast it
//! decays against the viscous rate of a drop of the configured laminar ν.

use super::*;

/// The kick of a sweep's run of strength 1: an l = 2 strain rate ε of this fraction of the
/// mean-field l = 2 frequency of the drop's own radius (the full plan's kick is this fraction of
/// the frequency at a radius of 1.3 mm, about a 10 mg drop's in 3D).
pub const RAYLEIGH_KICK: f64 = 0.05;

/// The σ (N/m) whose Rayleigh frequency ([`rayleigh_omega`]) is `omega0`: the inverse,
/// σ = ω₀² ρ R³ / 8 (3D) or / 6 (2D).
pub fn dynamic_sigma(dim: usize, omega0: f64, rho: f64, r: f64) -> f64 {
    let k = if dim == 3 { 8.0 } else { 6.0 };
    omega0 * omega0 * rho * r.powi(3) / k
}

/// The viscous decay rate (1/s) of the l = 2 mode of a drop of kinematic viscosity `nu` and
/// radius `r` in the limit of small viscosity (the dissipation of the inviscid mode's potential
/// flow): (l − 1)(2l + 1) ν / R² = 5ν/R² for a sphere (Lamb), 2n(n − 1) ν / R² = 4ν/R² for
/// the n = 2 mode of a cylinder (2D).
pub fn viscous_decay(dim: usize, nu: f64, r: f64) -> f64 {
    let k = if dim == 3 { 5.0 } else { 4.0 };
    k * nu / (r * r)
}

/// One run of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RayleighRun {
    pub mass_mg: f64,
    /// the kick relative to [`RAYLEIGH_KICK`]
    pub kick: f64,
    /// its strain rate ε (1/s)
    pub eps: f64,
    /// the drop's oscillation; None if the run failed (`error` says where and why)
    pub rayleigh: Option<Rayleigh>,
    pub error: Option<String>,
}

/// A sweep: its runs, in the order of masses then kicks, and what they are compared with.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RayleighSweep {
    pub dim: usize,
    pub rho0: f64,
    /// the kernel support h (m)
    pub h_m: f64,
    /// the laminar ν after the agitated start (m²/s); None for the artificial viscosity
    pub nu: Option<f64>,
    /// the mean-field σ of the strengths (N/m)
    pub sigma_kb: f64,
    /// the relaxation before the kick (s)
    pub t_relax: f64,
    /// the observation, in periods of the mean-field frequency
    pub periods: f64,
    pub runs: Vec<RayleighRun>,
}

/// One run of a sweep as a farm task: the drop of `mass_mg` relaxed for `t_relax`, kicked with
/// `kick` × [`RAYLEIGH_KICK`] of its mean-field frequency and followed for `periods` of it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RayleighTask {
    pub base: Config,
    pub mass_mg: f64,
    pub kick: f64,
    pub t_relax: f64,
    pub periods: f64,
}

impl RayleighTask {
    /// Its strain rate ε (1/s) and observation time (s) for a drop of equivalent radius `r` (m):
    /// `kick` × [`RAYLEIGH_KICK`] of the drop's mean-field frequency, `periods` of it.
    fn kick_and_time(&self, r: f64) -> Result<(f64, f64), String> {
        let sigma = mean_field_sigma(&self.base)
            .filter(|s| s.is_finite() && *s > 0.0)
            .ok_or(
                "a Rayleigh sweep needs strengths with an SI reading and a positive mean-field σ",
            )?;
        let w = rayleigh_omega(self.base.scene.dim, sigma, self.base.fluid.rho0, r);
        Ok((
            RAYLEIGH_KICK * self.kick * w,
            self.periods * 2.0 * std::f64::consts::PI / w,
        ))
    }
}

impl crate::farm::Work for RayleighTask {
    type Out = RayleighRun;
    const KIND: &'static str = "validate-rayleigh";
    fn label(&self) -> String {
        format!(
            "the Rayleigh drop of {}D {} mg, kick {}",
            self.base.scene.dim, self.mass_mg, self.kick
        )
    }
    fn run(&self) -> RayleighRun {
        let mut out = RayleighRun {
            mass_mg: self.mass_mg,
            kick: self.kick,
            eps: f64::NAN,
            rayleigh: None,
            error: None,
        };
        let eps = std::cell::Cell::new(f64::NAN);
        let result = rayleigh_with(&self.base, self.mass_mg, self.t_relax, |r| {
            let (e, t_obs) = self.kick_and_time(r)?;
            eps.set(e);
            Ok((e, t_obs))
        });
        out.eps = eps.get();
        match result {
            Ok(r) => out.rayleigh = Some(r),
            Err(e) => out.error = Some(e),
        }
        out
    }
    fn cost(&self) -> f64 {
        // particles × steps: the mass times the observation, which grows as R^{3/2}
        self.mass_mg.powf(1.5)
    }
}

/// Every drop of `masses` (mg) at every kick strength of `kicks`, relaxed as in the full plan
/// (past the agitated start) and followed for `periods` mean-field periods, on the farm (each
/// run kept in `answers` as it finishes; a run kept before is not run again).
pub fn rayleigh_sweep(
    base: &Config,
    plan: &Plan,
    masses: &[f64],
    kicks: &[f64],
    periods: f64,
    answers: Option<&crate::farm::Answers>,
) -> Result<RayleighSweep, String> {
    one_count_per_mass(base)?;
    let sigma_kb = mean_field_sigma(base).unwrap_or(f64::NAN);
    if !(periods.is_finite() && periods > 0.0) {
        return Err(format!(
            "the observation must be a positive number of periods (got {periods})"
        ));
    }
    if let Some(k) = kicks.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
        return Err(format!("kick strengths must be positive (got {k})"));
    }
    let t_relax = plan.rayleigh_relax.max(base.sph.nu_start_until_s);
    let tasks: Vec<RayleighTask> = masses
        .iter()
        .flat_map(|&mass_mg| {
            kicks.iter().map(move |&kick| RayleighTask {
                base: base.without_wall(),
                mass_mg,
                kick,
                t_relax,
                periods,
            })
        })
        .collect();
    let runs = crate::farm::map_kept(&tasks, answers, |_, r: &RayleighRun| {
        if let Some(e) = &r.error {
            eprintln!("  {} mg, kick {}: {e}", r.mass_mg, r.kick);
        }
    });
    Ok(RayleighSweep {
        dim: base.scene.dim,
        rho0: base.fluid.rho0,
        h_m: base.sph.h,
        nu: (base.sph.viscosity == crate::sph::viscosity::ViscosityKind::Laminar)
            .then_some(base.sph.nu),
        sigma_kb,
        t_relax,
        periods,
        runs,
    })
}

/// The sweep's table: one row per run.
pub fn rayleigh_sweep_markdown(s: &RayleighSweep) -> String {
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    let mut out = format!(
        "# Rayleigh sweep ({}D)\n\nEach free drop relaxed for {} s, kicked with an l = 2 strain rate ε = kick × {} of its \
         mean-field frequency (σ_kb = {:.4} N/m) and followed for {} of its mean-field periods; a damped cosine fitted \
         to its deformation gives ω₀ = √(ω_d² + γ²). σ_E is the drop's own energy-route tension just before the kick; \
         f_affine the frequency the drop would ring at if its particles moved only along the kick's strain (√(E″/I), E″ the \
         potential energy's second derivative along it: f(σ_E) for a liquid, above it for an arrangement that resists shear; its \
         Tait share the part of E″ from the equation of state's energy, the rest the pair potential's); \
         σ_dyn = ω₀²ρR³/{} is the tension the measured frequency implies; γ_visc = {}ν/R² the viscous decay rate{}. \
         The energy columns are fractions of the kick's energy: the mode's loss 1 − e^(−2γT) over the observation T, the change of \
         the total (kinetic + Tait + pair potential) and the rise of the kinetic energy about the best affine velocity field \
         (the particle-scale motion; mean over the last fifth against before the kick), and how much of that motion is smooth \
         over a support (its kinetic energy averaged over each particle's support, over the last fifth: 0.06 for particles moving \
         independently at a support of 3Δx in 3D, 0.34 at 2Δx in 2D, near 0.8 for a flow at the drop's scale).\n\n",
        s.dim,
        s.t_relax,
        RAYLEIGH_KICK,
        s.sigma_kb,
        s.periods,
        if s.dim == 3 { 8 } else { 6 },
        if s.dim == 3 { 5 } else { 4 },
        s.nu.map_or(" (none: artificial viscosity)".to_string(), |nu| format!(
            " with ν = {nu:e} m²/s"
        )),
    );
    out.push_str(
        "| mass (mg) | R (mm) | R/h | kick | ε (1/s) | periods (above the residual) | residual | deformation at the kick → settled | f₀ (Hz) | γ (1/s) | σ_E (N/m) | f(σ_E) (Hz) | f₀/f(σ_E) | f_affine/f(σ_E) | its Tait share | σ_dyn (N/m) | σ_dyn/σ_E | γ_visc (1/s) | γ/γ_visc | mode lost | total change | particle-scale rise | its smooth share |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let f = |v: f64, p: usize| {
        if v.is_finite() {
            format!("{v:.p$}")
        } else {
            "–".to_string()
        }
    };
    for run in &s.runs {
        let Some(r) = &run.rayleigh else {
            out.push_str(&format!(
                "| {} | | | {} | {} | {} |\n",
                run.mass_mg,
                run.kick,
                f(run.eps, 1),
                run.error.as_deref().unwrap_or("failed")
            ));
            continue;
        };
        let (periods, shown, resid, settled) =
            r.fit
                .map_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN), |fit| {
                    (
                        fit.periods,
                        fit.visible_periods(),
                        100.0 * fit.rel_rms,
                        fit.offset,
                    )
                });
        let before = r.series.first().map_or(f64::NAN, |p| p.1);
        let pred = rayleigh_omega(s.dim, r.sigma_energy, s.rho0, r.radius_m);
        let sdyn = dynamic_sigma(s.dim, r.omega0, s.rho0, r.radius_m);
        let gv =
            s.nu.map_or(f64::NAN, |nu| viscous_decay(s.dim, nu, r.radius_m));
        let t_obs = r.series.last().map_or(f64::NAN, |p| p.0);
        let budget = r.energy.as_ref().and_then(EnergyBudget::summary);
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} ({}) | {} % | {} → {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.mass_mg,
            f(1e3 * r.radius_m, 2),
            f(r.radius_m / s.h_m, 2),
            run.kick,
            f(run.eps, 1),
            f(periods, 1),
            f(shown, 1),
            f(resid, 0),
            f(before, 3),
            f(settled, 3),
            f(hz(r.omega0), 1),
            f(r.gamma, 1),
            f(r.sigma_energy, 4),
            f(hz(pred), 1),
            f(r.omega0 / pred, 3),
            f(r.affine.map_or(f64::NAN, |a| a.omega) / pred, 2),
            f(r.affine.map_or(f64::NAN, |a| a.tait / a.total), 2),
            f(sdyn, 4),
            f(sdyn / r.sigma_energy, 3),
            f(gv, 2),
            f(r.gamma / gv, 1),
            f(1.0 - (-2.0 * r.gamma * t_obs).exp(), 2),
            f(budget.map_or(f64::NAN, |b| b.total_change), 3),
            f(budget.map_or(f64::NAN, |b| b.rest_rise), 3),
            f(budget.map_or(f64::NAN, |b| b.rest_smooth_share), 2),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dynamic_sigma_inverts_the_rayleigh_frequency() {
        for dim in [2, 3] {
            let (sigma, rho, r) = (0.0725, 1000.0, 1.34e-3);
            let w = rayleigh_omega(dim, sigma, rho, r);
            assert!(
                (dynamic_sigma(dim, w, rho, r) / sigma - 1.0).abs() < 1e-12,
                "{dim}D"
            );
        }
    }

    /// Lamb's rate for a 10 mg water drop (R = 1.34 mm, ν = 1e-6 m²/s): 5ν/R² = 2.78/s; the
    /// cylinder's n = 2 rate 2n(n − 1)ν/R² is 4/5 of the sphere's at the same radius.
    #[test]
    fn the_viscous_decay_is_lambs() {
        let g3 = viscous_decay(3, 1e-6, 1.34e-3);
        assert!((g3 - 2.7846).abs() < 1e-3, "{g3}");
        assert!((viscous_decay(2, 1e-6, 1.34e-3) / g3 - 0.8).abs() < 1e-12);
    }
}
