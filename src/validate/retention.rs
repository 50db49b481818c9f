//! The retention force balance of a droplet held on the wall (Furmidge's k in 3D).

use super::*;

/// The retention run's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Retention {
    pub mass_mg: f64,
    pub status: Option<String>,
    pub receding_deg: Option<f64>,
    pub advancing_deg: Option<f64>,
    /// 3D: contact width across the wall (m); 2D: the droplet's area (m²)
    pub width_m: f64,
    pub area_m2: f64,
    /// weight (N, or N/m in 2D)
    pub weight: f64,
    /// mean |ρ/ρ₀ − 1| of the interior at the end
    pub interior_density_error: f64,
    /// its two parts: the interior's mean ρ/ρ₀ − 1 (the bulk's compression) and the sd of
    /// ρ/ρ₀ − 1 over its particles (the particle-scale scatter); NaN in records older than them
    #[serde(default = "nan")]
    pub interior_density_mean: f64,
    #[serde(default = "nan")]
    pub interior_density_sd: f64,
    /// largest fluid speed over the run's samples / c
    pub mach: f64,
    pub stable: bool,
    /// the particle-scale speed √(2 E_k,particle / M) at the end (m/s; the kinetic energy about
    /// the best affine velocity field, [`crate::measure::motion`]): a droplet whose particles
    /// still move at a fair fraction of a m/s is hot, one near zero a still arrangement
    /// (docs/physics.md, finding 19); NaN in records older than it
    #[serde(default = "nan")]
    pub particle_speed_m_s: f64,
}

impl Retention {
    /// Whether the wall held the droplet (status `retent`).
    pub fn retained(&self) -> bool {
        self.status.as_deref() == Some("retent")
    }
}

/// The droplet whose force balance is judged: the first of `runs` (the plan's order) that
/// the wall retained, else the first (whose row then says it was not retained).
pub fn judged_retention(runs: &[Retention]) -> Option<&Retention> {
    runs.iter().find(|r| r.retained()).or(runs.first())
}

/// The retention run ([`retention`]) as a farm task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RetentionTask {
    pub base: Config,
    pub mass_mg: f64,
}

impl crate::farm::Work for RetentionTask {
    type Out = Result<Retention, String>;
    const KIND: &'static str = "validate-retention";
    fn label(&self) -> String {
        format!(
            "the retained droplet of {}D {} mg",
            self.base.scene.dim, self.mass_mg
        )
    }
    fn run(&self) -> Self::Out {
        retention(&self.base, self.mass_mg)
    }
}

/// Run the standard droplet-on-wall scene of `base` at `mass_mg` and take its force balance.
pub fn retention(base: &Config, mass_mg: f64) -> Result<Retention, String> {
    match base.scene.dim {
        2 => retention_d::<2>(base, mass_mg),
        _ => retention_d::<3>(base, mass_mg),
    }
}

fn retention_d<const D: usize>(base: &Config, mass_mg: f64) -> Result<Retention, String> {
    let mut cfg = base.clone();
    cfg.scene.mass_mg = mass_mg;
    let mut vmax = 0.0f64;
    let res =
        run::simulate::<D>(&cfg, &RunOptions::default(), &mut |_| {}).map_err(|e| e.to_string())?;
    for s in &res.samples {
        vmax = vmax.max(s.vcom.iter().map(|v| v * v).sum::<f64>().sqrt());
    }
    let f = &res.sim.fluid;
    for v in &f.vel {
        vmax = vmax.max(v.iter().map(|x| x * x).sum::<f64>().sqrt());
    }
    let n = f.len();
    let dx = cfg.dx();
    let r_eq = equivalent_radius(D, n, &cfg);
    let inner = interior(&f.pos, r_eq);
    let rho0 = cfg.fluid.rho0;
    let (dens, dens_mean, dens_sd) = density_errors(inner.iter().map(|&i| f.rho[i] / rho0 - 1.0));
    let width = if D == 3 {
        let ys: Vec<f64> = f
            .pos
            .iter()
            .filter(|p| p[0] < MeasureOptions::default().wall_x + dx)
            .map(|p| p[1])
            .collect();
        let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if ys.is_empty() {
            f64::NAN
        } else {
            hi - lo + dx
        }
    } else {
        f64::NAN
    };
    let mass = n as f64 * cfg.scene.particle_mass_kg;
    let particle_speed = res
        .samples
        .last()
        .map_or(f64::NAN, |s| (2.0 * s.kinetic_particle / mass).sqrt());
    Ok(Retention {
        mass_mg,
        status: res.summary.status.clone(),
        receding_deg: res.summary.angles.receding_deg(),
        advancing_deg: res.summary.angles.advancing_deg(),
        width_m: width,
        area_m2: mass / rho0,
        weight: mass * cfg.fluid.g,
        interior_density_error: dens,
        interior_density_mean: dens_mean,
        interior_density_sd: dens_sd,
        mach: vmax / cfg.fluid.c,
        stable: res.summary.stable,
        particle_speed_m_s: particle_speed,
    })
}

/// Mean |e|, mean e and the population sd of e over the density errors `e` = ρ/ρ₀ − 1 (NaN
/// for none): the first is the check's figure, the others split it into the bulk's compression
/// and the particle-scale scatter (mean |e| ≈ √(2/π)·sd for a scatter much wider than the mean).
pub fn density_errors(e: impl Iterator<Item = f64>) -> (f64, f64, f64) {
    let e: Vec<f64> = e.collect();
    if e.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let n = e.len() as f64;
    let mean = e.iter().sum::<f64>() / n;
    let abs = e.iter().map(|x| x.abs()).sum::<f64>() / n;
    let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    (abs, mean, sd)
}

/// The retention row's word on how still the droplet's particles are at the end.
fn particle_note(r: &Retention) -> String {
    format!(
        "particle-scale speed at the end {:.1} mm/s (docs/physics.md, finding 19)",
        1e3 * r.particle_speed_m_s
    )
}

/// cos θR − cos θA: the contact-angle hysteresis that can hold a droplet on a wall.
pub fn hysteresis(receding_deg: f64, advancing_deg: f64) -> f64 {
    receding_deg.to_radians().cos() - advancing_deg.to_radians().cos()
}

/// Furmidge's retention factor k = m g / (σ w (cos θR − cos θA)) of a 3D droplet of weight
/// `weight` (N) held at contact width `width` (m); about 1–1.6 in experiments.
pub fn furmidge_k(weight: f64, sigma: f64, width: f64, hysteresis: f64) -> f64 {
    weight / (sigma * width * hysteresis)
}

/// The 2D balance ρgA / (σ (cos θR − cos θA)) per unit depth: exactly 1 for a droplet held by
/// its contact angles (the weight per unit depth against the two contact lines' pull).
pub fn balance_2d(weight_per_depth: f64, sigma: f64, hysteresis: f64) -> f64 {
    weight_per_depth / (sigma * hysteresis)
}

/// The retention check's rows from the droplets on the wall (`runs`, in the plan's order):
/// the force balance of the judged one ([`judged_retention`]; Furmidge k in 3D, the exact 2D
/// balance), and the standard (first) droplet's interior density error and Mach number.
pub fn retention_checks(
    runs: &[Retention],
    sigma: (f64, &str),
    other: Option<(f64, &str)>,
    dim: usize,
) -> Vec<Check> {
    let (Some(first), Some(r)) = (runs.first(), judged_retention(runs)) else {
        return Vec::new();
    };
    let moved: Vec<String> = runs
        .iter()
        .take_while(|q| !q.retained())
        .filter(|q| q.mass_mg != r.mass_mg)
        .map(|q| format!("{} mg", q.mass_mg))
        .collect();
    let mut balance = balance_check(r, sigma, other, dim);
    if !moved.is_empty() {
        let when = if r.retained() { "before it" } else { "either" };
        balance
            .note
            .push_str(&format!("; {} not retained {when}", moved.join(", ")));
    }
    let mut checks = vec![balance];
    checks.extend(standard_checks(first));
    checks
}

/// The force balance row of the droplet `r`.
fn balance_check(
    r: &Retention,
    (sigma, sigma_name): (f64, &str),
    other: Option<(f64, &str)>,
    dim: usize,
) -> Check {
    let held = r.retained();
    let dcos = match (r.receding_deg, r.advancing_deg) {
        (Some(a), Some(b)) => hysteresis(a, b),
        _ => f64::NAN,
    };
    if dim == 3 {
        let k = furmidge_k(r.weight, sigma, r.width_m, dcos);
        let with_other = other
            .filter(|o| o.0.is_finite() && held)
            .map(|(s, name)| {
                format!(
                    "; with {name} k = {:.3}",
                    furmidge_k(r.weight, s, r.width_m, dcos)
                )
            })
            .unwrap_or_default();
        let mut c = Check::ratio(
            format!(
                "Furmidge k = m g / ({sigma_name} w (cos θR − cos θA)), {} mg",
                r.mass_mg
            ),
            if held { k } else { f64::NAN },
            1.3,
            "",
            (0.5 / 1.3, 3.0 / 1.3),
            format!(
                "w = {:.2} mm; θR {:.1}°, θA {:.1}°; published k ≈ 1–1.6{with_other}{}{}; {}",
                r.width_m * 1e3,
                r.receding_deg.unwrap_or(f64::NAN),
                r.advancing_deg.unwrap_or(f64::NAN),
                if held {
                    String::new()
                } else {
                    format!(
                        "; not retained ({})",
                        r.status.as_deref().unwrap_or("no status")
                    )
                },
                if held && dcos <= 0.0 {
                    "; θR ≥ θA: no hysteresis, so something else (pinning) holds the droplet"
                } else {
                    ""
                },
                particle_note(r),
            ),
        );
        if !held {
            c.verdict = Verdict::NotApplicable;
        } else if dcos <= 0.0 {
            c.verdict = Verdict::Warn;
        }
        c
    } else {
        let mut c = Check::ratio(
            format!("ρgA / ({sigma_name} (cos θR − cos θA)), {} mg", r.mass_mg),
            if held {
                balance_2d(r.weight, sigma, dcos)
            } else {
                f64::NAN
            },
            1.0,
            "",
            (0.8, 1.25),
            format!(
                "θR {:.1}°, θA {:.1}°; {}; {}",
                r.receding_deg.unwrap_or(f64::NAN),
                r.advancing_deg.unwrap_or(f64::NAN),
                if held {
                    "exact for a retained 2D droplet".to_string()
                } else {
                    format!(
                        "not retained ({})",
                        r.status.as_deref().unwrap_or("no status")
                    )
                },
                particle_note(r)
            ),
        );
        if !held {
            c.verdict = Verdict::NotApplicable;
        }
        c
    }
}

/// The standard droplet's interior density error and Mach number.
fn standard_checks(r: &Retention) -> Vec<Check> {
    let mut checks = Vec::new();
    let mut c = Check::ratio(
        "interior density error, mean of abs(ρ/ρ₀ − 1) (weakly compressible: ≤ 0.01)",
        r.interior_density_error,
        0.01,
        "",
        (0.0, 1.0),
        format!(
            "{} mg on the wall at the end; mean ρ/ρ₀ − 1 {:+.2} %, its sd over the particles {:.2} %",
            r.mass_mg,
            100.0 * r.interior_density_mean,
            100.0 * r.interior_density_sd
        ),
    );
    c.verdict = Verdict::judge(Some(r.interior_density_error <= 0.01));
    checks.push(c);
    checks.push(Check::ratio(
        "Mach number, largest speed / c (≤ 0.1)",
        r.mach,
        0.1,
        "",
        (0.0, 1.0),
        format!("{} mg on the wall, over the run", r.mass_mg),
    ));
    checks
}
