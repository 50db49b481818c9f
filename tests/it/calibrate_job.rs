//! The calibration as a library job: typed job in, files and a typed summary out.

use crate::cli::tmp;
use dropcal::calibrate::job::{self, CalibrateJob, CalibrationSummary};
use dropcal::calibrate::{Method, Space};
use dropcal::config::Config;

fn tiny_job(name: &str) -> CalibrateJob {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("data").join("experiment.csv");
    let base = Config::resolve(Some(2), None, &["run.t_end=0.003".into()]).unwrap();
    CalibrateJob {
        base,
        masses: vec![10.0, 30.0],
        holdout: vec![30.0],
        method: Method::NelderMead,
        budget: 2,
        seed: 1,
        seeds: 1,
        space: Space::defaults(2),
        obs: dropcal::experiment::load(&data).unwrap(),
        data_name: data.display().to_string(),
        out: tmp(name),
        validate: false,
        fresh_seeds: 2,
    }
}

#[test]
fn the_job_writes_its_summary_and_resumes_from_its_store() {
    let job = tiny_job("job-resume");
    let _ = std::fs::remove_dir_all(&job.out);
    let mut seen = Vec::new();
    let s = job::run(&job, &mut |p| seen.push(p.evaluation.index)).unwrap();
    assert_eq!(seen, vec![1, 2]);
    assert_eq!((s.evaluations, s.fitted_masses_mg.clone()), (2, vec![10.0]));
    assert_eq!(s.holdout_outcomes.len(), 1);
    assert_eq!(
        s.simulations_run, 6,
        "two evaluations of 10 mg, then 10 mg and the held-out 30 mg with two fresh seeds"
    );
    // the result is the best point re-simulated with seeds the search never used
    let base_seed = job.base.scene.seed;
    let fresh = s
        .fresh
        .as_ref()
        .expect("a calibration writes its fresh result");
    assert_eq!(fresh.seeds, vec![base_seed + 1000, base_seed + 1001]);
    assert!(fresh.seeds.iter().all(|f| !s.jitter_seeds.contains(f)));
    assert_eq!(fresh.outcomes.len(), 1);
    assert_eq!(fresh.holdout_outcomes, s.holdout_outcomes);
    assert_eq!(
        s.plausible
            .as_ref()
            .expect("and its plausible region")
            .points
            .len(),
        2,
        "both evaluated points are assessed"
    );
    // the summary on disk is the returned one, read by the same type
    let back = CalibrationSummary::read(&job.out.join("summary.json")).unwrap();
    assert_eq!(back.to_json(), s.to_json());
    for f in [
        "best.toml",
        "evaluations.csv",
        "best/m10.json",
        "best/m30.json",
    ] {
        assert!(job.out.join(f).exists(), "{f}");
    }
    // run again: everything from the store, the same answer
    let again = job::run(&job, &mut |_| {}).unwrap();
    assert_eq!(again.simulations_run, 0);
    assert_eq!(again.best_objective, s.best_objective);
    assert_eq!(again.best_outcomes.len(), s.best_outcomes.len());
}

#[test]
fn the_job_rejects_what_it_cannot_fit_before_simulating() {
    let mut job = tiny_job("job-bad");
    job.masses = vec![12.0];
    let e = job::run(&job, &mut |_| {}).unwrap_err();
    assert!(e.contains("12 mg has no experimental data"), "{e}");
    let mut job = tiny_job("job-bad");
    job.holdout = job.masses.clone();
    assert!(job.fitted().unwrap_err().contains("nothing left to fit"));
    let mut job = tiny_job("job-bad");
    job.holdout = vec![9.0];
    assert!(
        job.fitted()
            .unwrap_err()
            .contains("outside the masses with data")
    );
    job.holdout = vec![12.5];
    assert_eq!(
        job.fitted().unwrap(),
        vec![10.0, 30.0],
        "12.5 mg interpolates"
    );
    job.fresh_seeds = 0;
    assert!(job.fitted().unwrap_err().contains("--fresh-seeds"));
    let mut job = tiny_job("job-bad");
    job.budget = 0;
    assert!(job.fitted().unwrap_err().contains("--budget"));
    assert!(!job.out.join("summary.json").exists());
    // a set particle count would make the fitted 10 mg and the held-out 30 mg one drop
    let mut job = tiny_job("job-bad");
    job.base.scene.n_particles = 500;
    let e = job::run(&job, &mut |_| {}).unwrap_err();
    assert!(
        e.contains("scene.n_particles = 500") && e.contains("(10, 30 mg)"),
        "{e}"
    );
    assert!(!job.out.exists(), "{e}: wrote {}", job.out.display());
    // one mass run: the set count is that drop's own
    job.holdout.clear();
    job.masses = vec![10.0];
    assert_eq!(job.fitted().unwrap(), vec![10.0]);
}

#[test]
fn a_start_outside_the_search_bounds_is_said_with_its_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // the 3D defaults (the thesis's table 4.5) have c = 8 m/s below the 3D bounds of c
    let mut job = tiny_job("job-bounds");
    job.base = Config::resolve(Some(3), None, &[]).unwrap();
    job.space = Space::defaults(3);
    assert_eq!(
        job.start_warnings(),
        vec![
            "the base's fluid.c = 8 lies outside the search bounds of c, [10, 20]: the search starts at 10 (give --bounds c=LO:HI around it, or --fix c=V)"
        ]
    );
    // the other shipped bases start inside the default bounds of their dimension
    for (dim, file) in [
        (2, None),
        (2, Some("data/thesis-2d.toml")),
        (3, Some("docs/physics/Q2-sum-lam6-anneal.toml")),
    ] {
        job.base = Config::resolve(Some(dim), file.map(|f| root.join(f)).as_deref(), &[]).unwrap();
        job.space = Space::defaults(dim);
        assert_eq!(
            job.start_warnings(),
            Vec::<String>::new(),
            "{dim}D {file:?}"
        );
    }
    // a base for a wider support has strengths far below the 2D defaults
    job.base = Config::resolve(Some(2), None, &["surface.s_ff=0.0295".into()]).unwrap();
    job.space = Space::defaults(2);
    let w = job.start_warnings();
    assert!(
        w.len() == 1
            && w[0].starts_with("the base's surface.s_ff = 0.0295 lies outside the search bounds of s_ff, [0.1, 1]: the search starts at 0.1"),
        "{w:?}"
    );
    // bounds around it, or the parameter fixed, silence it
    job.space.lo[0] = 0.01;
    assert!(job.start_warnings().is_empty());
    job.space.lo[0] = 0.1;
    job.space.fixed[0] = Some(0.0295);
    assert!(job.start_warnings().is_empty());
    // empty bounds are the job's error to give, not a panic here
    job.space.fixed[0] = None;
    (job.space.lo[0], job.space.hi[0]) = (0.5, 0.1);
    assert!(job.start_warnings().is_empty());
    assert!(
        job.fitted()
            .unwrap_err()
            .contains("bounds of s_ff are empty")
    );
}
