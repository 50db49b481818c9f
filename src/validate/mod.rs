//! Physical validation of a parameter set: what its strengths mean as a surface tension, and
//! whether the solver obeys the laws a liquid with that surface tension obeys. Each check
//! compares a measured figure with a formula.
//!
//! - **Mean-field surface tension** ([`kirkwood_buff_sigma`]). For particles of number density
//!   n on both sides of a flat interface with a step profile, the surface tension is half the
//!   work per unit area of pulling the half spaces apart. With the pair force of magnitude
//!   F(r) = s·f(r/h) (attractive) this gives
//!   3D: σ = (π n²/8) s h⁵ ∫₀¹ q⁴ f(q) dq,   2D: σ = (n²/3) s h⁴ ∫₀¹ q³ f(q) dq,
//!   with n = 1/Δx³ (1/Δx² in 2D) and s in N (N/m per unit depth in 2D). For the thesis's profile
//!   f = cos(πq/2) at the thesis's resolution (3D: h = 4e-4 m, Δx = 1.97e-4 m; 2D: h = 2e-4 m,
//!   Δx = 9.88e-5 m) this is σ = 3443·s (3D) and 0.415·s (2D); a test checks both.
//! - **Laplace pressure** ([`laplace`]): free drops without wall or gravity at several radii;
//!   the pressure at the centre against 1/R, fitted as p = p₀ + k/R, gives σ_eff = k/2 (3D) or
//!   k (2D). Two pressures are fitted: the equation-of-state pressure P (which also carries the
//!   cohesive compression of the bulk, an intercept independent of R) and the mechanical
//!   (Irving–Kirkwood) pressure P_press + P_pair + P_kin: the virials (n/2d) Σⱼ rᵢⱼ·Fᵢⱼ of the
//!   pressure force ([`pressure_virial_pressure`], P where the discrete kernel identity holds)
//!   and of the pair force ([`pair_virial_pressure`]), and the agitation's momentum flux
//!   ρ(v − v̄)²/d of the staggered velocity v(t − Δt/2): only the mechanical pressure is zero
//!   outside the drop, so its intercept should vanish. The centre's pressures are volume means
//!   (the region's virial over its volume Σ m/ρᵢ): a plain mean over particles adds the
//!   covariance of density and pressure, about 15 Pa in the agitated 2D drops (finding 29).
//!   Each drop's pressures are means over a time series with batch-mean standard errors,
//!   propagated to the fit's slope and intercept ([`line_se`]).
//!   With several jitter seeds ([`laplace_seeds`]) every route is judged over the seeds too,
//!   its error the seeds' spread: one run's drops scatter about its line beyond their sampling
//!   errors (finding 31).
//! - **Pressure tensor** ([`drop_pressure_tensor`]): the same drops' ∫(P_N − P_T) dV over their
//!   perimeter (area in 3D), the tension read at the surface: a second mechanical estimate;
//!   and (D − 1)∫(P_N − P_T)/r dr outside R/2, the normal pressure there that mechanical
//!   balance asks of the centre. The rows read both with each pair's share along the segment
//!   between its particles (the Irving–Kirkwood contour, [`contour_readings`]), the tensor the
//!   momentum balance holds for; split between the pair's ends they read a few per cent low in
//!   a drop a few supports wide (finding 35).
//! - **Surface energy** ([`surface_energy`]): every force on the fluid but viscosity derives
//!   from the potential energy Σᵢ m e(ρᵢ) + Σ_{i<j} U(rᵢⱼ) (Tait internal energy at the
//!   summation density, pair potential U′ = s f), so a free drop at rest holds its surface
//!   tension as the excess of that energy over its bulk's per unit area: σ_E, from one drop.
//! - **Rayleigh oscillation** ([`rayleigh`]): a free drop, relaxed past an agitated start if it
//!   has one, is given the l = 2 potential flow v = ε(−x/2, −y/2, z) (2D: ε(−x, z)); a damped
//!   cosine fitted to its deformation ([`damped_fit`]) gives ω_d and the decay rate γ, and
//!   ω₀ = √(ω_d² + γ²) is compared with ω₀² = 8σ/(ρR³) (3D) or 6σ/(ρR³) (2D), σ the liquid's
//!   tension ([`liquid_sigma`]: the energy route's where there is one).
//! - **Equilibrium angle** ([`equilibrium`]): a drop on a uniformly wetted wall (s_fn = s_fw)
//!   without gravity settles at the angle of Young's law with mean-field tensions,
//!   cos θ = 2 n_w s_fw / (n_f s_ff) − 1 (the wall lattice has the fluid's spacing: n_w = n_f).
//!   Young's law is the large-drop limit; drops of several sizes give it through the modified
//!   relation cos θ(a) = cos θ∞ − λ/a ([`size_limits`]), and both are judged.
//! - **Retention and density** ([`retention`]): a droplet held on the wall under gravity obeys
//!   ρgA = σ(cos θR − cos θA) per unit depth in 2D and Furmidge's m g = k σ w (cos θR − cos θA)
//!   in 3D (w the contact width; published k ≈ 1–1.6; σ as for Rayleigh), judged on the first
//!   of the plan's masses the wall retains; the standard droplet's interior density should be
//!   within 1 % of ρ₀ (weakly compressible) and its Mach number small.

use crate::config::Config;
use crate::measure::MeasureOptions;
use crate::measure::status::fit_line;
use crate::run::{self, RunOptions};
use crate::sph::neighbours::CellGrid;
use crate::sph::pairwise::PairProfile;
use crate::sph::sim::Simulation;
use crate::sph::vector::Vector;
use serde::{Deserialize, Serialize};

mod affine_stiffness;
mod energy_budget;
mod equilibrium;
mod equilibrium_convergence;
mod judge;
mod laplace;
mod laplace_seeds;
mod mean_field;
mod pressure_tensor;
mod rayleigh;
mod rayleigh_sweep;
mod relaxation;
mod resolution;
mod retention;
mod rounding;
mod surface_energy;

pub use affine_stiffness::*;
pub use energy_budget::*;
pub use equilibrium::*;
pub use equilibrium_convergence::*;
pub use judge::*;
pub use laplace::*;
pub use laplace_seeds::*;
pub use mean_field::*;
pub use pressure_tensor::*;
pub use rayleigh::*;
pub use rayleigh_sweep::*;
pub use relaxation::*;
pub use resolution::*;
pub use retention::*;
pub use rounding::*;
pub use surface_energy::*;

use crate::results::nan;

/// How much to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// the free drops' masses (mg) at the thesis's support, scaled to a wider one by
    /// [`laplace_masses`]
    pub laplace_masses: Vec<f64>,
    /// the free drops' masses (mg) as run, instead of the scaled `laplace_masses`
    /// (`validate --laplace-masses`): larger drops tell a bias of the centre pressure that
    /// stays at large R from one that falls as 1/R
    pub laplace_masses_as_run: Option<Vec<f64>>,
    /// the free drops' time (s) after an agitated start; their pressures are the mean over
    /// its second half
    pub laplace_t: f64,
    /// how many jitter seeds the free drops run at (the base's `scene.seed` and those after
    /// it): with more than one, the Laplace rows are judged over the seeds too
    /// ([`laplace_seeds`])
    pub laplace_seeds: usize,
    pub rayleigh_mass: f64,
    pub rayleigh_relax: f64,
    pub rayleigh_obs: f64,
    pub equilibrium_ratios: Vec<f64>,
    /// the equilibrium drops' masses (mg): with more than one, each ratio's large-drop limit
    /// is fitted and judged too ([`size_limits`])
    pub equilibrium_masses: Vec<f64>,
    pub equilibrium_t: f64,
    /// the droplets on the wall under gravity (mg), run in order until one is retained: the
    /// first is the standard droplet whose density and Mach number are judged, the force
    /// balance is judged on the first the wall holds ([`judged_retention`]), since a balance
    /// of contact-angle hysteresis against weight needs a droplet at rest and holds at any
    /// retained mass
    pub retention_masses: Vec<f64>,
    /// 2D: how long the square block may take to round (s)
    pub rounding_t: f64,
}

impl Plan {
    /// The full plan (in 3D at h = 3Δx over an hour on one thread: its 270 mg free drop alone
    /// takes about one) or a quick one (seconds to a minute).
    pub fn new(quick: bool) -> Self {
        if quick {
            Plan {
                laplace_masses: vec![5.0, 10.0, 20.0],
                laplace_masses_as_run: None,
                laplace_t: 0.01,
                laplace_seeds: 1,
                rayleigh_mass: 10.0,
                rayleigh_relax: 0.01,
                rayleigh_obs: 0.02,
                equilibrium_ratios: vec![0.3, 0.7],
                equilibrium_masses: vec![10.0],
                equilibrium_t: 0.02,
                retention_masses: vec![10.0],
                rounding_t: 0.05,
            }
        } else {
            Plan {
                laplace_masses: vec![5.0, 10.0, 20.0, 40.0],
                laplace_masses_as_run: None,
                laplace_t: 0.03,
                laplace_seeds: 1,
                rayleigh_mass: 10.0,
                rayleigh_relax: 0.02,
                rayleigh_obs: 0.03,
                equilibrium_ratios: vec![0.3, 0.5, 0.7],
                equilibrium_masses: vec![10.0, 20.0, 30.0],
                equilibrium_t: 0.08,
                retention_masses: vec![10.0, 5.0, 2.5],
                rounding_t: 0.05,
            }
        }
    }

    /// The equilibrium drops' masses and ratios in ascending order: the order
    /// [`equilibrium_convergence`] runs and records them in.
    pub fn sort_equilibrium_drops(&mut self) {
        self.equilibrium_masses.sort_by(f64::total_cmp);
        self.equilibrium_ratios.sort_by(f64::total_cmp);
    }
}

/// The smallest radius, in kernel supports h, that the plan's free drops keep. A 3D drop of
/// 2.65h (the thesis's 5 mg, scaled) reads its centre 16–18 % above the pressure its surface
/// holds at every seed of five (P_N(R/2)/P_mech 0.845–0.864), and its tensor's normal
/// pressure depends on the radius it is read at: it has no isotropic bulk inside; one of 3.4h
/// reads the same normal pressure at 0.25, 0.35 and 0.5 of its radius, and over drops from
/// 3.4h to 6.7h the seeds' mean of the lines through their centre pressures lies within 10 %
/// of the mean-field σ (seven seeds; docs/physics.md, findings 31, 34).
pub const LAPLACE_MIN_RADIUS_H: f64 = 3.0;

/// The plan's Laplace masses, chosen for the thesis's support h = 2Δx, scaled by (h / 2Δx)^D for
/// a wider one, so that every free drop keeps its radius in supports (a 5 mg 2D drop at h = 3Δx
/// is 3.1 h across its radius, and its centre pressure falls 150 Pa below the larger drops'; docs/physics.md,
/// finding 12). A support of 2Δx or less keeps them. Then all are doubled until the smallest's
/// radius is [`LAPLACE_MIN_RADIUS_H`] supports: the thesis's 3D drops of 5–40 mg become 10–80 mg
/// (the smallest from 2.65h to 3.35h), the 2D ones (4.7h; 4.1h at h = 3Δx) stay. The masses
/// are rounded to 1e-9 mg, so that a plan's drop and the same mass given as
/// `validate --laplace-masses` are one task.
pub fn laplace_masses(base: &Config, masses: &[f64]) -> Vec<f64> {
    let wider = (base.sph.h / base.dx() / 2.0).max(1.0);
    let mut scale = wider.powi(base.scene.dim as i32);
    if let Some(smallest) = masses.iter().copied().reduce(f64::min) {
        // ten doublings at most: a radius that is not a number never reaches the bound
        for _ in 0..10 {
            if drop_radius(base, smallest * scale) >= LAPLACE_MIN_RADIUS_H * base.sph.h {
                break;
            }
            scale *= 2.0;
        }
    }
    // to 1e-9 mg: h/Δx's last digit would otherwise make 33.749999999999986 of 33.75, a task
    // other than the same drop typed as `--laplace-masses 33.75`
    masses
        .iter()
        .map(|m| (m * scale * 1e9).round() / 1e9)
        .collect()
}

/// The equivalent radius (m) of a free drop of `mass_mg` made from `base`: the particles its
/// scene is built with ([`crate::scene::fluid_count`]) at the base's particle mass and ρ₀.
pub fn drop_radius(base: &Config, mass_mg: f64) -> f64 {
    let mut c = base.clone();
    c.scene.mass_mg = mass_mg;
    laplace::equivalent_radius(c.scene.dim, crate::scene::fluid_count(&c), base)
}

/// The refusal every validation job over several masses (`validate`, `validate --laplace`,
/// `validate --rayleigh`) starts with ([`crate::scene::one_count_per_mass`]).
pub(crate) fn one_count_per_mass(base: &Config) -> Result<(), String> {
    crate::scene::one_count_per_mass(
        base,
        "a validation runs drops of several masses (free drops, equilibrium caps, droplets on \
         the wall, a Rayleigh sweep's)",
    )
}

/// Everything a validation measured, with its table.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    pub dim: usize,
    pub checks: Vec<Check>,
    /// the free drops of the plan's first seed (the base's)
    pub laplace: Laplace,
    /// with several seeds, every seed's free drops and the routes over them
    pub laplace_seeds: Option<LaplaceSeeds>,
    pub rayleigh: Option<Rayleigh>,
    pub equilibrium: Vec<Equilibrium>,
    /// each ratio's large-drop limit (with several equilibrium masses)
    pub size_limits: Vec<SizeLimit>,
    /// the droplets on the wall, in the order of the plan's `retention_masses`, up to the
    /// first retained one
    pub retention: Vec<Retention>,
}

/// Water's surface tension at 20 °C (N/m).
pub const WATER_SIGMA: f64 = 0.072;

/// The liquid's tension the dynamic checks (Rayleigh, retention) use, with the second
/// estimate shown beside it: the energy route's σ_E where a free drop gave one — the tension
/// with which Young's relation predicts the drops' equilibrium angles (docs/physics.md,
/// findings 15 and 16) — else the mechanical Laplace fit's σ_mech, whose pressures carry the
/// skin's compression (r² 0.53–0.59 on the 3D wider-support bases).
pub fn liquid_sigma(lap: &Laplace) -> ((f64, &'static str), Option<(f64, &'static str)>) {
    if lap.sigma_energy.is_finite() && lap.sigma_energy > 0.0 {
        ((lap.sigma_energy, "σ_E"), Some((lap.mech.sigma, "σ_mech")))
    } else {
        ((lap.mech.sigma, "σ_mech"), None)
    }
}

/// Run every check of `plan` on the parameter set `base`: each check's runs (in its own file),
/// then its rows of the table. With `answers`, every run is kept there as it finishes and a run
/// kept before is not run again, so the same job resumes where an interrupted one stopped.
pub fn validate(
    base: &Config,
    plan: &Plan,
    answers: Option<&crate::farm::Answers>,
) -> Result<Validation, String> {
    one_count_per_mass(base)?;
    let dim = base.scene.dim;
    let rho0 = base.fluid.rho0;
    let (lap, seeds) = plan_laplace(base, plan, answers)?;
    let (sigma, other) = liquid_sigma(&lap);
    let mut checks = laplace_checks(&lap, dim);
    checks.extend(seeds.iter().flat_map(laplace_seed_checks));
    // the drop relaxes past an agitated start (`sph.nu_start_until_s`) before the kick, and is
    // followed for three periods of the frequency the liquid's tension predicts
    let ray = one_kept(
        RayleighCheckTask {
            base: base.without_wall(),
            mass_mg: plan.rayleigh_mass,
            t_relax: plan.rayleigh_relax.max(base.sph.nu_start_until_s),
            t_obs: plan.rayleigh_obs,
            eps: 0.05 * rayleigh_omega(dim, lap.sigma_kb.max(1e-6), rho0, 1.3e-3),
            sigma_guess: sigma.0.max(0.0),
        },
        answers,
    )
    .ok();
    if let Some(r) = &ray {
        checks.push(rayleigh_check(r, sigma, other, rho0, dim));
    }
    let eq = equilibrium_sizes(
        base,
        &plan.equilibrium_masses,
        &plan.equilibrium_ratios,
        plan.equilibrium_t,
        answers,
    );
    checks.extend(equilibrium_checks(&eq));
    let limits = size_limits(&eq);
    checks.extend(size_limit_checks(&limits));
    if dim == 2 {
        let task = RoundingTask {
            base: base.without_wall(),
            t_end: plan.rounding_t,
        };
        if let Ok(r) = one_kept(task, answers) {
            checks.push(rounding_check(&r, plan.rounding_t));
        }
    }
    let mut ret = Vec::new();
    for &mass_mg in &plan.retention_masses {
        let task = RetentionTask {
            base: base.clone(),
            mass_mg,
        };
        if let Ok(r) = one_kept(task, answers) {
            let held = r.retained();
            ret.push(r);
            if held {
                break;
            }
        }
    }
    checks.extend(retention_checks(&ret, sigma, other, dim));
    Ok(Validation {
        dim,
        checks,
        laplace: lap,
        laplace_seeds: seeds,
        rayleigh: ray,
        equilibrium: eq,
        size_limits: limits,
        retention: ret,
    })
}

/// The free drops of `plan` ([`laplace`]): they run past an agitated start, then the plan's
/// time, at the plan's seeds ([`laplace_seeds`]); the first seed's, and all seeds' when there
/// are several.
fn plan_laplace(
    base: &Config,
    plan: &Plan,
    answers: Option<&crate::farm::Answers>,
) -> Result<(Laplace, Option<LaplaceSeeds>), String> {
    let masses = match &plan.laplace_masses_as_run {
        Some(m) => m.clone(),
        None => laplace_masses(base, &plan.laplace_masses),
    };
    let t_end = base.sph.nu_start_until_s + plan.laplace_t;
    let seeds = laplace_seeds(base, &masses, t_end, plan.laplace_seeds.max(1), answers)?;
    let first = seeds.runs[0].clone();
    Ok((first, (seeds.seeds.len() > 1).then_some(seeds)))
}

/// Only the Laplace rows of `plan` (`dropcal validate --laplace`): the free drops, the same
/// runs as the full validation's (so each kept in `answers` serves both).
pub fn validate_laplace(
    base: &Config,
    plan: &Plan,
    answers: Option<&crate::farm::Answers>,
) -> Result<Validation, String> {
    one_count_per_mass(base)?;
    let (lap, seeds) = plan_laplace(base, plan, answers)?;
    let mut checks = laplace_checks(&lap, base.scene.dim);
    checks.extend(seeds.iter().flat_map(laplace_seed_checks));
    Ok(Validation {
        dim: base.scene.dim,
        checks,
        laplace: lap,
        laplace_seeds: seeds,
        rayleigh: None,
        equilibrium: Vec::new(),
        size_limits: Vec::new(),
        retention: Vec::new(),
    })
}

/// One task through the farm, kept in `answers`.
fn one_kept<W: crate::farm::Work + Clone>(
    task: W,
    answers: Option<&crate::farm::Answers>,
) -> W::Out {
    let mut out = crate::farm::map_kept(std::slice::from_ref(&task), answers, |_, _| {});
    out.pop().expect("one task, one answer")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::pairwise::ThesisCos;

    /// A set count would make every drop of the plan one size: the three jobs over several
    /// masses refuse it, naming the key, before they run anything.
    #[test]
    fn a_fixed_particle_count_is_refused() {
        for dim in [2, 3] {
            let mut cfg = Config::defaults(dim).unwrap();
            cfg.scene.n_particles = 500;
            let plan = Plan::new(true);
            for e in [
                validate(&cfg, &plan, None).unwrap_err(),
                validate_laplace(&cfg, &plan, None).unwrap_err(),
                rayleigh_sweep(&cfg, &plan, &[10.0, 20.0], &[1.0], 8.0, None).unwrap_err(),
            ] {
                assert!(e.contains("scene.n_particles = 500"), "{e}");
                assert!(e.contains("leave it at 0"), "{e}");
            }
        }
        // the radius of a mass is that of the count its scene is built with
        let mut c = Config::defaults(3).unwrap();
        let free = drop_radius(&c, 10.0);
        c.scene.n_particles = 8 * crate::scene::particle_count(3, 10.0, c.scene.particle_mass_kg);
        assert!((drop_radius(&c, 10.0) / free - 2.0).abs() < 1e-12);
    }

    #[test]
    fn laplace_masses_keep_the_radius_in_supports() {
        let thesis = Config::defaults(2).unwrap();
        assert_eq!(laplace_masses(&thesis, &[5.0, 10.0]), vec![5.0, 10.0]);
        let mut wide = thesis.clone();
        wide.sph.h_over_dx = 3.0;
        wide.sph.h = 3.0 * thesis.dx();
        // the 2D drops are 4.7 (h = 2Δx) and 4.1 (h = 3Δx) supports across their radius and
        // stay; the 3D ones of 2.65 supports are doubled, at any support, to keep 3
        let plan = Plan::new(false).laplace_masses;
        assert_eq!(laplace_masses(&wide, &plan), vec![11.25, 22.5, 45.0, 90.0]);
        // exactly, as typed, where h/Δx's last digit is off (3e-4 / 1e-4 = 2.9999999999999996)
        let mut typed = wide.clone();
        (typed.scene.dx_m, typed.sph.h) = (1e-4, 3e-4);
        assert_ne!(typed.sph.h / typed.dx(), 3.0);
        assert_eq!(laplace_masses(&typed, &plan), vec![11.25, 22.5, 45.0, 90.0]);
        for (cfg, mass, want) in [(&thesis, 5.0, 4.70), (&wide, 11.25, 4.10)] {
            let r = drop_radius(cfg, mass) / cfg.sph.h;
            assert!((r - want).abs() < 0.01, "{mass} mg: {r} supports");
        }
        let thesis3 = Config::defaults(3).unwrap();
        assert_eq!(
            laplace_masses(&thesis3, &plan),
            vec![10.0, 20.0, 40.0, 80.0]
        );
        let mut wide3 = thesis3.clone();
        let dx = wide3.dx();
        (wide3.sph.h_over_dx, wide3.sph.h) = (3.0, 3.0 * dx);
        assert_eq!(
            laplace_masses(&wide3, &plan),
            vec![33.75, 67.5, 135.0, 270.0]
        );
        for (cfg, mass, want) in [
            (&thesis3, 5.0, 2.65),
            (&thesis3, 10.0, 3.35),
            (&wide3, 33.75, 3.34),
        ] {
            let r = drop_radius(cfg, mass) / cfg.sph.h;
            assert!((r - want).abs() < 0.01, "{mass} mg: {r} supports");
        }
        // the smallest mass decides, wherever it stands in the list, and one wide enough keeps
        // every mass
        assert_eq!(laplace_masses(&thesis3, &[20.0, 5.0]), vec![40.0, 10.0]);
        assert_eq!(laplace_masses(&thesis3, &[40.0, 80.0]), vec![40.0, 80.0]);
    }

    const THESIS: PairProfile = PairProfile::Thesis(ThesisCos);

    #[test]
    fn the_caliper_ratio_tells_a_square_from_a_disc() {
        let square: Vec<[f64; 2]> = (0..400)
            .map(|i| [(i % 20) as f64, (i / 20) as f64])
            .collect();
        assert!((caliper_ratio(&square) - 2f64.sqrt()).abs() < 0.02);
        let disc: Vec<[f64; 2]> = (0..3600)
            .map(|i| {
                let a = i as f64 * 0.1;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!((caliper_ratio(&disc) - 1.0).abs() < 0.01);
    }

    /// The W3 2D cell's strengths are set from σ = 0.072 N/m, so its 400-particle block (area
    /// 400 m/ρ₀ = 3.903e-6 m², R = 1.1146 mm) swings with ω₂ = √(6σ/ρR³) = 558.5 rad/s: one
    /// period 0.011249 s, under half of 0.05 s; a shorter run caps the window at half its length.
    #[test]
    fn the_rounding_window_is_one_l2_period_of_the_blocks_disc() {
        let cell = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs/physics/W3-core-pack-anneal-2d.toml");
        let cfg = Config::resolve(Some(2), Some(&cell), &[]).unwrap();
        let sigma = mean_field_sigma(&cfg).unwrap();
        assert!((sigma - 0.072).abs() < 1e-4, "{sigma}");
        assert!((rounding_window(&cfg, 400, 0.05) - 0.011249).abs() < 2e-6);
        assert_eq!(rounding_window(&cfg, 400, 0.02), 0.01);
        // four times the area: R doubles, the period grows 2^1.5
        let ratio = rounding_window(&cfg, 1600, 1.0) / rounding_window(&cfg, 400, 1.0);
        assert!((ratio - 2f64.powf(1.5)).abs() < 1e-9, "{ratio}");
    }

    #[test]
    fn the_mean_field_tension_reproduces_the_thesis_resolution_factors() {
        let dx3 = (7.65031e-9f64 / 1000.0).cbrt();
        let dx2 = (9.75693e-6f64 / 1000.0).sqrt();
        let s3 = kirkwood_buff_sigma(3, THESIS, 1.0, 4e-4, dx3);
        let s2 = kirkwood_buff_sigma(2, THESIS, 1.0, 2e-4, dx2);
        assert!((s3 - 3443.25).abs() < 0.1, "{s3}");
        assert!((s2 - 0.41503).abs() < 1e-4, "{s2}");
        // ∫₀¹ q⁴ cos(πq/2) dq in closed form
        let pi = std::f64::consts::PI;
        let exact = 2.0 / pi - 96.0 / pi.powi(3) + 768.0 / pi.powi(5);
        assert!((profile_moment(THESIS, 4) - exact).abs() < 1e-7);
        // no strength, no tension
        assert_eq!(kirkwood_buff_sigma(3, THESIS, 0.0, 4e-4, dx3), 0.0);
    }

    /// The wall's moment over a support βh is ∫₀¹ qᵏ f(q/β) dq, here by the midpoint rule on
    /// [0, β] against β^(k+1) times the full one; at β = 0.5 in 3D Young's 90° then needs
    /// s_fw = 2⁵ · s_ff/2.
    #[test]
    fn a_narrower_wall_support_scales_the_walls_moment_as_beta_to_the_k_plus_1() {
        let mut cfg = Config::defaults(3).unwrap();
        cfg.surface.fw_support = 0.5;
        let n = 20000;
        let direct = (0..n)
            .map(|i| {
                let q = 0.5 * (i as f64 + 0.5) / n as f64;
                q.powi(4) * fw_profile(&cfg).f(q / 0.5)
            })
            .sum::<f64>()
            * 0.5
            / n as f64;
        let scaled = fw_moment(&cfg, 4);
        assert!((scaled / direct - 1.0).abs() < 1e-6, "{scaled} vs {direct}");
        assert!((scaled / profile_moment(fw_profile(&cfg), 4) - 1.0 / 32.0).abs() < 1e-12);
        cfg.surface.s_fw = 16.0 * cfg.surface.s_ff;
        assert!((young_angle_deg(&cfg) - 90.0).abs() < 1e-9);
    }

    #[test]
    fn the_pair_virial_of_a_lattice_matches_its_mean_field_integral() {
        // interior of a 2D square lattice: −(n/2D)·ρ k Σ r f(r/h) → −(ρ k n/4)·2π h³ ∫q² f dq
        let dx = 1.0;
        let h = 2.6;
        let n = 31;
        let pos: Vec<[f64; 2]> = (0..n * n)
            .map(|i| [(i % n) as f64 * dx, (i / n) as f64 * dx])
            .collect();
        let rho = vec![1.0; pos.len()];
        let centre = n * (n / 2) + n / 2;
        let p = pair_virial_pressure(
            &CellGrid::build(&pos, h),
            &pos,
            &rho,
            1.0,
            THESIS,
            h,
            &[centre],
        )[0];
        let mf = -(1.0 / 4.0) * 2.0 * std::f64::consts::PI * h.powi(3) * profile_moment(THESIS, 2);
        assert!(
            p < 0.0 && (p / mf - 1.0).abs() < 0.1,
            "lattice {p} vs mean field {mf}"
        );
    }

    /// The pressure force's virial on a uniform lattice at uniform P is P times the discrete
    /// kernel identity −Σⱼ Vⱼ rᵢⱼ W′/D: exactly that formula, and near P (the 2D square lattice
    /// at a Wendland support of 3Δx: 0.99740 P; the thesis's quintic at 2Δx: 0.87008 P);
    /// twice the pressure, twice the virial.
    #[test]
    fn the_pressure_virial_of_a_lattice_is_its_pressure_by_the_kernel_identity() {
        use crate::sph::kernel::{KernelChoice, KernelKind};
        let (dx, n) = (1e-4, 41);
        let pos: Vec<[f64; 2]> = (0..n * n)
            .map(|i| [(i % n) as f64 * dx, (i / n) as f64 * dx])
            .collect();
        let (rho, m) = (1000.0, 1000.0 * dx * dx);
        let centre = n * (n / 2) + n / 2;
        for (kind, h_dx, want) in [
            (KernelKind::WendlandC2, 3.0, 0.99740),
            (KernelKind::Quintic, 2.0, 0.87008),
        ] {
            let k = KernelChoice::<2>::new(kind, h_dx * dx);
            let p = vec![1500.0; pos.len()];
            let grid = CellGrid::build(&pos, k.h());
            let got =
                pressure_virial_pressure(&grid, &pos, &vec![rho; pos.len()], &p, m, &k, &[centre])
                    [0];
            let mut identity = 0.0;
            for q in &pos {
                let r = ((q[0] - pos[centre][0]).powi(2) + (q[1] - pos[centre][1]).powi(2)).sqrt();
                if r > 0.0 && r < k.h() {
                    identity -= m / rho * r * k.dw_dr(r) / 2.0;
                }
            }
            assert!(
                (got / (1500.0 * identity) - 1.0).abs() < 1e-12,
                "{got} vs {identity}"
            );
            assert!(
                (got / 1500.0 - want).abs() < 5e-5,
                "{kind:?}: {}",
                got / 1500.0
            );
            let p2 = vec![3000.0; pos.len()];
            let got2 =
                pressure_virial_pressure(&grid, &pos, &vec![rho; pos.len()], &p2, m, &k, &[centre])
                    [0];
            assert!((got2 / got - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_damped_cosine_gives_back_its_frequency_and_decay() {
        let (w, g) = (600.0, 120.0);
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 5e-5).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 0.02 + 0.1 * (-g * t).exp() * (w * t).cos())
            .collect();
        let f = damped_fit(&t, &y).unwrap();
        assert!(f.periods > 4.0, "{f:?}");
        assert!((f.omega / w - 1.0).abs() < 1e-4, "{f:?}");
        assert!((f.gamma / g - 1.0).abs() < 1e-3, "{f:?}");
        assert!((f.offset - 0.02).abs() < 1e-5 && f.rel_rms < 1e-4, "{f:?}");
    }

    #[test]
    fn a_fit_reads_under_one_and_a_half_periods_with_an_offset_and_noise() {
        // 1.4 periods from a phase of 1 rad with an offset a third of the amplitude, and a
        // deterministic noise of 5 % of it: the fit reads ω within 0.5 % (measured 0.08 %)
        let (w, g) = (250.0, 15.0);
        let t: Vec<f64> = (0..201).map(|i| i as f64 * 0.035 / 200.0).collect();
        let mut rng = crate::rng::SplitMix64::new(7);
        let y: Vec<f64> = t
            .iter()
            .map(|t| {
                -0.02
                    + 0.06 * (-g * t).exp() * (w * t - 1.0).cos()
                    + 0.003 * (2.0 * rng.uniform() - 1.0)
            })
            .collect();
        let f = damped_fit(&t, &y).unwrap();
        assert!((f.periods - 1.39).abs() < 0.05, "{f:?}");
        assert!((f.omega / w - 1.0).abs() < 5e-3, "{f:?}");
        assert!((f.gamma / g - 1.0).abs() < 0.1, "{f:?}");
        assert!((f.offset + 0.02).abs() < 5e-4, "{f:?}");
        // the noise's own rms: 0.003/√3 over the amplitude 0.06 = 0.029
        assert!(f.rel_rms < 0.035, "{f:?}");
        // a monotone creep is no oscillation: far less than a period (measured 0.04)
        let creep: Vec<f64> = t.iter().map(|t| 0.05 * (1.0 - (-60.0 * t).exp())).collect();
        let c = damped_fit(&t, &creep);
        assert!(c.is_none_or(|c| c.periods < 0.25), "{c:?}");
    }

    /// The 2D W3 drop's kick response (docs/physics.md, finding 17): a jump to a deformation it
    /// keeps, with one strongly damped swing (γ = 0.6 ω) and a noise of 3 % of the amplitude.
    /// The fit spans 3.6 periods of its ω but shows less than one above the noise: not an
    /// oscillation. The lightly damped cosine of the same span shows all of its periods.
    #[test]
    fn a_damped_step_to_a_new_shape_is_no_oscillation() {
        let (w, g) = (240.0, 145.0);
        let t: Vec<f64> = (0..201).map(|i| i as f64 * 0.097 / 200.0).collect();
        let mut rng = crate::rng::SplitMix64::new(3);
        let y: Vec<f64> = t
            .iter()
            .map(|t| {
                0.12 - 0.18 * (-g * t).exp() * (w * t).cos() + 0.009 * (2.0 * rng.uniform() - 1.0)
            })
            .collect();
        let f = damped_fit(&t, &y).unwrap();
        assert!((f.periods - 3.7).abs() < 0.15, "{f:?}");
        // measured: 0.93 shown (ω 235, γ 144, residual 2.7 %)
        let shown = f.visible_periods();
        assert!(
            shown > 0.85 && shown < 0.98 && !f.is_oscillation(),
            "{shown}: {f:?}"
        );
        let light: Vec<f64> = t
            .iter()
            .map(|t| 0.12 - 0.18 * (-15.0 * t).exp() * (w * t).cos())
            .collect();
        let l = damped_fit(&t, &light).unwrap();
        assert!(
            l.is_oscillation() && (l.visible_periods() - l.periods).abs() < 1e-9,
            "{l:?}"
        );
    }

    #[test]
    fn the_retention_balances_follow_their_formulas() {
        // θR = 60°, θA = 90°: cos θR − cos θA = ½
        let h = hysteresis(60.0, 90.0);
        assert!((h - 0.5).abs() < 1e-12);
        // 10 mg, σ = 0.072 N/m, w = 2.72 mm: k = 9.8e-5 / (0.072 · 2.72e-3 · 0.5) ≈ 1.0
        let k = furmidge_k(10e-6 * 9.8, 0.072, 2.72e-3, h);
        assert!((k - 9.8e-5 / (0.072 * 2.72e-3 * 0.5)).abs() < 1e-12 && (k - 1.0).abs() < 0.01);
        // 2D: a droplet whose weight per depth equals σ·Δcos is exactly balanced
        assert!((balance_2d(0.036, 0.072, h) - 1.0).abs() < 1e-12);
        // no hysteresis, no hold: the factor is infinite or negative
        assert!(furmidge_k(1e-4, 0.072, 3e-3, hysteresis(70.0, 60.0)) < 0.0);
    }

    fn on_wall(mass_mg: f64, status: &str, receding: f64, advancing: f64) -> Retention {
        let area = mass_mg * 1e-6 / 1000.0 * 0.43;
        Retention {
            mass_mg,
            status: Some(status.into()),
            receding_deg: Some(receding),
            advancing_deg: Some(advancing),
            width_m: f64::NAN,
            area_m2: area,
            weight: 1000.0 * 9.8 * area,
            interior_density_error: mass_mg * 1e-3,
            interior_density_mean: 0.0,
            interior_density_sd: mass_mg * 1e-3,
            mach: 0.01,
            stable: true,
            particle_speed_m_s: 0.2,
        }
    }

    /// The balance is judged on the first retained droplet of the plan's order, the density
    /// and Mach number on the standard (first) one, and a droplet that slid is named.
    #[test]
    fn the_balance_is_judged_on_the_first_retained_droplet() {
        let runs = vec![
            on_wall(10.0, "moving", 60.0, 79.0),
            on_wall(5.0, "moving", 50.0, 67.0),
            on_wall(2.5, "retent", 64.5, 78.5),
        ];
        assert_eq!(judged_retention(&runs).unwrap().mass_mg, 2.5);
        assert_eq!(judged_retention(&runs[..2]).unwrap().mass_mg, 10.0);
        assert!(judged_retention(&[]).is_none());
        let rows = retention_checks(&runs, (0.072, "σ_E"), None, 2);
        assert_eq!(rows.len(), 3, "{rows:?}");
        let r = &runs[2];
        let want = balance_2d(r.weight, 0.072, hysteresis(64.5, 78.5));
        assert!(rows[0].check.contains("2.5 mg") && (rows[0].measured - want).abs() < 1e-12);
        assert_eq!(
            rows[0].verdict,
            Verdict::judge(Some((0.8..=1.25).contains(&want)))
        );
        let note = &rows[0].note;
        assert!(
            note.starts_with("θR 64.5°, θA 78.5°; exact")
                && note.contains("10 mg, 5 mg not retained"),
            "{note}"
        );
        assert!(rows[1].note.contains("10 mg") && (rows[1].measured - 0.01).abs() < 1e-12);
        // none retained: the standard droplet's row says so and is not judged
        let rows = retention_checks(&runs[..2], (0.072, "σ_E"), None, 2);
        assert!(rows[0].check.contains("10 mg") && rows[0].verdict == Verdict::NotApplicable);
        let note = &rows[0].note;
        assert!(
            note.contains("not retained (moving)") && note.ends_with("5 mg not retained either"),
            "{note}"
        );
        assert!(retention_checks(&[], (0.072, "σ_E"), None, 3).is_empty());
    }

    /// The density error's parts: a uniform compression is all mean, a symmetric scatter all sd.
    #[test]
    fn the_density_error_splits_into_compression_and_scatter() {
        let (abs, mean, sd) = density_errors([0.01, 0.01, 0.01].into_iter());
        assert!((abs - 0.01).abs() < 1e-15 && (mean - 0.01).abs() < 1e-15 && sd < 1e-15);
        let (abs, mean, sd) = density_errors([0.02, -0.02, 0.02, -0.02].into_iter());
        assert!((abs - 0.02).abs() < 1e-15 && mean.abs() < 1e-15 && (sd - 0.02).abs() < 1e-15);
        let (abs, mean, sd) = density_errors([0.03, -0.01].into_iter());
        assert!((abs - 0.02).abs() < 1e-15 && (mean - 0.01).abs() < 1e-15);
        assert!((sd - 0.02).abs() < 1e-15);
        assert!(density_errors(std::iter::empty()).0.is_nan());
    }

    #[test]
    fn a_line_fit_is_exact_on_a_line() {
        let (a, b, r2) = fit_line(&[1.0, 2.0, 4.0], &[3.0, 5.0, 9.0]).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
    }
}
