//! The Rayleigh l = 2 oscillation of a relaxed free drop kicked with an l = 2 flow.

use super::*;

/// The Rayleigh check's result.
#[derive(Clone, Debug, Serialize)]
pub struct Rayleigh {
    pub mass_mg: f64,
    pub radius_m: f64,
    /// damped angular frequency, decay rate and undamped ω₀ (1/s)
    pub omega_d: f64,
    pub gamma: f64,
    pub omega0: f64,
    pub zero_crossings: usize,
    /// deformation samples (t s, value)
    pub series: Vec<(f64, f64)>,
}

/// Relax a free drop for `t_relax`, kick it with the l = 2 flow of rate `eps` (1/s) and follow
/// its deformation for `t_obs`.
pub fn rayleigh(
    base: &Config,
    mass_mg: f64,
    t_relax: f64,
    t_obs: f64,
    eps: f64,
) -> Result<Rayleigh, String> {
    match base.scene.dim {
        2 => rayleigh_d::<2>(base, mass_mg, t_relax, t_obs, eps),
        _ => rayleigh_d::<3>(base, mass_mg, t_relax, t_obs, eps),
    }
}

fn rayleigh_d<const D: usize>(
    base: &Config,
    mass_mg: f64,
    t_relax: f64,
    t_obs: f64,
    eps: f64,
) -> Result<Rayleigh, String> {
    let cfg = free_config(base, mass_mg, t_relax + t_obs);
    let (mut sim, _) = run::setup::<D>(&cfg).map_err(|e| e.to_string())?;
    let r_eq = equivalent_radius(D, sim.fluid.len(), &cfg);
    let step_to = |sim: &mut Simulation<D>, t: f64| -> Result<(), String> {
        while sim.time() < t - 1e-6 * cfg.sph.dt {
            sim.step().map_err(|e| e.to_string())?;
        }
        Ok(())
    };
    step_to(&mut sim, t_relax)?;
    let c = com(&sim.fluid.pos);
    for i in 0..sim.fluid.len() {
        let mut v = [0.0; D];
        for d in 0..D - 1 {
            v[d] = -eps * (sim.fluid.pos[i][d] - c[d]) / (D - 1) as f64;
        }
        v[D - 1] = eps * (sim.fluid.pos[i][D - 1] - c[D - 1]);
        for (d, vd) in v.iter().enumerate() {
            sim.fluid.vel_half[i][d] += vd;
            sim.fluid.vel[i][d] += vd;
        }
    }
    let every = (t_obs / 200.0).max(cfg.sph.dt);
    let mut series = vec![(0.0, deformation(&sim.fluid.pos))];
    let t0 = sim.time();
    let mut next = t0 + every;
    while sim.time() < t0 + t_obs - 1e-6 * cfg.sph.dt {
        sim.step().map_err(|e| e.to_string())?;
        if sim.time() >= next {
            next += every;
            series.push((sim.time() - t0, deformation(&sim.fluid.pos)));
        }
    }
    let (t, y): (Vec<f64>, Vec<f64>) = series.iter().copied().unzip();
    let (omega_d, gamma, zc) = oscillation(&t, &y).unwrap_or((f64::NAN, f64::NAN, 0));
    Ok(Rayleigh {
        mass_mg,
        radius_m: r_eq,
        omega_d,
        gamma,
        omega0: (omega_d * omega_d + gamma * gamma).sqrt(),
        zero_crossings: zc,
        series,
    })
}

/// The Rayleigh prediction ω₀ (1/s) for surface tension `sigma`.
pub fn rayleigh_omega(dim: usize, sigma: f64, rho: f64, r: f64) -> f64 {
    let k = if dim == 3 { 8.0 } else { 6.0 };
    (k * sigma / (rho * r.powi(3))).sqrt()
}

/// The Rayleigh check's row: the l = 2 frequency against the one σ_eff predicts.
pub fn rayleigh_check(r: &Rayleigh, sigma: f64, rho0: f64, dim: usize) -> Check {
    let pred = rayleigh_omega(dim, sigma, rho0, r.radius_m);
    Check::ratio(
        format!(
            "Rayleigh l = 2 frequency ω₀ = √(ω_d² + γ²), {} mg",
            r.mass_mg
        ),
        r.omega0,
        pred,
        "1/s",
        (0.85, 1.15),
        format!(
            "{:.0} Hz vs {:.0} Hz with σ_eff; water would give {:.0} Hz; γ = {:.0}/s, {} zero crossings",
            r.omega0 / (2.0 * std::f64::consts::PI),
            pred / (2.0 * std::f64::consts::PI),
            rayleigh_omega(dim, WATER_SIGMA, rho0, r.radius_m) / (2.0 * std::f64::consts::PI),
            r.gamma,
            r.zero_crossings
        ),
    )
}
