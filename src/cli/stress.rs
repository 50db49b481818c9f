//! `dropcal stress`: the stability sweeps and their map.

use super::ConfigArgs;
use super::input_error;
use dropcal::stress;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct StressArgs {
    /// dimension: 2 or 3
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: u8,
    /// droplet mass in mg of every sweep but the mass sweep
    #[arg(long, default_value_t = 10.0)]
    mass: f64,
    /// a small subset with short runs (about half a minute in 2D)
    #[arg(long)]
    quick: bool,
    /// simulated time of each run in s [default: 0.005 quick, 0.02 otherwise; the long sweep 1 s]
    #[arg(long)]
    t_end: Option<f64>,
    /// output folder [default: reports/runs/stress-<dim>d]; each finished run is kept in its
    /// `answers/`, so the same command resumes an interrupted map
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: ConfigArgs,
}

pub fn stress(a: StressArgs) -> ExitCode {
    let dim = a.dim as usize;
    if !(a.mass.is_finite() && a.mass > 0.0) {
        return input_error(format!(
            "--mass {}: must be a positive number of mg",
            a.mass
        ));
    }
    let pool = match super::thread_pool(a.opts.threads) {
        Ok(p) => p,
        Err(e) => return input_error(e),
    };
    let t_end = a.t_end.unwrap_or(if a.quick { 0.005 } else { 0.02 });
    let mut base = vec![
        format!("scene.mass_mg={:?}", a.mass),
        format!("run.t_end={t_end:?}"),
    ];
    base.extend(a.opts.sets.iter().cloned());
    // the base itself must be valid; a sweep point that is not is reported, not fatal
    let cfg = match dropcal::config::Config::resolve(Some(dim), a.opts.config.as_deref(), &base) {
        Ok(c) => c,
        Err(e) => return input_error(e),
    };
    let runs = stress::plan(dim, a.quick);
    if let Err(e) = stress::one_count_per_mass(&cfg, &runs) {
        return input_error(e);
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("reports/runs/stress-{dim}d")));
    eprintln!(
        "{} runs of {t_end} s (long sweep: its own length) …",
        runs.len()
    );
    let answers = match dropcal::farm::Answers::of_output(&out) {
        Ok(a) => a,
        Err(e) => return input_error(e),
    };
    let started = std::time::Instant::now();
    let rows = match pool
        .install(|| stress::run_all(&base, a.opts.config.as_deref(), dim, &runs, Some(&answers)))
    {
        Ok(r) => r,
        Err(e) => return input_error(e),
    };
    let title = format!(
        "Stability, {dim}D {} mg{}",
        a.mass,
        if a.quick { " (quick)" } else { "" }
    );
    if let Err(e) = stress::write(&out, &rows, &title) {
        return input_error(e);
    }
    println!("{}", stress::markdown(&rows));
    let unstable = rows.iter().filter(|r| !r.stable).count();
    println!(
        "{} runs, {unstable} unstable, in {:.0} s; results in {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    ExitCode::SUCCESS
}
