//! One simulation end to end: configuration → scene → solver → time series and summary →
//! files. This is what `simulate` calls, and what calibration, regression, benchmarks, stress
//! tests and validation will call, so `sph` knows no scene and no files.

use crate::config::{Config, ConfigError};
use crate::measure::status;
use crate::measure::{self, Angles, MeasureError, MeasureOptions};
use crate::output::{self, ParticleRow};
pub use crate::results::simulation::{SimulationSummary as Summary, StopReason};
use crate::results::{AngleSample, Detail, Reading, Readings, Tangent};
use crate::scene;
use crate::sph::eos::Tait;
use crate::sph::integrate;
use crate::sph::kernel::KernelChoice;
use crate::sph::pairwise::PairProfile;
use crate::sph::sim::{Instability, Params, Simulation, StepEvent};
use crate::sph::vector::norm2;
use crate::sph::viscosity::{Monaghan, ViscosityKind};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How one run is driven (beyond its physics configuration).
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// stop after this many steps instead of at `run.t_end`
    pub max_steps: Option<u64>,
    /// write a VTK snapshot every this many steps into `vtk_dir` (0 = none)
    pub vtk_every: u64,
    pub vtk_dir: Option<PathBuf>,
}

/// Progress of a running simulation, for a bar or a log line.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub t: f64,
    pub t_end: f64,
    pub steps: u64,
    pub max_steps: Option<u64>,
}

/// One row of `timeseries.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct Sample {
    /// time (s)
    pub t: f64,
    /// centre of mass (m)
    pub com: Vec<f64>,
    /// centre-of-mass velocity (m/s)
    pub vcom: Vec<f64>,
    /// kinetic energy ½Σm|v|² (J, or J/m per unit depth in 2D)
    pub kinetic: f64,
    /// its particle-scale part: the kinetic energy about the best affine velocity field
    /// ([`measure::motion::affine_split`]), what no drop-scale motion carries (J, J/m in 2D)
    pub kinetic_particle: f64,
    /// max(ρ/ρ₀ − 1) over the fluid
    pub max_compression: f64,
    /// max |ρ/ρ₀ − 1| over the fluid (dominated by the free surface's density deficit)
    pub max_abs_rho_err: f64,
    /// lowest and highest height of fluid in contact with the wall (x < Δx) (m)
    pub contact_low: f64,
    pub contact_high: f64,
    /// wetted wall particles
    pub n_wet: usize,
    /// the lowest wetted wall particle's height (m): how far it lies below `contact_low` is how
    /// far the wetted band leads the advancing contact line of a sliding droplet
    pub wet_low: f64,
    /// the step size (s)
    pub dt: f64,
    /// contact angles at this time, when asked for and readable
    pub angles: Readings,
}

impl Sample {
    /// A sample at `t` of a `dim`-dimensional run with nothing moving, at step 1e-5 s, with
    /// `angles`: what the tests of a series' readers build on.
    #[cfg(test)]
    pub(crate) fn quiet(t: f64, dim: usize, angles: Readings) -> Sample {
        Sample {
            t,
            com: vec![0.0; dim],
            vcom: vec![0.0; dim],
            kinetic: 0.0,
            kinetic_particle: 0.0,
            max_compression: 0.0,
            max_abs_rho_err: 0.0,
            contact_low: 0.0,
            contact_high: 0.0,
            n_wet: 0,
            wet_low: 0.0,
            dt: 1e-5,
            angles,
        }
    }
}

/// Mean angles over the samples from `t0` on, each with the standard uncertainty
/// √(sd²/n + mean reading uncertainty²) (see [`measure::window_mean`]): what `run.early_stop`
/// compares between two windows.
pub fn window_angles(samples: &[Sample], t0: f64) -> Readings {
    let pick = |receding: bool| {
        let v: Vec<Reading> = samples
            .iter()
            .filter(|s| s.t >= t0 - 1e-12)
            .filter_map(|s| s.angles.get(receding))
            .collect();
        let (mean, var) = crate::stats::mean_and_variance(v.iter().map(|x| x.deg))?;
        let n = v.len() as f64;
        let own = v.iter().map(|x| x.err_deg).sum::<f64>() / n;
        let sem2 = if v.len() > 1 { var / n } else { 0.0 };
        Some(Reading::new(mean, (sem2 + own * own).sqrt()))
    };
    Readings::new(pick(true), pick(false))
}

/// Whether a run's answer is decided at its last sample, so `run.early_stop` may end it:
/// 1. at least half of the time with gravity (t_gravity to t_end) has passed;
/// 2. the status is decided: the 95 % confidence interval of the sliding speed over the status
///    window lies entirely on one side of the threshold;
/// 3. the angles have settled: over the last angle window (width `angle_window`·t_end) and the
///    one before it, the mean θR and the mean θA each differ by less than twice the combined
///    standard uncertainty of the two means (each the window's [`window_angles`] ±).
///
/// The reported angles are then the mean over the last window, as at t_end.
pub fn settled(samples: &[Sample], up: usize, cfg: &Config) -> bool {
    let Some(last) = samples.last() else {
        return false;
    };
    let (tg, te) = (cfg.run.t_gravity, cfg.run.t_end);
    let t = last.t;
    if t < tg + 0.5 * (te - tg) {
        return false;
    }
    let times: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let ups: Vec<f64> = samples.iter().map(|s| s.com[up]).collect();
    let thr = cfg.measure.status_threshold_mm_s;
    let decided = status::classify(&times, &ups, tg, cfg.measure.status_window, thr, false)
        .is_some_and(|r| r.speed_ci95_mm_s[0] > thr || r.speed_ci95_mm_s[1] < thr);
    if !decided {
        return false;
    }
    let w = cfg.measure.angle_window * te;
    if w <= 0.0 {
        return false;
    }
    let split = samples.partition_point(|s| s.t < t - w - 1e-12);
    let now = window_angles(&samples[split..], t - w);
    let before = window_angles(&samples[..split], t - 2.0 * w);
    let close = |a: Option<Reading>, b: Option<Reading>| match (a, b) {
        (Some(a), Some(b)) => {
            (a.deg - b.deg).abs() <= 2.0 * (a.err_deg * a.err_deg + b.err_deg * b.err_deg).sqrt()
        }
        _ => false,
    };
    close(now.receding, before.receding) && close(now.advancing, before.advancing)
}

/// Everything a run produced.
pub struct RunResult<const D: usize> {
    pub config: Config,
    pub summary: Summary,
    pub samples: Vec<Sample>,
    pub sim: Simulation<D>,
}

/// Solver parameters from a validated configuration.
pub fn params<const D: usize>(cfg: &Config, sc: &scene::Scene<D>) -> Params<D> {
    let m = cfg.scene.particle_mass_kg;
    let unit = cfg.surface.s_unit;
    let mut gravity = [0.0; D];
    gravity[D - 1] = -cfg.fluid.g;
    let push = |s: f64| {
        if cfg.wall.scaled_push && cfg.surface.s_ff > 0.0 {
            s / cfg.surface.s_ff
        } else {
            1.0
        }
    };
    Params {
        kernel: KernelChoice::new(cfg.sph.kernel, cfg.sph.h),
        eos: Tait::new(cfg.fluid.c, cfg.fluid.rho0, cfg.fluid.gamma),
        visc: match cfg.sph.viscosity {
            ViscosityKind::Artificial => Monaghan::artificial(
                cfg.sph.alpha_visc,
                cfg.sph.beta_visc,
                cfg.fluid.c,
                cfg.sph.h,
            ),
            ViscosityKind::Laminar => Monaghan::laminar(cfg.sph.nu, D, cfg.fluid.c, cfg.sph.h),
        },
        // acts only while t < nu_start_until_s, which config requires to come with nu_start > 0
        visc_start: Monaghan::laminar(cfg.sph.nu_start, D, cfg.fluid.c, cfg.sph.h),
        visc_start_until: cfg.sph.nu_start_until_s,
        ff_profile: PairProfile::new(cfg.surface.profile, cfg.surface.core_ff),
        fw_profile: PairProfile::new(cfg.surface.profile, cfg.surface.core_fw),
        fw_support: cfg.surface.fw_support,
        k_ff: unit.accel_coefficient(cfg.surface.s_ff, m, D),
        k_fw: unit.accel_coefficient(cfg.surface.s_fw, m, D),
        k_fn: unit.accel_coefficient(cfg.surface.s_fn, m, D),
        m_fluid: m,
        m_wall: m * cfg.wall.mass_ratio,
        m_wall_density: if cfg.wall.in_density {
            m * cfg.wall.mass_ratio
        } else {
            0.0
        },
        gravity,
        t_gravity: cfg.run.t_gravity,
        gravity_ramp: cfg.run.gravity_ramp,
        relax_until: cfg.run.relax_s,
        relax_tau: cfg.run.relax_tau_s,
        density: cfg.sph.density,
        delta: cfg.sph.delta,
        shifting: cfg.sph.shifting,
        xsph: cfg.sph.xsph,
        thermostat: (cfg.sph.thermostat_v > 0.0).then_some(crate::sph::thermostat::Thermostat {
            rate: cfg.sph.thermostat_rate,
            v_t: cfg.sph.thermostat_v,
            seed: cfg.scene.seed,
        }),
        wet_rule: cfg.wall.wet_rule,
        wet_radius: cfg.wall.wet_radius_dx * sc.dx,
        wet_coverage: cfg.wall.wet_coverage,
        wall_pressure_floor: cfg.wall.clamp_negative_pressure,
        wall_pressure: cfg.wall.pressure,
        push_fw: cfg.wall.push_factor * push(cfg.surface.s_fw),
        push_fn: cfg.wall.push_factor * push(cfg.surface.s_fn),
        // acts only where the scene has a wall (the solver's plan)
        boundary: (cfg.wall.boundary_d > 0.0)
            .then_some((cfg.wall.boundary_r0_dx * sc.dx, cfg.wall.boundary_d)),
        wall_slip: cfg.wall.slip,
        fw_fixed_core: cfg.surface.fw_fixed_core,
        fluid_pressure_floor: cfg.sph.clamp_negative_pressure,
        exact_sums: cfg.sph.exact_sums,
        lane_forces: cfg.sph.lane_forces,
        skin: cfg.sph.skin,
        dt: cfg.sph.dt,
        adaptive_dt: cfg.sph.adaptive_dt,
        cfl_sound: cfg.sph.cfl_sound,
        cfl_force: cfg.sph.cfl_force,
        limits: sc.limits.clone(),
    }
}

/// What a built scene leaves besides the simulation.
#[derive(Clone, Debug)]
pub struct SceneInfo<const D: usize> {
    pub dx: f64,
    pub sides: [usize; D],
}

/// Build the scene of a validated configuration and the simulation at t = 0, at rest.
pub fn setup<const D: usize>(cfg: &Config) -> Result<(Simulation<D>, SceneInfo<D>), RunError> {
    let sc = scene::build::<D>(cfg)?;
    let prm = params(cfg, &sc);
    let info = SceneInfo {
        dx: sc.dx,
        sides: sc.sides,
    };
    let vel0 = vec![[0.0; D]; sc.fluid.len()];
    let sim = Simulation::new(prm, sc.fluid, vel0, sc.wall).map_err(RunError::UnstableStart)?;
    Ok((sim, info))
}

/// The reader's options of a configuration; `bootstrap` replicates for the drop-shape
/// reader's uncertainty (0 for the per-sample readings, `measure.bootstrap` for the window).
pub fn measure_options(cfg: &Config, bootstrap: usize) -> MeasureOptions {
    MeasureOptions {
        method: cfg.measure.method,
        slab_width: cfg.measure.slab_width_dx,
        bootstrap,
        planes: cfg.measure.planes,
        ..Default::default()
    }
}

/// The contact angles of the current fluid positions.
pub fn measure_angles<const D: usize>(
    sim: &Simulation<D>,
    cfg: &Config,
) -> Result<Angles, MeasureError> {
    measure::measure::<D>(&sim.fluid.pos, &measure_options(cfg, 0))
}

/// The dimension-free part of a run's result, for callers that take the dimension from the
/// configuration.
pub struct Finished {
    pub summary: Summary,
    pub samples: Vec<Sample>,
    /// total fluid mass (kg, or kg/m in 2D)
    pub fluid_mass: f64,
    /// the figure data, when asked for
    pub detail: Option<Detail>,
}

/// [`simulate`] in the dimension of `cfg`, without an observer, keeping what needs no `D`.
pub fn simulate_any(cfg: &Config, with_detail: bool) -> Result<Finished, RunError> {
    fn keep<const D: usize>(r: RunResult<D>, with_detail: bool) -> Finished {
        Finished {
            detail: with_detail.then(|| detail(&r)),
            fluid_mass: r.sim.params.m_fluid * r.sim.fluid.len() as f64,
            summary: r.summary,
            samples: r.samples,
        }
    }
    let opts = RunOptions::default();
    match cfg.scene.dim {
        2 => simulate::<2>(cfg, &opts, &mut |_| {}).map(|r| keep(r, with_detail)),
        _ => simulate::<3>(cfg, &opts, &mut |_| {}).map(|r| keep(r, with_detail)),
    }
}

/// The data of the time and side-view figures of a finished run (see [`Detail`]).
pub fn detail<const D: usize>(res: &RunResult<D>) -> Detail {
    let cfg = &res.config;
    let opts = measure_options(cfg, 0);
    let pos = &res.sim.fluid.pos;
    // a run that blew up may have non-finite positions, which have no side view
    let side = if pos.len() >= 2 && pos.iter().flatten().all(|x| x.is_finite()) {
        measure::section::<D>(pos, cfg.measure.slab_width_dx)
    } else {
        Vec::new()
    };
    let end = res
        .summary
        .stable
        .then(|| measure::measure::<D>(pos, &opts).ok())
        .flatten();
    let tangent = |a: &measure::ContactAngle| Tangent {
        deg: a.deg,
        err_deg: a.err_deg,
        contact_m: a.contact_m,
    };
    Detail {
        dim: D,
        mass_mg: cfg.scene.mass_mg,
        t_gravity_s: cfg.run.t_gravity,
        t_window_s: window_start(cfg, res.summary.stop_reason, res.sim.time()),
        t_end_s: res.sim.time(),
        wall_x_m: opts.wall_x,
        series: res
            .samples
            .iter()
            .map(|s| AngleSample {
                t_s: s.t,
                angles: s.angles,
            })
            .collect(),
        side,
        receding: end.as_ref().map(|a| tangent(&a.receding)),
        advancing: end.as_ref().map(|a| tangent(&a.advancing)),
        profile: end
            .as_ref()
            .map(|a| a.profile_m.clone())
            .unwrap_or_default(),
        status_fit: res.summary.status_detail.clone(),
    }
}

/// Diagnostics of the current state, with the angles when a reader is given.
pub fn sample<const D: usize>(
    sim: &Simulation<D>,
    dx: f64,
    reader: Option<&mut measure::Session>,
) -> Sample {
    let a = reader.and_then(|r| r.read_frame(&sim.fluid.pos).ok());
    let f = &sim.fluid;
    let n = f.len() as f64;
    let m = sim.params.m_fluid;
    let rho0 = sim.params.eos.rho0;
    let mut com = [0.0; D];
    let mut vcom = [0.0; D];
    let mut ke = 0.0;
    let (mut cmax, mut emax) = (f64::NEG_INFINITY, 0.0f64);
    let (mut lo, mut hi) = (f64::NAN, f64::NAN);
    for i in 0..f.len() {
        for d in 0..D {
            com[d] += f.pos[i][d] / n;
            vcom[d] += f.vel[i][d] / n;
        }
        ke += 0.5 * m * norm2(&f.vel[i]);
        let e = f.rho[i] / rho0 - 1.0;
        cmax = cmax.max(e);
        emax = emax.max(e.abs());
        if f.pos[i][0] < dx {
            let z = f.pos[i][D - 1];
            lo = if lo.is_nan() { z } else { lo.min(z) };
            hi = if hi.is_nan() { z } else { hi.max(z) };
        }
    }
    Sample {
        t: sim.time(),
        com: com.to_vec(),
        vcom: vcom.to_vec(),
        kinetic: ke,
        kinetic_particle: measure::motion::affine_split(&f.pos, &f.vel, m).1,
        max_compression: cmax,
        max_abs_rho_err: emax,
        contact_low: lo,
        contact_high: hi,
        n_wet: sim.wall.wet.iter().filter(|&&w| w).count(),
        wet_low: lowest_wet(sim),
        dt: sim.dt(),
        angles: a.as_ref().map(|a| a.readings()).unwrap_or_default(),
    }
}

/// The lowest height of a wetted wall particle, NaN while none is wetted.
fn lowest_wet<const D: usize>(sim: &Simulation<D>) -> f64 {
    let w = &sim.wall;
    w.pos
        .iter()
        .zip(&w.wet)
        .filter(|(_, wet)| **wet)
        .map(|(p, _)| p[D - 1])
        .fold(f64::NAN, f64::min)
}

/// The acoustic and force CFL limits of Δt ([`integrate::dt_sound`]; [`integrate::dt_force`]
/// at the start's largest acceleration `max_acc`), and a warning for each a fixed Δt exceeds.
fn step_limits(cfg: &Config, max_acc: f64) -> (f64, f64, Vec<String>) {
    let mut warnings = Vec::new();
    let h = cfg.sph.h;
    let dt_sound = integrate::dt_sound(h, cfg.fluid.c, cfg.sph.cfl_sound);
    let dt_force = integrate::dt_force(h, max_acc, cfg.sph.cfl_force);
    if !cfg.sph.adaptive_dt {
        if cfg.sph.dt > dt_sound {
            warnings.push(format!(
                "Δt = {:e} s exceeds the acoustic CFL limit {:.3e} s (0.25 h/c): expect a blow-up",
                cfg.sph.dt, dt_sound
            ));
        }
        if cfg.sph.dt > dt_force {
            warnings.push(format!(
                "Δt = {:e} s exceeds the force CFL limit {:.3e} s at t = 0 (max |a| = {:.3e} m/s²)",
                cfg.sph.dt, dt_force, max_acc
            ));
        }
    }
    (dt_sound, dt_force, warnings)
}

/// The angles read jointly over the kept frames from `t0` on; a failed read or a profile that
/// misses the particles is a warning.
fn read_angle_window<const D: usize>(
    reader: &mut measure::Session,
    frames: &[(f64, Vec<[f64; D]>)],
    t0: f64,
    bootstrap: usize,
    warnings: &mut Vec<String>,
) -> Option<measure::Angles> {
    let picked: Vec<&[[f64; D]]> = frames
        .iter()
        .filter(|(t, _)| *t >= t0 - 1e-12)
        .map(|(_, p)| p.as_slice())
        .collect();
    let w = reader.read_window(&picked, bootstrap);
    match &w {
        Err(e) => warnings.push(format!("angles not measured over the window: {e}")),
        Ok(a) if a.misfit > measure::drop_shape::MISFIT_LIMIT => warnings.push(format!(
            "angles unreliable: the fitted profile misses the particles by {:.0} % of the bulk indicator (rms): the section is not droplet-shaped",
            100.0 * a.misfit
        )),
        Ok(_) => {}
    }
    w.ok()
}

/// Run one simulation of a validated configuration. `observer` is called every few hundred
/// steps. Instability is a result, not an error: the summary says where and when.
pub fn simulate<const D: usize>(
    cfg: &Config,
    opts: &RunOptions,
    observer: &mut dyn FnMut(&Progress),
) -> Result<RunResult<D>, RunError> {
    let started = Instant::now();
    let (mut sim, sc) = setup::<D>(cfg)?;
    let (dt_sound, dt_force, mut warnings) = step_limits(cfg, sim.max_acceleration());
    warnings.extend(scene::mass_mismatch(cfg));
    let mut reader = measure::Session::new(measure_options(cfg, 0));
    let rec = step_to_the_end(&mut sim, sc.dx, cfg, opts, &mut reader, observer)?;
    let stable = rec.instability.is_none();
    let window = if stable {
        read_angle_window(
            &mut reader,
            &rec.frames,
            window_start(cfg, rec.stop, sim.time()),
            cfg.measure.bootstrap,
            &mut warnings,
        )
    } else {
        None
    };
    let up_series: Vec<f64> = rec.samples.iter().map(|s| s.com[D - 1]).collect();
    let times: Vec<f64> = rec.samples.iter().map(|s| s.t).collect();
    let status_result = if stable && sim.time() > cfg.run.t_gravity {
        status::classify(
            &times,
            &up_series,
            cfg.run.t_gravity,
            cfg.measure.status_window,
            cfg.measure.status_threshold_mm_s,
            rec.stop == StopReason::WallEnd,
        )
    } else {
        None
    };
    let wall_time = started.elapsed().as_secs_f64();
    let last = rec.samples.last().expect("at least one sample");
    let up = D - 1;
    let n_fluid = sim.fluid.len();
    let summary = Summary {
        version: crate::VERSION.to_string(),
        dim: D,
        mass_mg: cfg.scene.mass_mg,
        particle_mass_total_mg: (D == 3)
            .then_some(n_fluid as f64 * cfg.scene.particle_mass_kg * 1e6),
        n_fluid,
        n_wall: sim.wall.len(),
        n_wall_active: sim.active_wall_count(),
        block_sides: sc.sides.to_vec(),
        plan: sim.plan,
        steps: sim.steps(),
        neighbour_rebuilds: sim.neighbour_rebuilds(),
        t_end_s: sim.time(),
        stop_reason: rec.stop,
        wall_time_s: wall_time,
        steps_per_s: sim.steps() as f64 / wall_time.max(1e-9),
        fluid_particle_steps_per_s: (sim.steps() as f64 * n_fluid as f64) / wall_time.max(1e-9),
        dt_s: cfg.sph.dt,
        dt_limit_sound_s: dt_sound,
        dt_limit_force_s: dt_force,
        warnings,
        stable,
        instability: rec.instability,
        slide_mm: rec
            .com_at_gravity
            .as_ref()
            .map(|c| (c[up] - last.com[up]) * 1e3),
        com_at_gravity_m: rec.com_at_gravity,
        com_final_m: last.com.clone(),
        final_speed_down_mm_s: -last.vcom[up] * 1e3,
        angle_method: cfg.measure.method.name().to_string(),
        window_frames: window.as_ref().map_or(0, |a| a.frames),
        angle_misfit: window.as_ref().map(|a| a.misfit),
        angle_quadratic_sections: window.as_ref().map_or(0, |a| a.quadratic),
        contact_length_mm: window.as_ref().map(|a| a.contact_length_m * 1e3),
        film_above_mm: window.as_ref().map(|a| a.film_above_m * 1e3),
        film_below_mm: window.as_ref().map(|a| a.film_below_m * 1e3),
        first_layer_dx: if sim.plan.wall {
            measure::first_layer::first_layer_dx(&sim.fluid.pos, sc.dx)
        } else {
            None
        },
        angles: window.as_ref().map(|a| a.readings()).unwrap_or_default(),
        status: status_result.as_ref().map(|s| s.status.to_string()),
        status_detail: status_result,
    };
    Ok(RunResult {
        config: cfg.clone(),
        summary,
        samples: rec.samples,
        sim,
    })
}

/// Where the reported angle window starts for a run that stopped at `t` for `stop`: the last
/// `measure.angle_window`·t_end before t_end (or before t, if it ended earlier); after a
/// settled stop, the last window before it, as the criterion compared it.
fn window_start(cfg: &Config, stop: StopReason, t: f64) -> f64 {
    let w = cfg.measure.angle_window;
    if stop == StopReason::Settled {
        t - w * cfg.run.t_end
    } else {
        (cfg.run.t_end * (1.0 - w)).min(t)
    }
}

/// What the stepping recorded.
struct Record<const D: usize> {
    samples: Vec<Sample>,
    /// the positions of the samples of the last angle window (time, fluid positions), read
    /// jointly at the end
    frames: Vec<(f64, Vec<[f64; D]>)>,
    /// centre of mass when gravity came on
    com_at_gravity: Option<Vec<f64>>,
    instability: Option<Instability>,
    stop: StopReason,
}

/// Step to `run.t_end` (or `max_steps`, the wall's end, a blow-up or a settled answer),
/// sampling every `run.sample_dt` (with the angles inside the angle window, or always with
/// `measure.angles_in_timeseries`), keeping the angle window's frames, writing VTK snapshots
/// and calling `observer` every 200 steps. The last sample is at the last step.
fn step_to_the_end<const D: usize>(
    sim: &mut Simulation<D>,
    dx: f64,
    cfg: &Config,
    opts: &RunOptions,
    reader: &mut measure::Session,
    observer: &mut dyn FnMut(&Progress),
) -> Result<Record<D>, RunError> {
    let t_end = cfg.run.t_end;
    let t_window = t_end * (1.0 - cfg.measure.angle_window);
    let angles_at = |t: f64| cfg.measure.angles_in_timeseries || t >= t_window - 1e-12;
    let mut samples = vec![sample(sim, dx, angles_at(0.0).then_some(&mut *reader))];
    let w_angle = cfg.measure.angle_window * t_end;
    let mut frames: Vec<(f64, Vec<[f64; D]>)> = vec![(sim.time(), sim.fluid.pos.clone())];
    let keep_frame = |frames: &mut Vec<(f64, Vec<[f64; D]>)>, sim: &Simulation<D>| {
        let now = sim.time();
        frames.retain(|(t, _)| *t >= now - w_angle - 1e-9 * t_end.max(1e-30) && *t < now);
        frames.push((now, sim.fluid.pos.clone()));
    };
    let mut next_sample = cfg.run.sample_dt;
    let mut com_at_gravity: Option<Vec<f64>> = if cfg.run.t_gravity <= 0.0 {
        Some(samples[0].com.clone())
    } else {
        None
    };
    let mut instability = None;
    let mut stop = StopReason::EndTime;
    let write_vtk = |sim: &Simulation<D>, index: u64| -> std::io::Result<()> {
        if let Some(dir) = &opts.vtk_dir {
            std::fs::create_dir_all(dir)?;
            output::write_atomic(
                &dir.join(format!("step_{index:06}.vtu")),
                &output::particles_vtu(D, particle_rows(sim)),
            )?;
        }
        Ok(())
    };
    if opts.vtk_every > 0 {
        write_vtk(sim, 0)?;
    }
    // a time epsilon so that t_end = k·Δt ends after k steps despite round-off
    let eps = 1e-6 * cfg.sph.dt;
    loop {
        if let Some(ms) = opts.max_steps {
            if sim.steps() >= ms {
                stop = StopReason::StepLimit;
                break;
            }
        } else if sim.time() >= t_end - eps {
            break;
        }
        match sim.step() {
            Ok(StepEvent::Continue) => {}
            Ok(StepEvent::ReachedWallEnd) => {
                stop = StopReason::WallEnd;
                break;
            }
            Err(e) => {
                instability = Some(e);
                stop = StopReason::Unstable;
                break;
            }
        }
        if com_at_gravity.is_none() && sim.time() >= cfg.run.t_gravity - eps {
            com_at_gravity = Some(sample(sim, dx, None).com);
        }
        if sim.time() >= next_sample - eps {
            let with_angles = angles_at(sim.time());
            samples.push(sample(sim, dx, with_angles.then_some(&mut *reader)));
            keep_frame(&mut frames, sim);
            next_sample += cfg.run.sample_dt;
            if cfg.run.early_stop && settled(&samples, D - 1, cfg) {
                stop = StopReason::Settled;
                break;
            }
        }
        if opts.vtk_every > 0 && sim.steps().is_multiple_of(opts.vtk_every) {
            write_vtk(sim, sim.steps())?;
        }
        if sim.steps().is_multiple_of(200) {
            observer(&Progress {
                t: sim.time(),
                t_end,
                steps: sim.steps(),
                max_steps: opts.max_steps,
            });
        }
    }
    let stable = instability.is_none();
    match samples.last_mut() {
        Some(s) if s.t >= sim.time() => {
            if s.angles.receding_deg().is_none() && stable {
                *s = sample(sim, dx, Some(&mut *reader));
            }
        }
        _ => samples.push(sample(sim, dx, stable.then_some(&mut *reader))),
    }
    if frames.last().is_none_or(|f| f.0 < sim.time()) {
        keep_frame(&mut frames, sim);
    }
    Ok(Record {
        samples,
        frames,
        com_at_gravity,
        instability,
        stop,
    })
}

/// Fluid rows, then the wall particles that matter (wetted, or within h of fluid at the end).
pub fn particle_rows<const D: usize>(sim: &Simulation<D>) -> impl Iterator<Item = ParticleRow<'_>> {
    let f = &sim.fluid;
    let w = &sim.wall;
    let zero: &'static [f64] = &[0.0; 3];
    let fluid = (0..f.len()).map(move |i| ParticleRow {
        pos: &f.pos[i],
        vel: &f.vel[i],
        rho: f.rho[i],
        p: f.p[i],
        kind: "fluid",
        wet: false,
    });
    let active = sim.active_wall_mask();
    let wall = (0..w.len())
        .filter(move |&j| w.wet[j] || active[j])
        .map(move |j| ParticleRow {
            pos: &w.pos[j],
            vel: &zero[..D],
            rho: w.rho[j],
            p: w.p[j],
            kind: "wall",
            wet: w.wet[j],
        });
    fluid.chain(wall)
}

/// Errors of a run (not instabilities, which are results).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("the start state is already unstable: {0}")]
    UnstableStart(Instability),
    #[error("writing results: {0}")]
    Io(#[from] std::io::Error),
}

/// Write `config.toml`, `summary.json`, `timeseries.csv` and `particles_final.csv` into `dir`.
pub fn write_outputs<const D: usize>(dir: &Path, res: &RunResult<D>) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    output::write_atomic(&dir.join("config.toml"), res.config.to_toml().as_bytes())?;
    let json = serde_json::to_string_pretty(&res.summary).expect("summary serialises");
    output::write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    output::write_atomic(
        &dir.join("timeseries.csv"),
        &timeseries_csv::<D>(&res.samples),
    )?;
    output::write_atomic(
        &dir.join("detail.json"),
        &serde_json::to_vec(&detail(res)).expect("detail serialises"),
    )?;
    output::write_atomic(
        &dir.join("particles_final.csv"),
        &output::particles_csv(D, particle_rows(&res.sim)),
    )?;
    Ok(())
}

/// The time series as CSV with units in the header.
pub fn timeseries_csv<const D: usize>(samples: &[Sample]) -> Vec<u8> {
    let axes = &["x", "y", "z"][..D];
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["t_s".to_string()];
    header.extend(axes.iter().map(|a| format!("com_{a}_m")));
    header.extend(axes.iter().map(|a| format!("vcom_{a}_m_s")));
    header.extend(
        [
            "kinetic_J",
            "kinetic_particle_J",
            "max_compression",
            "max_abs_rho_err",
            "contact_low_m",
            "contact_high_m",
            "n_wet",
            "wet_low_m",
            "dt_s",
            "receding_deg",
            "receding_err_deg",
            "advancing_deg",
            "advancing_err_deg",
        ]
        .map(String::from),
    );
    w.write_record(&header).expect("in-memory write");
    for s in samples {
        let mut r = vec![format!("{:e}", s.t)];
        r.extend(s.com.iter().chain(&s.vcom).map(|x| format!("{x:e}")));
        r.extend(
            [
                s.kinetic,
                s.kinetic_particle,
                s.max_compression,
                s.max_abs_rho_err,
                s.contact_low,
                s.contact_high,
            ]
            .map(|x| format!("{x:e}")),
        );
        r.push(s.n_wet.to_string());
        r.push(format!("{:e}", s.wet_low));
        r.push(format!("{:e}", s.dt));
        let g = &s.angles;
        for a in [
            g.receding_deg(),
            g.receding_err_deg(),
            g.advancing_deg(),
            g.advancing_err_deg(),
        ] {
            r.push(a.map(|x| format!("{x:.3}")).unwrap_or_default());
        }
        w.write_record(&r).expect("in-memory write");
    }
    w.into_inner().expect("in-memory write")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sph.nu_start` acts until `sph.nu_start_until_s` and `sph.nu` after; without it the
    /// start's viscosity is the run's, whatever t.
    #[test]
    fn the_start_viscosity_acts_until_its_time_and_water_s_after() {
        let sets = |extra: &[&str]| -> Vec<String> {
            let mut v = vec!["sph.viscosity=laminar".to_string(), "sph.nu=1e-6".into()];
            v.extend(extra.iter().map(|s| s.to_string()));
            v
        };
        let cfg = Config::resolve(
            Some(3),
            None,
            &sets(&["sph.nu_start=1e-7", "sph.nu_start_until_s=0.05"]),
        )
        .unwrap();
        let sc = scene::build::<3>(&cfg).unwrap();
        let p = params(&cfg, &sc);
        let (c, h) = (cfg.fluid.c, cfg.sph.h);
        assert_eq!(p.visc_at(0.0), Monaghan::laminar(1e-7, 3, c, h));
        assert_eq!(p.visc_at(0.049), Monaghan::laminar(1e-7, 3, c, h));
        assert_eq!(p.visc_at(0.05), Monaghan::laminar(1e-6, 3, c, h));
        assert_eq!(p.visc_at(1.0), p.visc);
        let plain = Config::resolve(Some(3), None, &sets(&[])).unwrap();
        let p = params(&plain, &sc);
        assert_eq!(p.visc_at(0.0), p.visc);
        for (extra, want) in [
            (
                vec!["sph.nu_start_until_s=0.05"],
                "sph.nu_start must be > 0",
            ),
            (vec!["sph.nu_start=-1"], "sph.nu_start"),
        ] {
            let e = Config::resolve(Some(3), None, &sets(&extra))
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{e}");
        }
        let e = Config::resolve(
            Some(3),
            None,
            &[
                "sph.nu_start=1e-7".into(),
                "sph.nu_start_until_s=0.05".into(),
            ],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("needs sph.viscosity = \"laminar\""), "{e}");
        // the solver runs with it: ν = 1e-7 at the start is the run of ν = 1e-7, bit for bit,
        // and not the run of ν = 1e-6
        let run = |extra: &[&str]| {
            let cfg = Config::resolve(Some(3), None, &sets(extra)).unwrap();
            let (mut sim, _) = setup::<3>(&cfg).unwrap();
            for _ in 0..20 {
                sim.step().unwrap();
            }
            sim.fluid.pos
        };
        let started = run(&["sph.nu_start=1e-7", "sph.nu_start_until_s=1"]);
        assert_eq!(started, run(&["sph.nu=1e-7"]));
        assert_ne!(started, run(&[]));
    }

    /// `wet_low` is the lowest wetted wall particle's height, NaN before any is wetted, and it
    /// follows the wall's flags, not the fluid.
    #[test]
    fn the_wet_band_s_low_end_is_the_lowest_wetted_wall_particle() {
        let cfg = Config::defaults(2).unwrap();
        let (mut sim, sc) = setup::<2>(&cfg).unwrap();
        sim.wall.wet.iter_mut().for_each(|w| *w = false);
        assert!(sample(&sim, sc.dx, None).wet_low.is_nan());
        let zs: Vec<f64> = sim.wall.pos.iter().map(|p| p[1]).collect();
        let picks = [0, 1, zs.len() / 2];
        for &j in &picks {
            sim.wall.wet[j] = true;
        }
        let want = picks.iter().map(|&j| zs[j]).fold(f64::INFINITY, f64::min);
        assert_eq!(sample(&sim, sc.dx, None).wet_low, want);
        assert!(want.is_finite());
        let s = timeseries_csv::<2>(&[sample(&sim, sc.dx, None)]);
        let text = String::from_utf8(s).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        let k = head.iter().position(|&h| h == "wet_low_m").unwrap();
        assert_eq!(row[k].parse::<f64>().unwrap(), want);
    }

    #[test]
    fn the_scaled_push_is_the_wall_strength_over_the_fluids() {
        let mut cfg = Config::defaults(3).unwrap();
        let sc = scene::build::<3>(&cfg).unwrap();
        let p = params::<3>(&cfg, &sc);
        assert_eq!((p.push_fw, p.push_fn), (1.0, 1.0));
        cfg.wall.scaled_push = true;
        let p = params::<3>(&cfg, &sc);
        let s = &cfg.surface;
        assert_eq!(p.push_fw, s.s_fw / s.s_ff);
        assert_eq!(p.push_fn, s.s_fn / s.s_ff);
        assert!(
            p.push_fn < 1e-2,
            "the thesis's dry wall is nearly without adhesion"
        );
        // the wall counts in the fluid's density with its own mass unless left out
        assert_eq!(p.m_wall_density, p.m_wall);
        cfg.wall.in_density = false;
        assert_eq!(params::<3>(&cfg, &sc).m_wall_density, 0.0);
        cfg.wall.in_density = true;
        // a push factor multiplies both; the boundary force is off unless D > 0
        cfg.wall.push_factor = 0.5;
        let q = params::<3>(&cfg, &sc);
        assert_eq!((q.push_fw, q.push_fn), (0.5 * p.push_fw, 0.5 * p.push_fn));
        assert_eq!(q.boundary, None);
        cfg.wall.boundary_d = 0.1;
        let q = params::<3>(&cfg, &sc);
        assert_eq!(q.boundary, Some((0.5 * sc.dx, 0.1)));
    }

    /// Samples every ms to t_end = 0.15 s (gravity at 0.05 s): the centre of mass slides at
    /// `speed` (m/s) with a wobble, the angles follow `angle(t)` with ± 1°.
    fn samples(speed: f64, angle: impl Fn(f64) -> (f64, f64)) -> Vec<Sample> {
        (0..=150)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let (r, a) = angle(t);
                let wobble = 2e-6 * (t * 700.0).sin() + 1e-6 * ((k * 7919 % 13) as f64 / 13.0);
                let angles = Readings::new(
                    Some(Reading::new(r + (k % 3) as f64 - 1.0, 1.0)),
                    Some(Reading::new(a - (k % 3) as f64 + 1.0, 1.0)),
                );
                Sample {
                    com: vec![0.0, 0.0, -speed * (t - 0.05).max(0.0) + wobble],
                    ..Sample::quiet(t, 3, angles)
                }
            })
            .collect()
    }

    fn first_settled(s: &[Sample]) -> Option<f64> {
        let cfg = Config::defaults(3).unwrap();
        (1..=s.len())
            .find(|&n| settled(&s[..n], 2, &cfg))
            .map(|n| s[n - 1].t)
    }

    #[test]
    fn a_run_is_settled_only_when_its_status_is_decided_and_its_angles_stopped_moving() {
        // at rest with steady angles: settled at the earliest allowed time, half the gravity phase
        let t = first_settled(&samples(0.0, |_| (60.0, 90.0))).unwrap();
        assert!((t - 0.10).abs() < 1.5e-3, "{t}");
        // sliding fast, steady angles: settled too
        assert!(first_settled(&samples(0.1, |_| (40.0, 95.0))).is_some());
        // angles drifting by 1° per ms: never
        assert_eq!(
            first_settled(&samples(0.0, |t| (60.0 - 1e3 * t, 90.0))),
            None
        );
        // sliding at the threshold (5 mm/s): the status is never decided
        assert_eq!(first_settled(&samples(0.005, |_| (60.0, 90.0))), None);
    }
}
