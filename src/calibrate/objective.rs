//! The calibration objective: how far simulated droplets are from the experiment.
//!
//! For each mass with data, the thesis's relative deviations |θ_num − θ_exp| / θ_exp of the
//! receding and the advancing angle (in %). The objective is
//!
//! J = ½(mean dev θR + mean dev θA) + 25·(wrong + ½·undecided statuses)/n
//!     + 100·(unstable or unmeasured runs)/n
//!
//! so a wrong retent/moving status costs as much as a 25 % angle error, an undecided one (the
//! speed's 95 % interval contains the threshold) half of that, and a run that blew up
//! (or whose angles could not be read) 100 %: a penalty, not a crash, which keeps the optimiser
//! away from the unstable region without ending the calibration.

use crate::experiment::Observation;
use crate::results::status::Status;

/// Penalty (in objective points) of a wrong status, per mass.
pub const STATUS_PENALTY: f64 = 25.0;
/// Penalty of an unstable or unmeasurable run, per mass.
pub const UNSTABLE_PENALTY: f64 = 100.0;

pub use crate::results::SimOutcome;
pub use crate::results::calibration::Objective;

/// Relative deviation |num − exp| / exp in percent (the thesis's definition).
pub fn deviation_pct(num: f64, exp: f64) -> f64 {
    100.0 * (num - exp).abs() / exp
}

/// J for the outcomes of one parameter set against the observations of the same masses.
pub fn evaluate(outcomes: &[SimOutcome], obs: &[Observation]) -> Objective {
    let mut dr = Vec::new();
    let mut da = Vec::new();
    let (mut wrong, mut undecided, mut failed) = (0, 0, 0);
    for o in outcomes {
        let Some(e) = obs.iter().find(|e| e.mass_mg == o.mass_mg) else {
            continue;
        };
        match (o.stable, o.angles.receding_deg(), o.angles.advancing_deg()) {
            (true, Some(r), Some(a)) => {
                dr.push(deviation_pct(r, e.receding_deg));
                da.push(deviation_pct(a, e.advancing_deg));
            }
            _ => failed += 1,
        }
        if o.stable && e.status != Status::Undecided {
            match o.status {
                Some(Status::Undecided) => undecided += 1,
                s if s != Some(e.status) => wrong += 1,
                _ => {}
            }
        }
    }
    let n = outcomes.len().max(1) as f64;
    let mean = |v: &[f64]| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let (mr, ma) = (mean(&dr), mean(&da));
    let total = 0.5 * (mr + ma)
        + STATUS_PENALTY * (wrong as f64 + 0.5 * undecided as f64) / n
        + UNSTABLE_PENALTY * failed as f64 / n;
    Objective {
        mean_dev_receding_pct: mr,
        mean_dev_advancing_pct: ma,
        wrong_status: wrong,
        undecided_status: undecided,
        failed,
        total,
    }
}

/// The objective's noise floor: the mean relative deviations (θR, θA, in %) that a model whose
/// mean angles equal the experiment exactly would still read, when each angle scatters from run
/// to run as N(0, σ²) and `seeds` runs are averaged. With X ~ N(0, σ²/N), E|X| = σ·√(2/π)/√N,
/// so the floor is that over θ_exp, averaged over the masses.
pub fn noise_floor(
    obs: &[Observation],
    sigma_r_deg: f64,
    sigma_a_deg: f64,
    seeds: usize,
) -> (f64, f64) {
    let k = (2.0 / std::f64::consts::PI).sqrt() / (seeds.max(1) as f64).sqrt();
    let n = obs.len().max(1) as f64;
    let r = obs
        .iter()
        .map(|o| 100.0 * k * sigma_r_deg / o.receding_deg)
        .sum::<f64>()
        / n;
    let a = obs
        .iter()
        .map(|o| 100.0 * k * sigma_a_deg / o.advancing_deg)
        .sum::<f64>()
        / n;
    (r, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::status::Status;
    use crate::results::{Reading, Readings};

    fn outcome(m: f64, r: f64, a: f64, s: Status) -> SimOutcome {
        SimOutcome {
            mass_mg: m,
            stable: true,
            angles: Readings::new(Some(Reading::new(r, 1.0)), Some(Reading::new(a, 1.0))),
            status: Some(s),
            instability: None,
            wall_time_s: 1.0,
        }
    }

    /// 10 mg retained with θR `r10` and 30 mg moving with θR 40°, both θA 80°.
    fn two_masses(r10: f64) -> Vec<Observation> {
        let o = |mass_mg, receding_deg, status| Observation {
            mass_mg,
            receding_deg,
            advancing_deg: 80.0,
            status,
        };
        vec![o(10.0, r10, Status::Retent), o(30.0, 40.0, Status::Moving)]
    }

    #[test]
    fn deviations_follow_the_thesis_definition() {
        // thesis table 4.3, 10 mg: 68°38′ against 68°12′ is 0.63 %
        let d = deviation_pct(68.0 + 12.0 / 60.0, 68.0 + 38.0 / 60.0);
        assert!((d - 0.63).abs() < 0.005, "{d}");
        let obs = two_masses(50.0);
        let j = evaluate(
            &[
                outcome(10.0, 55.0, 80.0, Status::Retent),
                outcome(30.0, 40.0, 88.0, Status::Moving),
            ],
            &obs,
        );
        assert!((j.mean_dev_receding_pct - 5.0).abs() < 1e-12);
        assert!((j.mean_dev_advancing_pct - 5.0).abs() < 1e-12);
        assert!((j.total - 5.0).abs() < 1e-12);
        // a wrong status and a failed run are penalised, not fatal
        let mut bad = outcome(30.0, 40.0, 80.0, Status::Retent);
        let j = evaluate(
            &[outcome(10.0, 50.0, 80.0, Status::Retent), bad.clone()],
            &obs,
        );
        assert_eq!(j.wrong_status, 1);
        assert!((j.total - STATUS_PENALTY / 2.0).abs() < 1e-12);
        bad.stable = false;
        bad.angles.receding = None;
        let j = evaluate(&[outcome(10.0, 50.0, 80.0, Status::Retent), bad], &obs);
        assert_eq!(j.failed, 1);
        assert!((j.total - UNSTABLE_PENALTY / 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_noise_floor_is_the_mean_deviation_of_a_perfect_but_scattered_model() {
        use rand::SeedableRng;
        let obs = two_masses(60.0);
        let (sr, sa, seeds) = (8.0, 5.0, 3);
        let (fr, fa) = noise_floor(&obs, sr, sa, seeds);
        // by hand: √(2/π)/√3 = 0.46066; θR (8/60 + 8/40)/2, θA 5/80
        let k = (2.0 / std::f64::consts::PI).sqrt() / 3f64.sqrt();
        assert!((fr - 100.0 * k * (8.0 / 60.0 + 8.0 / 40.0) / 2.0).abs() < 1e-12);
        assert!((fa - 100.0 * k * 5.0 / 80.0).abs() < 1e-12);
        // and by sampling: the objective of seed-averaged exact angles plus normal scatter
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut normal = || crate::stats::standard_normal(&mut rng);
        let draws = 20_000;
        let (mut mr, mut ma) = (0.0, 0.0);
        for _ in 0..draws {
            let mut avg = |s: f64| (0..seeds).map(|_| s * normal()).sum::<f64>() / seeds as f64;
            let outs: Vec<SimOutcome> = obs
                .iter()
                .map(|o| {
                    outcome(
                        o.mass_mg,
                        o.receding_deg + avg(sr),
                        o.advancing_deg + avg(sa),
                        o.status,
                    )
                })
                .collect();
            let j = evaluate(&outs, &obs);
            mr += j.mean_dev_receding_pct / draws as f64;
            ma += j.mean_dev_advancing_pct / draws as f64;
        }
        assert!((mr / fr - 1.0).abs() < 0.02, "{mr} vs {fr}");
        assert!((ma / fa - 1.0).abs() < 0.02, "{ma} vs {fa}");
    }
}
