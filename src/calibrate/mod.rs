//! Calibration: fit the fluid–fluid, fluid–wetted-wall and fluid–non-wetted-wall strengths and
//! the speed of sound so that the simulated angles and statuses match the experiment.
//!
//! Kept apart as argmin keeps them: the [`Simulator`] (what one evaluation of one mass costs, a
//! trait so the loop can be tested against a cheap stand-in), the pure [`objective`], the search
//! [`Space`] (the physical parameters mapped to a unit cube: log s, linear c), the solvers
//! (argmin's Nelder–Mead and particle swarm, and the Kriging surrogate of [`surrogate`] as an
//! argmin solver; all seeded) and the observer (a callback per evaluation).
//!
//! The time step follows c: Δt = 0.2·h/c, below the acoustic CFL limit 0.25·h/c, so a larger c
//! stays stable.

pub mod history;
pub mod job;
pub mod objective;
pub mod store;
pub mod surrogate;

use crate::config::Config;
use crate::experiment::Observation;
use crate::farm;
pub use crate::results::calibration::{Floor, Method, Params, SeedAngles, SeedScatter, Space};
use crate::results::{Detail, Reading, Readings};
use crate::run;
use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use objective::{Objective, SimOutcome};
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;
use std::time::Instant;
use store::Store;

/// The calibrated parameters, in this order.
pub const NAMES: [&str; 4] = ["s_ff", "s_fw", "s_fn", "c"];

impl Space {
    /// Default bounds: the s around the thesis's values over about a decade each side (s_fn's
    /// lower bound is the thesis's 3D value), c from the thesis's value up to 2.5 times it. In
    /// 3D the region the stability map shows unstable is left out (`reports/stress-3d`: s_ff =
    /// 0.1 and s_fn = 0.1 blow up at 10 mg, c = 8 m/s lets 30 mg compress past 20 %), so
    /// s_ff ≤ 0.07, s_fn ≤ 0.05 and c ≥ 10 m/s.
    pub fn defaults(dim: usize) -> Self {
        if dim == 2 {
            Space {
                lo: [0.1, 0.05, 0.02, 10.0],
                hi: [1.0, 1.0, 0.8, 30.0],
                fixed: [None; 4],
            }
        } else {
            Space {
                lo: [0.01, 0.005, 0.00005, 10.0],
                hi: [0.07, 0.1, 0.05, 20.0],
                fixed: [None; 4],
            }
        }
    }

    /// Check the bounds; the message names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        for (k, name) in NAMES.iter().enumerate() {
            let (l, h) = (self.lo[k], self.hi[k]);
            if !(l.is_finite() && h.is_finite() && l > 0.0 && h > l) {
                return Err(format!(
                    "bounds of {name} are empty or not positive: [{l}, {h}]"
                ));
            }
            if let Some(v) = self.fixed[k]
                && !(v.is_finite() && v > 0.0)
            {
                return Err(format!("--fix {name}={v}: the value must be positive"));
            }
        }
        if self.free().is_empty() {
            return Err("every parameter is fixed: nothing to calibrate".into());
        }
        Ok(())
    }

    /// Indices of the free parameters.
    pub fn free(&self) -> Vec<usize> {
        (0..4).filter(|&k| self.fixed[k].is_none()).collect()
    }

    /// Unit-cube coordinates (one per free parameter, clamped to [0, 1]) to physical values:
    /// s log-uniformly, c linearly.
    pub fn to_physical(&self, u: &[f64], base: &Params) -> Params {
        let mut p = *base;
        for (k, v) in self.fixed.iter().enumerate() {
            if let Some(v) = v {
                p[k] = *v;
            }
        }
        for (i, &k) in self.free().iter().enumerate() {
            let t = u[i].clamp(0.0, 1.0);
            let v = if k < 3 {
                (self.lo[k].ln() + t * (self.hi[k].ln() - self.lo[k].ln())).exp()
            } else {
                self.lo[k] + t * (self.hi[k] - self.lo[k])
            };
            p[k] = v.clamp(self.lo[k], self.hi[k]);
        }
        p
    }

    /// Physical values to unit-cube coordinates of the free parameters.
    pub fn to_unit(&self, p: &Params) -> Vec<f64> {
        self.free()
            .iter()
            .map(|&k| {
                let v = p[k].clamp(self.lo[k], self.hi[k]);
                if k < 3 {
                    (v.ln() - self.lo[k].ln()) / (self.hi[k].ln() - self.lo[k].ln())
                } else {
                    (v - self.lo[k]) / (self.hi[k] - self.lo[k])
                }
            })
            .collect()
    }
}

/// One simulation of one mass at one parameter set.
pub trait Simulator: Sync {
    /// The outcome at `params` for `mass_mg`, averaged over the simulator's own seeds.
    fn simulate(&self, params: &Params, mass_mg: f64) -> SimOutcome;
    /// One run with jitter seed `seed` (replicates with common random numbers: the same seeds
    /// at every point). A simulator without seeds answers [`Simulator::simulate`].
    fn simulate_seed(&self, params: &Params, mass_mg: f64, seed: u64) -> SimOutcome {
        let _ = seed;
        self.simulate(params, mass_mg)
    }
    /// Many one-seed runs `(params, mass, seed)` at once, answered in order: in parallel here;
    /// the SPH simulator hands all that are not in its store to the [`farm`] in one batch.
    fn simulate_many(&self, runs: &[(Params, f64, u64)]) -> Vec<SimOutcome> {
        runs.par_iter()
            .map(|(p, m, s)| self.simulate_seed(p, *m, *s))
            .collect()
    }
    /// Every mass at one point, each averaged over the simulator's own seeds.
    fn simulate_masses(&self, params: &Params, masses: &[f64]) -> Vec<SimOutcome> {
        masses
            .par_iter()
            .map(|&m| self.simulate(params, m))
            .collect()
    }
}

/// The real simulator: the configured scene with the parameters set, through the on-disk store.
pub struct SphSimulator {
    pub base: Config,
    pub store: Store,
    /// simulations actually run (not found in the store) by this process
    pub ran: std::sync::atomic::AtomicUsize,
    /// jitter seeds each mass is simulated with (`--seeds N`: the base seed and the N − 1 after
    /// it); one outcome per mass is their average ([`average_seeds`])
    pub seeds: Vec<u64>,
}

impl SphSimulator {
    /// The full configuration of one simulation.
    pub fn config(&self, p: &Params, mass_mg: f64) -> Config {
        let mut c = self.base.clone();
        c.surface.s_ff = p[0];
        c.surface.s_fw = p[1];
        c.surface.s_fn = p[2];
        c.fluid.c = p[3];
        c.sph.dt = crate::sph::integrate::dt_sound(c.sph.h, p[3], 0.2);
        c.scene.mass_mg = mass_mg;
        c
    }
}

impl Simulator for SphSimulator {
    fn simulate(&self, p: &Params, mass_mg: f64) -> SimOutcome {
        self.simulate_masses(p, &[mass_mg]).remove(0)
    }

    /// One simulation of one mass with one seed, from the store when it finished before.
    fn simulate_seed(&self, p: &Params, mass_mg: f64, seed: u64) -> SimOutcome {
        self.simulate_many(&[(*p, mass_mg, seed)]).remove(0)
    }

    /// The runs found in the store are read; the rest go to the farm as one batch, and each is
    /// stored as soon as it finishes (a store that cannot be written costs a rerun later, never
    /// this result; the figure data goes first, so a stored outcome has it).
    fn simulate_many(&self, runs: &[(Params, f64, u64)]) -> Vec<SimOutcome> {
        let cfgs: Vec<Config> = runs
            .iter()
            .map(|(p, m, s)| {
                let mut c = self.config(p, *m);
                c.scene.seed = *s;
                c
            })
            .collect();
        let mut out: Vec<Option<SimOutcome>> = cfgs.iter().map(|c| self.store.get(c)).collect();
        let todo: Vec<usize> = (0..cfgs.len()).filter(|&i| out[i].is_none()).collect();
        let tasks: Vec<SimTask> = todo.iter().map(|&i| SimTask(cfgs[i].clone())).collect();
        let done = farm::map(&tasks, |k, (outcome, detail)| {
            let cfg = &tasks[k].0;
            if let Some(d) = detail {
                let _ = self.store.put_detail(cfg, d);
            }
            let _ = self.store.put(cfg, outcome);
        });
        self.ran
            .fetch_add(todo.len(), std::sync::atomic::Ordering::Relaxed);
        for (i, (o, _)) in todo.into_iter().zip(done) {
            out[i] = Some(o);
        }
        out.into_iter()
            .map(|o| o.expect("every run answered"))
            .collect()
    }

    /// Every mass × seed in one batch, each mass's seeds then averaged ([`average_seeds`]; one
    /// seed: its outcome as it is).
    fn simulate_masses(&self, p: &Params, masses: &[f64]) -> Vec<SimOutcome> {
        let seeds = if self.seeds.len() <= 1 {
            vec![self.base.scene.seed]
        } else {
            self.seeds.clone()
        };
        at_point(self, p, masses, &seeds)
            .into_iter()
            .map(|(_, each)| {
                if each.len() == 1 {
                    each.into_iter().next().expect("one")
                } else {
                    average_seeds(&each)
                }
            })
            .collect()
    }
}

/// One simulation of a resolved configuration as a farm task: its outcome and figure data
/// ([`simulate_config`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SimTask(pub Config);

impl farm::Work for SimTask {
    type Out = (SimOutcome, Option<Detail>);
    const KIND: &'static str = "simulation";
    fn label(&self) -> String {
        let c = &self.0;
        format!(
            "the simulation of {}D {} mg, seed {} (s_ff {:.4e}, s_fw {:.4e}, s_fn {:.4e}, c {:.2} m/s; store key {})",
            c.scene.dim,
            c.scene.mass_mg,
            c.scene.seed,
            c.surface.s_ff,
            c.surface.s_fw,
            c.surface.s_fn,
            c.fluid.c,
            Store::key(c)
        )
    }
    fn run(&self) -> Self::Out {
        simulate_config(&self.0)
    }
    /// particles × simulated time: a 30 mg run costs about three 10 mg ones
    fn cost(&self) -> f64 {
        self.0.scene.mass_mg * self.0.run.t_end
    }
}

/// Every mass run with every seed, handed to `run_all` as one batch of `(mass, seed)`: per
/// mass, its runs in the order of `seeds` (which must not be empty).
pub fn per_mass_and_seed(
    masses: &[f64],
    seeds: &[u64],
    run_all: impl FnOnce(&[(f64, u64)]) -> Vec<SimOutcome>,
) -> Vec<(f64, Vec<SimOutcome>)> {
    assert!(!seeds.is_empty(), "at least one seed");
    let jobs: Vec<(f64, u64)> = masses
        .iter()
        .flat_map(|&m| seeds.iter().map(move |&s| (m, s)))
        .collect();
    let runs = run_all(&jobs);
    assert_eq!(runs.len(), jobs.len(), "one outcome per run");
    masses
        .iter()
        .zip(runs.chunks(seeds.len()))
        .map(|(&m, each)| (m, each.to_vec()))
        .collect()
}

/// Every mass × seed at the one point `p`, as one batch of `sim`'s ([`per_mass_and_seed`]).
pub fn at_point<S: Simulator + ?Sized>(
    sim: &S,
    p: &Params,
    masses: &[f64],
    seeds: &[u64],
) -> Vec<(f64, Vec<SimOutcome>)> {
    per_mass_and_seed(masses, seeds, |runs| {
        sim.simulate_many(&runs.iter().map(|&(m, s)| (*p, m, s)).collect::<Vec<_>>())
    })
}

/// One outcome from the same mass simulated with several jitter seeds: any run that failed
/// makes the whole a failure (it is penalised as one); otherwise the angles are the means, each
/// with the uncertainty √(sd²/N + Σeᵢ²/N²) (the seeds' scatter and their own ±), and the status
/// is the majority's (a tie goes to the first seed's).
pub fn average_seeds(each: &[SimOutcome]) -> SimOutcome {
    if let Some(f) = each
        .iter()
        .find(|o| !o.stable || o.angles.receding.is_none())
    {
        return f.clone();
    }
    let n = each.len() as f64;
    let avg = |receding: bool| {
        let xs: Vec<Reading> = each.iter().filter_map(|o| o.angles.get(receding)).collect();
        if xs.len() != each.len() {
            return None;
        }
        let (m, var) =
            crate::stats::mean_and_variance(xs.iter().map(|x| x.deg)).expect("one per seed");
        let own: f64 = xs.iter().map(|x| x.err_deg * x.err_deg).sum();
        Some(Reading::new(m, (var / n + own / (n * n)).sqrt()))
    };
    let angles = Readings::new(avg(true), avg(false));
    // the majority's status; a tie goes to the first seed's
    use crate::results::status::Status;
    let count = |s: Status| each.iter().filter(|o| o.status == Some(s)).count();
    let counts = [Status::Retent, Status::Moving, Status::Undecided].map(|s| (count(s), s));
    let top = counts.iter().map(|c| c.0).max().expect("three");
    let tied: Vec<Status> = counts.iter().filter(|c| c.0 == top).map(|c| c.1).collect();
    let status = if tied.len() == 1 {
        Some(tied[0])
    } else {
        each[0].status
    };
    SimOutcome {
        mass_mg: each[0].mass_mg,
        stable: true,
        angles,
        status,
        instability: None,
        wall_time_s: each.iter().map(|o| o.wall_time_s).sum(),
    }
}

impl SeedScatter {
    /// From every seed's outcome, mass by mass; `None` with fewer than two seeds, or if any run
    /// failed or could not be measured.
    pub fn from_outcomes(
        seeds: &[u64],
        each: &[(f64, Vec<SimOutcome>)],
        obs: &[Observation],
    ) -> Option<SeedScatter> {
        if seeds.len() < 2 {
            return None;
        }
        let var = |xs: &[f64]| {
            crate::stats::mean_and_variance(xs.iter().copied())
                .expect("one per seed")
                .1
        };
        let mut per_mass = Vec::new();
        let (mut vr, mut va) = (0.0, 0.0);
        for (m, outs) in each {
            let r: Option<Vec<f64>> = outs.iter().map(|o| o.angles.receding_deg()).collect();
            let a: Option<Vec<f64>> = outs.iter().map(|o| o.angles.advancing_deg()).collect();
            let (r, a) = (r?, a?);
            vr += var(&r) / each.len() as f64;
            va += var(&a) / each.len() as f64;
            per_mass.push(SeedAngles {
                mass_mg: *m,
                receding_deg: r,
                advancing_deg: a,
                status: outs.iter().map(|o| o.status).collect(),
            });
        }
        let used: Vec<Observation> = obs
            .iter()
            .filter(|o| each.iter().any(|(m, _)| *m == o.mass_mg))
            .cloned()
            .collect();
        let (sr, sa) = (vr.sqrt(), va.sqrt());
        let floor = |n: usize| {
            let (r, a) = objective::noise_floor(&used, sr, sa, n);
            Floor {
                receding_pct: r,
                advancing_pct: a,
                objective: 0.5 * (r + a),
            }
        };
        Some(SeedScatter {
            seeds: seeds.to_vec(),
            per_mass,
            sd_receding_deg: sr,
            sd_advancing_deg: sa,
            floor_one_seed: floor(1),
            floor_all_seeds: floor(seeds.len()),
        })
    }
}

impl SphSimulator {
    /// The seed scatter at `p` over `masses` (every seed's run, from the store when finished).
    pub fn seed_scatter(
        &self,
        p: &Params,
        masses: &[f64],
        obs: &[Observation],
    ) -> Option<SeedScatter> {
        let each = at_point(self, p, masses, &self.seeds);
        SeedScatter::from_outcomes(&self.seeds, &each, obs)
    }
}

/// Simulate one resolved configuration: its outcome (a failed run is an outcome, not an error)
/// and the data of its figures.
pub fn simulate_config(cfg: &Config) -> (SimOutcome, Option<Detail>) {
    let started = Instant::now();
    let res = run::simulate_any(cfg, true).map(|r| (r.detail, r.summary));
    let mass_mg = cfg.scene.mass_mg;
    match res {
        Ok((detail, s)) => (
            SimOutcome::from_summary(s, started.elapsed().as_secs_f64()),
            detail,
        ),
        Err(e) => (
            SimOutcome::failed(mass_mg, e.to_string(), started.elapsed().as_secs_f64()),
            None,
        ),
    }
}

/// One evaluation: a parameter set, every mass's outcome, the objective.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    pub index: usize,
    pub params: Params,
    pub outcomes: Vec<SimOutcome>,
    pub objective: Objective,
    pub wall_time_s: f64,
    /// jitter seeds averaged into the outcomes
    pub seeds: usize,
    /// history matching's largest implausibility at the point ([`history`])
    pub implausibility: Option<f64>,
}

/// What the calibration was asked to do.
#[derive(Clone, Debug)]
pub struct Settings {
    pub method: Method,
    /// maximum number of evaluations (each runs one simulation per fitted mass)
    pub budget: usize,
    pub seed: u64,
    pub space: Space,
    /// the starting point (physical values; fixed parameters override it)
    pub start: Params,
    /// masses fitted (each must have data)
    pub masses: Vec<f64>,
    /// the replicate jitter seeds run at every point (common random numbers)
    pub seeds: Vec<u64>,
}

/// The result of a calibration.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    pub best: Evaluation,
    pub evaluations: Vec<Evaluation>,
    /// 1-based index of the evaluation that first reached the best objective
    pub evaluations_to_best: usize,
    pub wall_time_s: f64,
    /// the plausible region, from history matching
    pub history: Option<history::HistoryMatch>,
}

/// Called after every evaluation with it and the best so far.
pub type Observer<'a> = dyn FnMut(&Evaluation, &Evaluation) + Send + 'a;

struct Problem<'a> {
    sim: &'a dyn Simulator,
    settings: &'a Settings,
    obs: &'a [Observation],
    log: &'a Mutex<Vec<Evaluation>>,
    observer: Mutex<&'a mut Observer<'a>>,
}

/// The cost answered once the budget is spent.
const SPENT_COST: f64 = 1e12;

impl Problem<'_> {
    fn evaluate(&self, u: &[f64]) -> Result<f64, ArgminError> {
        let n = self.log.lock().expect("log").len();
        if n >= self.settings.budget {
            // argmin unwraps some cost calls, so a spent budget answers a huge cost without
            // simulating; the remaining (bounded) iterations then cost nothing
            return Ok(SPENT_COST);
        }
        let p = self.settings.space.to_physical(u, &self.settings.start);
        let t0 = Instant::now();
        let outcomes = self.sim.simulate_masses(&p, &self.settings.masses);
        let objective = objective::evaluate(&outcomes, self.obs);
        // a step outside the unit cube is evaluated at its clamped point, plus a slope back in
        let outside: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        let total = objective.total + 100.0 * outside;
        let e = Evaluation {
            index: n + 1,
            params: p,
            outcomes,
            objective,
            wall_time_s: t0.elapsed().as_secs_f64(),
            seeds: self.settings.seeds.len().max(1),
            implausibility: None,
        };
        let mut log = self.log.lock().expect("log");
        log.push(e.clone());
        let best = log
            .iter()
            .min_by(|a, b| a.objective.total.total_cmp(&b.objective.total))
            .expect("non-empty")
            .clone();
        drop(log);
        (self.observer.lock().expect("observer"))(&e, &best);
        Ok(total)
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        self.evaluate(u)
    }
}

/// Run the calibration. `observer(evaluation, best so far)` is called after every evaluation.
pub fn calibrate(
    sim: &dyn Simulator,
    obs: &[Observation],
    settings: &Settings,
    observer: &mut (dyn FnMut(&Evaluation, &Evaluation) + Send),
) -> Result<Calibration, String> {
    settings.space.validate()?;
    if settings.budget == 0 {
        return Err("the budget must be at least 1 evaluation".into());
    }
    let started = Instant::now();
    if settings.method == Method::History {
        let (log, matched) = history::history_match(sim, obs, settings, observer)?;
        let mut cal = finish(log, started)?;
        // the best of the points, replications included (a replicated point's last evaluation)
        let best = history::best_of(&matched.points);
        cal.best = cal
            .evaluations
            .iter()
            .rfind(|e| e.params == best.params)
            .expect("evaluated")
            .clone();
        cal.evaluations_to_best = cal
            .evaluations
            .iter()
            .position(|e| e.params == best.params)
            .expect("evaluated")
            + 1;
        cal.history = Some(matched);
        return Ok(cal);
    }
    let log = Mutex::new(Vec::new());
    let problem = Problem {
        sim,
        settings,
        obs,
        log: &log,
        observer: Mutex::new(observer),
    };
    let u0 = settings.space.to_unit(&settings.start);
    let k = u0.len();
    // the start and one step of 0.2 (a fifth of each range) along every axis: Nelder–Mead's
    // simplex and the surrogate's first design
    let mut simplex = vec![u0.clone()];
    for i in 0..k {
        let mut v = u0.clone();
        v[i] = if v[i] + 0.2 <= 1.0 {
            v[i] + 0.2
        } else {
            v[i] - 0.2
        };
        simplex.push(v);
    }
    let result = match settings.method {
        Method::NelderMead => {
            let solver = NelderMead::new(simplex)
                .with_sd_tolerance(1e-4)
                .map_err(|e| e.to_string())?;
            Executor::new(problem, solver)
                .configure(|s| s.max_iters(settings.budget as u64))
                .run()
                .map(|_| ())
        }
        Method::ParticleSwarm => {
            let particles = (2 * k + 2).min(settings.budget.max(2));
            let solver = ParticleSwarm::new((vec![0.0; k], vec![1.0; k]), particles)
                .with_rng_generator(rand::rngs::StdRng::seed_from_u64(settings.seed));
            Executor::new(problem, solver)
                .configure(|s| s.max_iters(settings.budget.div_ceil(particles) as u64))
                .run()
                .map(|_| ())
        }
        Method::History => unreachable!("handled above"),
        Method::Kriging => {
            simplex.truncate(settings.budget);
            let iters = settings.budget - simplex.len();
            let solver = surrogate::Kriging::new(simplex, settings.seed);
            Executor::new(problem, solver)
                .configure(|s| s.max_iters(iters as u64))
                .run()
                .map(|_| ())
        }
    };
    result.map_err(|e| format!("solver failed: {e}"))?;
    finish(log.into_inner().expect("log"), started)
}

fn finish(log: Vec<Evaluation>, started: Instant) -> Result<Calibration, String> {
    let best = log
        .iter()
        .min_by(|a, b| a.objective.total.total_cmp(&b.objective.total))
        .ok_or("no evaluation finished")?
        .clone();
    Ok(Calibration {
        evaluations_to_best: best.index,
        best,
        evaluations: log,
        wall_time_s: started.elapsed().as_secs_f64(),
        history: None,
    })
}

/// `evaluations.csv`: one row per evaluation with the parameters, every mass's angles and
/// statuses, the objective and the wall time.
pub fn evaluations_csv(evals: &[Evaluation], masses: &[f64]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = ["evaluation", "s_ff", "s_fw", "s_fn", "c_m_s"]
        .map(String::from)
        .to_vec();
    for m in masses {
        for f in ["receding_deg", "advancing_deg", "status", "stable"] {
            header.push(format!("m{m}_{f}"));
        }
    }
    header.extend(
        [
            "dev_receding_pct",
            "dev_advancing_pct",
            "wrong_status",
            "failed",
            "objective",
            "wall_time_s",
        ]
        .map(String::from),
    );
    w.write_record(&header).expect("in-memory");
    let opt = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    for e in evals {
        let mut r = vec![e.index.to_string()];
        r.extend(e.params.iter().map(|p| format!("{p:.6e}")));
        for m in masses {
            match e.outcomes.iter().find(|o| o.mass_mg == *m) {
                Some(o) => {
                    r.push(opt(o.angles.receding_deg()));
                    r.push(opt(o.angles.advancing_deg()));
                    r.push(o.status.map(|s| s.to_string()).unwrap_or_default());
                    r.push(o.stable.to_string());
                }
                None => r.extend([String::new(), String::new(), String::new(), String::new()]),
            }
        }
        let j = &e.objective;
        r.extend([
            format!("{:.4}", j.mean_dev_receding_pct),
            format!("{:.4}", j.mean_dev_advancing_pct),
            j.wrong_status.to_string(),
            j.failed.to_string(),
            format!("{:.4}", j.total),
            format!("{:.2}", e.wall_time_s),
        ]);
        w.write_record(&r).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stand-in with a known optimum: the angles equal the experiment exactly at `OPT` and
    /// drift from it smoothly (in log s and in c) away from it.
    struct StandIn {
        obs: Vec<Observation>,
        calls: std::sync::atomic::AtomicUsize,
    }

    const OPT: Params = [0.05, 0.03, 0.01, 12.0];

    impl Simulator for StandIn {
        fn simulate(&self, p: &Params, mass_mg: f64) -> SimOutcome {
            self.calls
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let e = self.obs.iter().find(|o| o.mass_mg == mass_mg).unwrap();
            let d: Vec<f64> = (0..3)
                .map(|k| (p[k] / OPT[k]).ln())
                .chain([(p[3] - OPT[3]) / 4.0])
                .collect();
            let fr = 1.0 + 0.3 * d[0] - 0.4 * d[1] + 0.05 * d[3];
            let fa = 1.0 + 0.2 * d[0] + 0.3 * d[2] - 0.05 * d[3] + 0.1 * d[1] * d[1];
            SimOutcome {
                mass_mg,
                stable: true,
                angles: Readings::new(
                    Some(Reading::new(e.receding_deg * fr, 0.0)),
                    Some(Reading::new(e.advancing_deg * fa, 0.0)),
                ),
                status: Some(e.status),
                instability: None,
                wall_time_s: 0.0,
            }
        }
    }

    /// The stand-in with the real problem's two kinds of roughness: every angle scatters by
    /// N(0, σ²) from one parameter set to the next (the same for the same set, as a simulation
    /// is deterministic), and a droplet slides when its mass exceeds a critical mass
    /// 22.5 mg·s_fw/s_fw,opt (every status right at the optimum, one wrong for s_fw 11 % off).
    struct NoisyStandIn {
        clean: StandIn,
        sigma_deg: f64,
        seed: u64,
    }

    impl NoisyStandIn {
        fn outcome(&self, p: &Params, mass_mg: f64, noisy: bool) -> SimOutcome {
            use crate::results::status::Status;
            let mut o = self.clean.simulate(p, mass_mg);
            o.status = Some(if mass_mg > 22.5 * p[1] / OPT[1] {
                Status::Moving
            } else {
                Status::Retent
            });
            if noisy && self.sigma_deg > 0.0 {
                let mut bytes: Vec<u8> = p.iter().flat_map(|v| v.to_le_bytes()).collect();
                bytes.extend(mass_mg.to_le_bytes());
                bytes.extend(self.seed.to_le_bytes());
                let mut rng = rand::rngs::StdRng::seed_from_u64(store::fnv1a(&bytes));
                let mut normal = || crate::stats::standard_normal(&mut rng);
                for r in [&mut o.angles.receding, &mut o.angles.advancing]
                    .into_iter()
                    .flatten()
                {
                    r.deg += self.sigma_deg * normal();
                }
            }
            o
        }

        /// The objective without the angles' scatter: what a calibration's answer is worth.
        fn true_objective(&self, p: &Params) -> f64 {
            let outcomes: Vec<SimOutcome> = self
                .clean
                .obs
                .iter()
                .map(|o| self.outcome(p, o.mass_mg, false))
                .collect();
            objective::evaluate(&outcomes, &self.clean.obs).total
        }
    }

    impl Simulator for NoisyStandIn {
        fn simulate(&self, p: &Params, mass_mg: f64) -> SimOutcome {
            self.outcome(p, mass_mg, true)
        }
        fn simulate_seed(&self, p: &Params, mass_mg: f64, seed: u64) -> SimOutcome {
            let other = NoisyStandIn {
                clean: StandIn {
                    obs: self.clean.obs.clone(),
                    calls: Default::default(),
                },
                sigma_deg: self.sigma_deg,
                seed: self.seed.wrapping_mul(1_000_003).wrapping_add(seed),
            };
            other.outcome(p, mass_mg, true)
        }
    }

    /// A stand-in averaged over replicate seeds, as [`SphSimulator`] averages its seeds.
    struct Replicated<'a> {
        inner: &'a NoisyStandIn,
        seeds: Vec<u64>,
    }

    impl Simulator for Replicated<'_> {
        fn simulate(&self, p: &Params, mass_mg: f64) -> SimOutcome {
            let each: Vec<SimOutcome> = self
                .seeds
                .iter()
                .map(|&s| self.inner.simulate_seed(p, mass_mg, s))
                .collect();
            average_seeds(&each)
        }
        fn simulate_seed(&self, p: &Params, mass_mg: f64, seed: u64) -> SimOutcome {
            self.inner.simulate_seed(p, mass_mg, seed)
        }
    }

    /// Every method against the noisy stand-in at the real problem's budgets, over 30 noise
    /// draws: the true objective of the point each one returns (quartiles), and the objective it
    /// reported for it. `cargo test --release --lib method_comparison -- --ignored --nocapture`
    #[test]
    #[ignore = "a measurement: prints the comparison table"]
    fn method_comparison_on_the_noisy_stand_in() {
        let quartiles = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
            (q(0.25), q(0.5), q(0.75))
        };
        println!(
            "| σ per angle | budget | seeds | simulations | method | true J of the answer: q25 / median / q75 | reported J (median) | right statuses (median of 5) |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        for sigma in [0.0, 3.0, 7.0] {
            for (budget, n_seeds) in [(12, 1u64), (24, 1), (12, 2)] {
                for method in [
                    Method::NelderMead,
                    Method::ParticleSwarm,
                    Method::Kriging,
                    Method::History,
                ] {
                    let (mut truth, mut reported, mut right) = (vec![], vec![], vec![]);
                    for rep in 1..=30u64 {
                        let (clean, mut settings) = setup(method, budget);
                        settings.seed = rep;
                        settings.seeds = (1..=n_seeds).collect();
                        let obs = clean.obs.clone();
                        let noisy = NoisyStandIn {
                            clean,
                            sigma_deg: sigma,
                            seed: rep,
                        };
                        let sim = Replicated {
                            inner: &noisy,
                            seeds: settings.seeds.clone(),
                        };
                        let cal = calibrate(&sim, &obs, &settings, &mut |_, _| {}).unwrap();
                        truth.push(noisy.true_objective(&cal.best.params));
                        reported.push(cal.best.objective.total);
                        let p = cal.best.params;
                        right.push(
                            obs.iter()
                                .filter(|o| {
                                    noisy.outcome(&p, o.mass_mg, false).status == Some(o.status)
                                })
                                .count() as f64,
                        );
                    }
                    let (a, b, c) = quartiles(truth);
                    println!(
                        "| {sigma}° | {budget} | {n_seeds} | {} | {method:?} | {a:.2} / {b:.2} / {c:.2} | {:.2} | {:.0} |",
                        budget * n_seeds as usize * 5,
                        quartiles(reported).1,
                        quartiles(right).1
                    );
                }
            }
        }
    }

    fn setup(method: Method, budget: usize) -> (StandIn, Settings) {
        let obs = crate::experiment::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/experiment.csv"
        )))
        .unwrap();
        let masses = obs.iter().map(|o| o.mass_mg).collect();
        let settings = Settings {
            method,
            budget,
            seed: 7,
            space: Space::defaults(3),
            start: [0.0375, 0.0375, 0.005, 8.0],
            masses,
            seeds: vec![1],
        };
        (
            StandIn {
                obs,
                calls: Default::default(),
            },
            settings,
        )
    }

    #[test]
    fn both_methods_find_the_known_optimum_within_their_budget() {
        for (method, budget, goal) in [
            (Method::NelderMead, 150, 0.5),
            (Method::ParticleSwarm, 200, 2.0),
            (Method::Kriging, 40, 1.0),
        ] {
            let (sim, settings) = setup(method, budget);
            let obs = sim.obs.clone();
            let mut n = 0;
            let cal = calibrate(&sim, &obs, &settings, &mut |_, _| n += 1).unwrap();
            assert!(cal.evaluations.len() <= budget);
            assert_eq!(n, cal.evaluations.len());
            assert!(
                cal.best.objective.total < goal,
                "{method:?}: best J = {} at {:?}",
                cal.best.objective.total,
                cal.best.params
            );
            // the start point was far from it
            assert!(
                cal.evaluations[0].objective.total > 5.0,
                "start J = {}",
                cal.evaluations[0].objective.total
            );
        }
    }

    #[test]
    fn runs_are_deterministic_and_respect_fixed_parameters() {
        let (sim, mut settings) = setup(Method::ParticleSwarm, 30);
        settings.space.fixed[3] = Some(9.0);
        let obs = sim.obs.clone();
        let a = calibrate(&sim, &obs, &settings, &mut |_, _| {}).unwrap();
        let b = calibrate(&sim, &obs, &settings, &mut |_, _| {}).unwrap();
        let pa: Vec<Params> = a.evaluations.iter().map(|e| e.params).collect();
        let pb: Vec<Params> = b.evaluations.iter().map(|e| e.params).collect();
        assert_eq!(pa, pb);
        assert!(pa.iter().all(|p| p[3] == 9.0));
        assert!(
            pa.iter()
                .all(|p| (0..3)
                    .all(|k| p[k] >= settings.space.lo[k] && p[k] <= settings.space.hi[k]))
        );
    }

    #[test]
    fn bad_settings_are_errors() {
        let (sim, mut settings) = setup(Method::NelderMead, 0);
        let obs = sim.obs.clone();
        assert!(
            calibrate(&sim, &obs, &settings, &mut |_, _| {})
                .unwrap_err()
                .contains("budget")
        );
        settings.budget = 5;
        settings.space.lo[1] = 0.2;
        assert!(
            calibrate(&sim, &obs, &settings, &mut |_, _| {})
                .unwrap_err()
                .contains("s_fw")
        );
        settings.space = Space::defaults(3);
        settings.space.fixed = [Some(1.0); 4];
        assert!(
            calibrate(&sim, &obs, &settings, &mut |_, _| {})
                .unwrap_err()
                .contains("fixed")
        );
        use clap::ValueEnum;
        assert!(Method::from_str("simplex", false).is_err());
        assert_eq!(Method::from_str("nm", false), Ok(Method::NelderMead));
        assert_eq!(Method::from_str("pso", false), Ok(Method::ParticleSwarm));
    }

    #[test]
    fn seeds_average_to_one_outcome() {
        use crate::results::status::Status;
        let o = |r: f64, a: f64, e: f64, s: Status| SimOutcome {
            mass_mg: 10.0,
            stable: true,
            angles: Readings::new(Some(Reading::new(r, e)), Some(Reading::new(a, e))),
            status: Some(s),
            instability: None,
            wall_time_s: 1.0,
        };
        let m = average_seeds(&[
            o(50.0, 80.0, 3.0, Status::Retent),
            o(60.0, 90.0, 4.0, Status::Moving),
            o(70.0, 100.0, 0.0, Status::Moving),
        ]);
        assert_eq!(m.angles.receding_deg(), Some(60.0));
        assert_eq!(m.angles.advancing_deg(), Some(90.0));
        // sd = 10: √(100/3 + (9 + 16)/9)
        let e = (100.0f64 / 3.0 + 25.0 / 9.0).sqrt();
        assert!((m.angles.receding_err_deg().unwrap() - e).abs() < 1e-12);
        assert_eq!(m.status, Some(Status::Moving), "majority");
        assert_eq!(m.wall_time_s, 3.0);
        // a tie goes to the first seed; one failed run fails the whole
        let tie = average_seeds(&[
            o(1.0, 1.0, 0.0, Status::Retent),
            o(1.0, 1.0, 0.0, Status::Moving),
        ]);
        assert_eq!(tie.status, Some(Status::Retent));
        let f = SimOutcome::failed(10.0, "blew up".into(), 1.0);
        assert!(!average_seeds(&[o(1.0, 1.0, 0.0, Status::Retent), f]).stable);
    }

    #[test]
    fn the_unit_cube_maps_log_s_and_linear_c() {
        let s = Space::defaults(3);
        let p = s.to_physical(&[0.0, 1.0, 0.5, 0.5], &[0.0; 4]);
        assert!((p[0] - 0.01).abs() < 1e-15);
        assert!((p[1] - 0.1).abs() < 1e-15);
        assert!((p[2] - (0.00005f64 * 0.05).sqrt()).abs() < 1e-12);
        assert_eq!(p[3], 15.0);
        let u = s.to_unit(&p);
        assert!((u[2] - 0.5).abs() < 1e-12 && (u[3] - 0.5).abs() < 1e-12);
    }
}
