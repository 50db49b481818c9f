//! `dropcal bench`: run time against error over resolutions and time steps.

use super::ConfigArgs;
use super::input_error;
use dropcal::bench;
use dropcal::config::Config;
use dropcal::experiment;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// dimension: 2 or 3
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: Option<u8>,
    /// droplet mass in mg
    #[arg(long, default_value_t = 10.0)]
    mass: f64,
    /// three spacings instead of five
    #[arg(long)]
    quick: bool,
    /// the convergence study instead: Δx, Δx/1.5 and Δx/2 (mass, σ_eff and the cohesive
    /// compression kept: c ∝ Δx^−½) × `--seeds`
    /// start-jitter seeds, each resolution's seed mean ± sd, its cost, and the verdict
    #[arg(long)]
    convergence: bool,
    /// jitter seeds per resolution of the convergence study
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(2..=20))]
    seeds: u64,
    /// the experiment CSV
    #[arg(long, default_value = "data/experiment.csv")]
    data: PathBuf,
    /// output folder [default: reports/runs/bench-<dim>d-<mass>mg]; each finished run is kept in
    /// its `answers/`, so the same command resumes an interrupted study
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: ConfigArgs,
}

pub fn bench(a: BenchArgs) -> ExitCode {
    let mut sets = a.opts.sets.clone();
    if !(a.mass.is_finite() && a.mass > 0.0) {
        return input_error(format!(
            "--mass {}: must be a positive number of mg",
            a.mass
        ));
    }
    sets.push(format!("scene.mass_mg={:?}", a.mass));
    let cfg = match Config::resolve(a.dim.map(usize::from), a.opts.config.as_deref(), &sets) {
        Ok(c) => c,
        Err(e) => return input_error(e),
    };
    let pool = match super::thread_pool(a.opts.threads) {
        Ok(p) => p,
        Err(e) => return input_error(e),
    };
    let obs = match experiment::load(&a.data) {
        Ok(o) => o,
        Err(e) => return input_error(e),
    };
    let dim = cfg.scene.dim;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("reports/runs/bench-{dim}d-{}mg", a.mass)));
    let points = if a.convergence {
        bench::convergence_plan(a.seeds)
    } else {
        bench::plan(a.quick, &cfg)
    };
    let answers = match dropcal::farm::Answers::of_output(&out) {
        Ok(a) => a,
        Err(e) => return input_error(e),
    };
    eprintln!("{} runs, one after the other …", points.len());
    let rows = pool.install(|| bench::run_all(&cfg, &points, &obs, Some(&answers)));
    let title = format!(
        "Run time against error, {dim}D {} mg ({} threads)",
        a.mass,
        pool.current_num_threads()
    );
    if let Err(e) = bench::write(&out, &rows, &title, cfg.run.t_end) {
        return input_error(e);
    }
    println!("{}", bench::markdown(&rows));
    if a.convergence {
        let conv = bench::convergence_rows(&rows, cfg.run.t_end);
        println!("{}", bench::convergence_markdown(&conv));
    }
    println!("results in {}", out.display());
    ExitCode::SUCCESS
}
