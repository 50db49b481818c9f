//! History matching in waves: calibration of a noisy simulator by ruling out, not by chasing the
//! lowest single reading (Craig, Goldstein, Seheult & Smith 1997; Vernon, Goldstein & Bower 2010,
//! "Galaxy formation: a Bayesian uncertainty analysis").
//!
//! Why: a jitter seed moves a simulated angle by 5–15° at the thesis's resolution, so the
//! objective's differences near the best are noise, and a minimiser of single readings returns
//! the luckiest point (the winner's curse). Here every point is run with the same replicate
//! seeds (common random numbers), the seeds' scatter is measured, and a point is kept only if
//! it is *plausible*: for every fitted mass and angle, the implausibility
//!
//! I = |θ̄_sim − θ_exp| / √(σ²_exp + σ²_model + σ²_sim/n)            (Vernon et al., eq. 3.1)
//!
//! stays below [`CUTOFF`] (3, by Pukelsheim's three-sigma rule for any unimodal distribution),
//! its status is right at every mass and no run blew up. σ_sim is the seeds' standard deviation
//! of that mass and angle, pooled over the points of the search; σ_exp ([`SIGMA_EXP_DEG`]) the
//! reading of an experimental tangent; σ_model ([`MODEL_FRACTION`] of θ_exp) the discrepancy a
//! calibrated model is allowed (the thesis's own deviations are 1–7 %).
//!
//! Each wave:
//! 1. the first is the start point and a Latin hypercube of the unit cube;
//! 2. after a wave, a Gaussian-process emulator per mass and angle ([`surrogate::Model`], its
//!    nugget taking the seeds' noise) predicts the seed-mean angle with its variance at random
//!    candidates of the cube and around the least implausible points; a candidate whose
//!    nearest evaluated point blew up is dropped; the rest are ranked by the emulator's
//!    implausibility (the emulator's variance added to the denominator);
//! 3. the next wave's points are spread over the candidates not ruled out (greedy maximin), or,
//!    when none is, over the least implausible ones;
//! 4. replicate or explore: when the incumbent's (the lowest J) standard error over its seeds
//!    is larger than its lead over the runner-up, one point of the wave goes to running the
//!    incumbent with as many seeds again, instead of to a new point.
//!
//! The budget counts points (replications included); each costs masses × seeds simulations.

use super::objective;
use super::surrogate::{Model, distance};
use super::{Evaluation, Params, Settings, Simulator, average_seeds};
use crate::experiment::Observation;
use crate::results::SimOutcome;
pub use crate::results::calibration::{HistoryMatch, NoiseOf, Point};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

/// A point is ruled out when an implausibility reaches this.
pub const CUTOFF: f64 = 3.0;
/// The experimental angle's reading uncertainty (1σ, degrees).
pub const SIGMA_EXP_DEG: f64 = 2.0;
/// The model discrepancy allowed, as a fraction of the experimental angle (1σ).
pub const MODEL_FRACTION: f64 = 0.05;

/// Random candidates of the whole cube, and perturbations around each of the least implausible
/// points, per wave.
const GLOBAL_CANDIDATES: usize = 4000;
const LOCAL_CANDIDATES: usize = 400;
const LOCAL_CENTRES: usize = 3;
const LOCAL_RADIUS: f64 = 0.1;
/// The least-implausible picks of a wave are at least this far apart (unit cube).
const MIN_SPACING: f64 = 0.05;

/// The runs of one point, mass by mass and seed by seed.
pub struct PointRuns {
    pub unit: Vec<f64>,
    pub params: Params,
    pub seeds: Vec<u64>,
    /// per fitted mass (in the order of the masses), one outcome per seed
    pub each: Vec<Vec<SimOutcome>>,
    /// the wave (1 for a search without waves) and the evaluation that last ran it
    pub wave: usize,
    pub index: usize,
}

/// One point of a wave to run: unit coordinates, parameters, the seeds, and the earlier point
/// it replicates.
type Todo = (Vec<f64>, Params, Vec<u64>, Option<usize>);

/// A Latin hypercube of `n` points in `k` dimensions: each axis cut into `n` strata, one point
/// per stratum, the strata paired at random.
pub fn latin_hypercube(n: usize, k: usize, rng: &mut StdRng) -> Vec<Vec<f64>> {
    let mut cols: Vec<Vec<usize>> = (0..k).map(|_| (0..n).collect()).collect();
    for c in &mut cols {
        for i in (1..n).rev() {
            c.swap(i, rng.random_range(0..=i));
        }
    }
    (0..n)
        .map(|i| {
            (0..k)
                .map(|d| (cols[d][i] as f64 + rng.random::<f64>()) / n as f64)
                .collect()
        })
        .collect()
}

/// The implausibility of a seed-mean angle `sim` (with extra variance `var_sim`) against `exp`.
pub fn implausibility(sim: f64, exp: f64, var_sim: f64) -> f64 {
    let v = SIGMA_EXP_DEG.powi(2) + (MODEL_FRACTION * exp).powi(2) + var_sim;
    (sim - exp).abs() / v.sqrt()
}

/// The pooled seed scatter per fitted mass: √(mean over points of the seeds' variance), from
/// the points whose every seed ran and was read; 0 with no replicate yet.
fn pooled_noise(runs: &[PointRuns], masses: &[f64]) -> Vec<NoiseOf> {
    masses
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            let (mut vr, mut va, mut n) = (0.0, 0.0, 0usize);
            for r in runs {
                let outs = &r.each[i];
                let rs: Option<Vec<f64>> = outs.iter().map(|o| o.angles.receding_deg()).collect();
                let a_all: Option<Vec<f64>> =
                    outs.iter().map(|o| o.angles.advancing_deg()).collect();
                if let (Some(rs), Some(a_s)) = (rs, a_all)
                    && rs.len() >= 2
                    && outs.iter().all(|o| o.stable)
                {
                    vr += crate::stats::mean_and_variance(rs.iter().copied())
                        .expect("2")
                        .1;
                    va += crate::stats::mean_and_variance(a_s.iter().copied())
                        .expect("2")
                        .1;
                    n += 1;
                }
            }
            let n = n.max(1) as f64;
            NoiseOf {
                mass_mg: m,
                sd_receding_deg: (vr / n).sqrt(),
                sd_advancing_deg: (va / n).sqrt(),
            }
        })
        .collect()
}

/// What a point's runs say, given the pooled noise.
fn assess(r: &PointRuns, noise: &[NoiseOf], obs: &[Observation]) -> Point {
    let outcomes: Vec<SimOutcome> = r.each.iter().map(|e| average_seeds(e)).collect();
    let objective = objective::evaluate(&outcomes, obs);
    let per_seed: Vec<f64> = (0..r.seeds.len())
        .map(|k| {
            let o: Vec<SimOutcome> = r.each.iter().map(|e| e[k].clone()).collect();
            objective::evaluate(&o, obs).total
        })
        .collect();
    let objective_se = crate::stats::mean_and_variance(per_seed.iter().copied())
        .map(|(_, v)| (v / per_seed.len() as f64).sqrt())
        .unwrap_or(0.0);
    let n = r.seeds.len() as f64;
    let mut worst: Option<f64> = Some(0.0);
    let mut statuses_right = true;
    for (o, nz) in outcomes.iter().zip(noise) {
        let Some(e) = obs.iter().find(|e| e.mass_mg == o.mass_mg) else {
            continue;
        };
        match (o.stable, o.angles.receding_deg(), o.angles.advancing_deg()) {
            (true, Some(th_r), Some(th_a)) => {
                let ir = implausibility(th_r, e.receding_deg, nz.sd_receding_deg.powi(2) / n);
                let ia = implausibility(th_a, e.advancing_deg, nz.sd_advancing_deg.powi(2) / n);
                worst = worst.map(|w| w.max(ir).max(ia));
            }
            _ => worst = None,
        }
        statuses_right &= o.status == Some(e.status);
    }
    Point {
        index: r.index,
        wave: r.wave,
        params: r.params,
        unit: r.unit.clone(),
        seeds: r.seeds.clone(),
        outcomes,
        objective,
        objective_se,
        implausibility: worst,
        plausible: statuses_right && worst.is_some_and(|w| w < CUTOFF),
    }
}

/// Rank of a point for "least implausible": plausible first, then by implausibility (failed
/// last), then by J.
fn rank_key(p: &Point) -> (bool, f64, f64) {
    (
        !p.plausible,
        p.implausibility.unwrap_or(f64::INFINITY),
        p.objective.total,
    )
}

/// The emulators at `x`: the largest implausibility over masses and angles,
/// |m(x) − θ_exp| / √(σ²_exp + σ²_model + σ²_sim/n + s²(x)), and the predicted mean deviation
/// ½(mean dev θR + mean dev θA) in % (the angle part of J).
fn emulated(
    models: &[(f64, bool, Model)],
    noise: &[NoiseOf],
    obs: &[Observation],
    masses: &[f64],
    n_seeds: f64,
    x: &[f64],
) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut dev = 0.0;
    for (mass, receding, model) in models {
        let i = masses
            .iter()
            .position(|m| m == mass)
            .expect("a fitted mass");
        let e = obs.iter().find(|e| e.mass_mg == *mass).expect("data");
        let (exp, sd) = if *receding {
            (e.receding_deg, noise[i].sd_receding_deg)
        } else {
            (e.advancing_deg, noise[i].sd_advancing_deg)
        };
        let (m, s) = model.predict(x);
        worst = worst.max(implausibility(m, exp, sd * sd / n_seeds + s * s));
        dev += objective::deviation_pct(m, exp) / models.len() as f64;
    }
    (worst, dev)
}

/// Greedy maximin: `n` of `pool`, each the farthest from the evaluated points and those chosen.
fn spread(pool: &[Vec<f64>], taken: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
    let mut chosen: Vec<Vec<f64>> = Vec::new();
    for _ in 0..n {
        let best = pool
            .iter()
            .map(|c| {
                let d = taken
                    .iter()
                    .chain(&chosen)
                    .map(|t| distance(c, t))
                    .fold(f64::INFINITY, f64::min);
                (d, c)
            })
            .filter(|(d, _)| *d > 1e-9)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((_, c)) => chosen.push(c.clone()),
            None => break,
        }
    }
    chosen
}

/// Run the history match within `settings.budget` points; `observer(evaluation, best so far)`
/// after every point. Returns the evaluations (one per point run, a replication again) and the
/// match.
pub fn history_match(
    sim: &dyn Simulator,
    obs: &[Observation],
    settings: &Settings,
    observer: &mut (dyn FnMut(&Evaluation, &Evaluation) + Send),
) -> Result<(Vec<Evaluation>, HistoryMatch), String> {
    let masses = &settings.masses;
    let space = &settings.space;
    let k = space.free().len();
    let seeds = if settings.seeds.is_empty() {
        vec![1]
    } else {
        settings.seeds.clone()
    };
    let mut rng = StdRng::seed_from_u64(settings.seed);
    let budget = settings.budget;
    let mut runs: Vec<PointRuns> = Vec::new();
    let mut log: Vec<Evaluation> = Vec::new();
    let mut next_seed = seeds.iter().max().copied().unwrap_or(0) + 1;
    let mut wave = 0;
    // the first wave: the start and a Latin hypercube
    let first = (k + 1).min(budget);
    let mut design = vec![space.to_unit(&settings.start)];
    design.extend(latin_hypercube(first - 1, k, &mut rng));
    let mut replicate: Option<usize> = None;
    loop {
        wave += 1;
        // the wave's simulations, all at once: (point, mass, seed)
        let mut todo: Vec<Todo> = design
            .iter()
            .map(|u| {
                (
                    u.clone(),
                    space.to_physical(u, &settings.start),
                    seeds.clone(),
                    None,
                )
            })
            .collect();
        if let Some(i) = replicate {
            let more: Vec<u64> = (0..seeds.len() as u64).map(|j| next_seed + j).collect();
            next_seed += seeds.len() as u64;
            todo.push((runs[i].unit.clone(), runs[i].params, more, Some(i)));
        }
        let jobs: Vec<(usize, usize, u64)> = todo
            .iter()
            .enumerate()
            .flat_map(|(t, (_, _, ss, _))| {
                (0..masses.len()).flat_map(move |mi| ss.iter().map(move |&s| (t, mi, s)))
            })
            .collect();
        let t0 = Instant::now();
        let batch: Vec<(Params, f64, u64)> = jobs
            .iter()
            .map(|&(t, mi, s)| (todo[t].1, masses[mi], s))
            .collect();
        let outs: Vec<SimOutcome> = sim.simulate_many(&batch);
        let wall = t0.elapsed().as_secs_f64();
        let mut it = outs.into_iter();
        let mut touched = Vec::new();
        for (unit, params, ss, again) in todo {
            let each: Vec<Vec<SimOutcome>> = (0..masses.len())
                .map(|_| it.by_ref().take(ss.len()).collect())
                .collect();
            let index = log.len() + touched.len() + 1;
            match again {
                Some(i) => {
                    let r = &mut runs[i];
                    r.seeds.extend(&ss);
                    for (a, b) in r.each.iter_mut().zip(each) {
                        a.extend(b);
                    }
                    r.index = index;
                    touched.push(i);
                }
                None => {
                    runs.push(PointRuns {
                        unit,
                        params,
                        seeds: ss,
                        each,
                        wave,
                        index,
                    });
                    touched.push(runs.len() - 1);
                }
            }
        }
        let noise = pooled_noise(&runs, masses);
        let points: Vec<Point> = runs.iter().map(|r| assess(r, &noise, obs)).collect();
        let per = wall / touched.len().max(1) as f64;
        let best = to_evaluation(best_of(&points), per);
        for &i in &touched {
            let e = to_evaluation(&points[i], per);
            log.push(e.clone());
            observer(&e, &best);
        }
        if log.len() >= budget {
            return Ok((log, conclude(points, noise, wave)));
        }
        // the next wave
        let left = budget - log.len();
        let width = left.min((budget / 4).max(2));
        replicate = replicate_or_explore(&points, seeds.len());
        let new = width - usize::from(replicate.is_some());
        design = propose(
            &runs,
            &points,
            &noise,
            obs,
            masses,
            seeds.len(),
            new,
            &mut rng,
        );
        if design.is_empty() && replicate.is_none() {
            return Err("history matching: no candidate left to propose".into());
        }
    }
}

/// Every point's implausibility against the noise pooled over them all, and the plausible
/// region: what history matching concludes from the runs, whichever search made them.
///
/// Without replicates in the runs (one seed per point), `noise` supplies the seeds' scatter
/// measured elsewhere (the calibration passes the fresh seeds' at the best point).
pub fn match_points(
    runs: &[PointRuns],
    masses: &[f64],
    obs: &[Observation],
    waves: usize,
    noise: Option<Vec<NoiseOf>>,
) -> HistoryMatch {
    let noise = match noise {
        Some(n) if runs.iter().all(|r| r.seeds.len() < 2) => n,
        _ => pooled_noise(runs, masses),
    };
    let points: Vec<Point> = runs.iter().map(|r| assess(r, &noise, obs)).collect();
    conclude(points, noise, waves)
}

/// The plausible region of assessed points: the range of the plausible ones, or of the three
/// least implausible when none is.
fn conclude(points: Vec<Point>, noise: Vec<NoiseOf>, waves: usize) -> HistoryMatch {
    let mut sorted: Vec<&Point> = points.iter().collect();
    sorted.sort_by(|a, b| rank_key(a).partial_cmp(&rank_key(b)).expect("finite"));
    let kept: Vec<&Point> = sorted.iter().copied().filter(|p| p.plausible).collect();
    let none_plausible = kept.is_empty();
    let region: Vec<&Point> = if none_plausible {
        sorted.into_iter().take(3).collect()
    } else {
        kept
    };
    let mut lo = [f64::INFINITY; 4];
    let mut hi = [f64::NEG_INFINITY; 4];
    for p in &region {
        for j in 0..4 {
            lo[j] = lo[j].min(p.params[j]);
            hi[j] = hi[j].max(p.params[j]);
        }
    }
    HistoryMatch {
        cutoff: CUTOFF,
        sigma_exp_deg: SIGMA_EXP_DEG,
        model_fraction: MODEL_FRACTION,
        waves,
        noise,
        points,
        region_lo: lo,
        region_hi: hi,
        none_plausible,
    }
}

/// The incumbent (lowest J) is run again when its standard error is larger than its lead over
/// the runner-up, and it has fewer than four times the replicate seeds.
fn replicate_or_explore(points: &[Point], n_seeds: usize) -> Option<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        points[a]
            .objective
            .total
            .total_cmp(&points[b].objective.total)
    });
    let (&i, &j) = (order.first()?, order.get(1)?);
    let (a, b) = (&points[i], &points[j]);
    (a.objective_se > b.objective.total - a.objective.total && a.seeds.len() < 4 * n_seeds)
        .then_some(i)
}

/// The best point: the lowest J of the seed means.
pub fn best_of(points: &[Point]) -> &Point {
    points
        .iter()
        .min_by(|a, b| a.objective.total.total_cmp(&b.objective.total))
        .expect("non-empty")
}

fn to_evaluation(p: &Point, wall: f64) -> Evaluation {
    Evaluation {
        index: p.index,
        params: p.params,
        outcomes: p.outcomes.clone(),
        objective: p.objective.clone(),
        wall_time_s: wall,
        seeds: p.seeds.len(),
        implausibility: p.implausibility,
    }
}

/// The next wave's `n` new points (unit cube) from the emulators.
#[allow(clippy::too_many_arguments)]
fn propose(
    runs: &[PointRuns],
    points: &[Point],
    noise: &[NoiseOf],
    obs: &[Observation],
    masses: &[f64],
    n_seeds: usize,
    n: usize,
    rng: &mut StdRng,
) -> Vec<Vec<f64>> {
    if n == 0 {
        return Vec::new();
    }
    let k = runs[0].unit.len();
    let measured: Vec<&Point> = points
        .iter()
        .filter(|p| p.implausibility.is_some())
        .collect();
    let mut models = Vec::new();
    for (i, &m) in masses.iter().enumerate() {
        for receding in [true, false] {
            let xs: Vec<Vec<f64>> = measured.iter().map(|p| p.unit.clone()).collect();
            let ys: Vec<f64> = measured
                .iter()
                .map(|p| p.outcomes[i].angles.get(receding).expect("measured").deg)
                .collect();
            if let Some(model) = Model::fit(&xs, &ys) {
                models.push((m, receding, model));
            }
        }
    }
    let mut candidates: Vec<Vec<f64>> = (0..GLOBAL_CANDIDATES)
        .map(|_| (0..k).map(|_| rng.random::<f64>()).collect())
        .collect();
    let mut ranked: Vec<&Point> = points.iter().collect();
    ranked.sort_by(|a, b| rank_key(a).partial_cmp(&rank_key(b)).expect("finite"));
    for c in ranked.iter().take(LOCAL_CENTRES) {
        for _ in 0..LOCAL_CANDIDATES {
            candidates.push(
                c.unit
                    .iter()
                    .map(|x| (x + LOCAL_RADIUS * (2.0 * rng.random::<f64>() - 1.0)).clamp(0.0, 1.0))
                    .collect(),
            );
        }
    }
    // drop a candidate whose nearest evaluated point blew up
    let nearest_failed = |x: &[f64]| {
        points
            .iter()
            .min_by(|a, b| distance(x, &a.unit).total_cmp(&distance(x, &b.unit)))
            .is_some_and(|p| p.outcomes.iter().any(|o| !o.stable))
    };
    let mut scored: Vec<(f64, f64, Vec<f64>)> = candidates
        .into_iter()
        .filter(|x| !nearest_failed(x))
        .map(|x| {
            let (i, d) = if models.len() == 2 * masses.len() {
                emulated(&models, noise, obs, masses, n_seeds as f64, &x)
            } else {
                (0.0, 0.0)
            };
            (i, d, x)
        })
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let plausible = scored.iter().filter(|(i, _, _)| *i < CUTOFF).count();
    scored.truncate(plausible.max(20 * n));
    let taken: Vec<Vec<f64>> = runs.iter().map(|r| r.unit.clone()).collect();
    // half the wave to the candidates not ruled out with the lowest predicted deviation (kept
    // apart), half spread over them
    let exploit = n.div_ceil(2);
    let mut chosen: Vec<Vec<f64>> = Vec::new();
    let mut by_dev: Vec<&(f64, f64, Vec<f64>)> = scored.iter().collect();
    by_dev.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (_, _, x) in by_dev {
        if chosen.len() == exploit {
            break;
        }
        if taken
            .iter()
            .chain(&chosen)
            .all(|t| distance(x, t) >= MIN_SPACING)
        {
            chosen.push(x.clone());
        }
    }
    let pool: Vec<Vec<f64>> = scored.into_iter().map(|(_, _, x)| x).collect();
    let all: Vec<Vec<f64>> = taken.iter().chain(&chosen).cloned().collect();
    chosen.extend(spread(&pool, &all, n - chosen.len()));
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latin_hypercube_has_one_point_per_stratum_on_every_axis() {
        let mut rng = StdRng::seed_from_u64(3);
        let d = latin_hypercube(7, 3, &mut rng);
        assert_eq!(d.len(), 7);
        for axis in 0..3 {
            let mut strata: Vec<usize> = d.iter().map(|x| (x[axis] * 7.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..7).collect::<Vec<_>>());
        }
    }

    #[test]
    fn implausibility_follows_its_formula() {
        // |50 − 40| / √(2² + (0.05·40)² + 1²) = 10 / 3
        assert!((implausibility(50.0, 40.0, 1.0) - 10.0 / 3.0).abs() < 1e-12);
        assert_eq!(implausibility(40.0, 40.0, 9.0), 0.0);
    }

    #[test]
    fn maximin_takes_the_far_corner_then_the_middle() {
        let pool = vec![vec![0.1, 0.1], vec![0.9, 0.9], vec![0.5, 0.5]];
        let got = spread(&pool, &[vec![0.0, 0.0]], 2);
        assert_eq!(got, vec![vec![0.9, 0.9], vec![0.5, 0.5]]);
    }
}
