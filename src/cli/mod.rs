//! Subcommands and their arguments; all printing happens here.

mod bench;
mod regress;
mod stress;
mod validate;
#[cfg(feature = "mpi")]
mod worker;

use clap::{Parser, Subcommand};
use dropcal::calibrate;
use dropcal::config::Config;
use dropcal::experiment;
use dropcal::measure::{self, MeasureOptions, Method};
use dropcal::run::{self, Progress, RunError, RunOptions, StopReason};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code for bad input (also clap's own).
pub const EXIT_INPUT: u8 = 2;
/// Exit code for a simulation that blew up.
const EXIT_UNSTABLE: u8 = 3;

#[derive(Parser)]
#[command(
    name = "dropcal",
    version = concat!(
        env!("CARGO_PKG_VERSION"),
        "+",
        env!("DROPCAL_COMMIT"),
        ", sources ",
        env!("DROPCAL_SOURCE")
    ),
    about = "SPH droplet-on-wall solver calibrated against measured contact angles"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one droplet on the wall and write its results.
    Simulate(SimulateArgs),
    /// Read the receding and advancing contact angles of a particle file.
    Measure(MeasureArgs),
    /// Fit s_ff, s_fw, s_fn and c so the simulated angles and statuses match the experiment.
    Calibrate(CalibrateArgs),
    /// Regenerate the tables and figures of a calibration or simulation from its saved results
    /// (no simulation), or the regression history's figure.
    Report(ReportArgs),
    /// Re-run the reference cases and fail if the agreement with experiment got worse.
    Regress(regress::RegressArgs),
    /// Sweep time step, speed of sound, strengths, mass, viscosity and start perturbation, and
    /// classify every run stable or unstable with its cause.
    Stress(stress::StressArgs),
    /// Check what a parameter set means physically: Laplace σ, Rayleigh frequency, equilibrium
    /// angle, retention force balance, density error.
    Validate(validate::ValidateArgs),
    /// Run time against error: the droplet at several resolutions and time steps.
    Bench(bench::BenchArgs),
}

impl Command {
    /// The command's `--threads`, if it has the option and it was given.
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    fn threads(&self) -> Option<usize> {
        match self {
            Command::Simulate(a) => a.opts.threads,
            Command::Calibrate(a) => a.opts.threads,
            Command::Regress(a) => a.threads,
            Command::Stress(a) => a.opts.threads,
            Command::Validate(a) => a.opts.threads,
            Command::Bench(a) => a.opts.threads,
            Command::Measure(_) | Command::Report(_) => None,
        }
    }
}

#[derive(clap::Args)]
struct ReportArgs {
    /// a calibration's or a simulation's output folder (with its summary.json)
    #[arg(long, required_unless_present_any = ["history", "laplace_seeds", "equilibrium"])]
    from: Option<PathBuf>,
    /// instead: draw the regression history (reports/history.csv) as history.png/svg beside it
    /// (or into --out)
    #[arg(long, conflicts_with = "from")]
    history: Option<PathBuf>,
    /// instead: the Laplace rows over seeds from saved `validate --laplace` folders of one
    /// parameter set at different `scene.seed`s (comma-separated, at least two), refitted from
    /// their drops, as laplace-seeds.md/.csv/.json in --out [default: reports/runs/laplace-seeds]
    #[arg(long, value_name = "DIRS", conflicts_with_all = ["from", "history"])]
    laplace_seeds: Option<String>,
    /// with --laplace-seeds: the drop masses (mg, comma-separated, at least two) each seed's
    /// line goes through, gathered from all the folders [default: the first seed's drops]
    #[arg(long, value_name = "MASSES", requires = "laplace_seeds")]
    laplace_masses: Option<String>,
    /// instead: saved `validate --equilibrium` studies of one base (comma-separated folders,
    /// e.g. other seeds or masses run apart) judged together by this build, their levels in
    /// the folders' order, as equilibrium.md/.csv/.json and config.toml in --out [default:
    /// reports/runs/equilibrium-merged]; the same drops (spacing and mass) in two folders are
    /// refused
    #[arg(long, value_name = "DIRS", conflicts_with_all = ["from", "history", "laplace_seeds"])]
    equilibrium: Option<String>,
    /// where to write [default: FROM/report]
    #[arg(long)]
    out: Option<PathBuf>,
    /// the experiment CSV
    #[arg(long, default_value = "data/experiment.csv")]
    data: PathBuf,
    /// the thesis's results CSV
    #[arg(long, default_value = "data/thesis_results.csv")]
    thesis: PathBuf,
}

/// The options of every command that builds a configuration.
#[derive(clap::Args)]
pub struct ConfigArgs {
    /// configuration file (TOML) over the thesis's defaults for the dimension, e.g.
    /// data/hand-3d.toml or a run's config.toml
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// override one configuration value after the file, e.g. --set sph.alpha_visc=0.2
    /// (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// worker threads (default: all cores); results do not depend on it
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(clap::Args)]
struct CalibrateArgs {
    /// dimension: 2 or 3
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: u8,
    /// masses to fit, in mg, comma-separated (each needs experimental data)
    #[arg(long, default_value = "10,15,20,25,30")]
    masses: String,
    /// masses to leave out of the fit and report separately (comma-separated)
    #[arg(long)]
    holdout: Option<String>,
    /// the search
    #[arg(long, value_enum, default_value_t = calibrate::Method::Kriging)]
    method: calibrate::Method,
    /// maximum number of evaluations (each simulates every fitted mass with every seed; a 3D
    /// evaluation of five masses takes about 100 s here, so the default run ends in < 20 min)
    #[arg(long, default_value_t = 8)]
    budget: usize,
    /// seed of the particle swarm and of the surrogate's candidate points
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// hold a parameter at a value, e.g. --fix c=12 (s_ff, s_fw, s_fn, c)
    #[arg(long = "fix", value_name = "NAME=VALUE")]
    fixes: Vec<String>,
    /// search bounds of a parameter, e.g. --bounds s_fw=0.01:0.05
    #[arg(long = "bounds", value_name = "NAME=LO:HI")]
    bounds: Vec<String>,
    /// the experiment CSV
    #[arg(long, default_value = "data/experiment.csv")]
    data: PathBuf,
    /// output folder [default: reports/runs/calibrate-<dim>d-<masses>]; rerunning into the same
    /// folder resumes from its store of finished simulations
    #[arg(long)]
    out: Option<PathBuf>,
    /// simulate every mass with this many jitter seeds (the configured one and those after it)
    /// and fit their average: N times the cost, a less noisy objective
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// re-simulate the best point with this many seeds never used in the search (from the
    /// configured seed + 1000 on): the reported result, at the fitted and held-out masses
    #[arg(long, default_value_t = 3)]
    fresh_seeds: usize,
    /// at the end, run the quick physical validation of the best parameters (`dropcal validate
    /// --quick`, about a minute in 3D) into OUT/validation; the report includes it
    #[arg(long)]
    validate: bool,
    #[command(flatten)]
    opts: ConfigArgs,
}

#[derive(clap::Args)]
struct MeasureArgs {
    /// particle CSV with a header x,y (2D) or x,y,z (3D); rows of kind `wall` are skipped.
    /// Several files are frames of one droplet, read together (an averaging window)
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// the angle reader
    #[arg(long, value_enum, default_value_t = Method::DropShape)]
    method: Method,
    /// the wall's liquid-side plane x = M (m)
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    wall_x: f64,
    /// the circle reader's 3D side-view slab width, in particle spacings
    #[arg(long, default_value_t = 1.5)]
    slab_width: f64,
    /// bootstrap replicates of the drop-shape reader's uncertainty
    #[arg(long, default_value_t = 0)]
    bootstrap: usize,
    /// 3D drop-shape reader: sections read on each side of the mid-plane at most, 1 Δ apart
    /// (out to a fifth of the contact length)
    #[arg(long, default_value_t = 6)]
    planes: usize,
    /// print one JSON object instead of text
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct SimulateArgs {
    /// dimension: 2 or 3
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: Option<u8>,
    /// droplet mass in mg
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// simulated end time in s (overrides run.t_end)
    #[arg(long)]
    t_end: Option<f64>,
    /// stop after N steps instead of at the end time
    #[arg(long)]
    steps: Option<u64>,
    /// output folder [default: reports/runs/sim-<dim>d-<mass>mg]
    #[arg(long)]
    out: Option<PathBuf>,
    /// write a VTK (.vtu) snapshot every N steps into OUT/vtk
    #[arg(long, default_value_t = 0)]
    vtk_every: u64,
    #[command(flatten)]
    opts: ConfigArgs,
}

pub fn main() -> ExitCode {
    // under `mpirun -np N` every rank but 0 only serves the farm's tasks; rank 0 runs the
    // command and, when `_farm` drops at its end, stops them
    #[cfg(feature = "mpi")]
    let _farm = {
        use dropcal::farm::mpi;
        match mpi::start() {
            Err(e) => return input_error(e),
            Ok(mpi::Start::Worker(w)) => {
                let threads = Cli::try_parse().ok().and_then(|c| c.command.threads());
                return match thread_pool(threads) {
                    Ok(pool) => {
                        pool.install(|| mpi::serve(&w, &worker::dispatch));
                        ExitCode::SUCCESS
                    }
                    Err(e) => input_error(e),
                };
            }
            Ok(other) => other,
        }
    };
    // an error here returns (clap's message and exit code) rather than exiting, so the MPI
    // workers are stopped
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(e.exit_code() as u8);
        }
    };
    match cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Measure(a) => measure(a),
        Command::Calibrate(a) => calibrate(a),
        Command::Regress(a) => regress::regress(a),
        Command::Stress(a) => stress::stress(a),
        Command::Validate(a) => validate::validate(a),
        Command::Bench(a) => bench::bench(a),
        Command::Report(a) => match report(&a) {
            Ok(path) => {
                println!("written: {}", path.display());
                ExitCode::SUCCESS
            }
            Err(e) => input_error(e),
        },
    }
}

fn measure(a: MeasureArgs) -> ExitCode {
    if !(a.slab_width.is_finite() && a.slab_width > 0.0) {
        return input_error(format!(
            "--slab-width must be positive (got {})",
            a.slab_width
        ));
    }
    let job = measure::job::MeasureJob {
        files: a.files,
        options: MeasureOptions {
            method: a.method,
            wall_x: a.wall_x,
            slab_width: a.slab_width,
            bootstrap: a.bootstrap,
            planes: a.planes,
        },
    };
    match measure::job::run(&job) {
        Ok(m) if a.json => println!("{}", m.to_json()),
        Ok(m) => println!("{m}"),
        Err(e) => return input_error(e),
    }
    ExitCode::SUCCESS
}

/// Every table and figure of a calibration or simulation folder, from its saved results alone.
fn report(a: &ReportArgs) -> Result<PathBuf, String> {
    if let Some(h) = &a.history {
        let points = dropcal::regress::read_history(h)?;
        let out = a.out.clone().unwrap_or_else(|| {
            h.parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(std::path::Path::new("."))
                .to_path_buf()
        });
        std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
        dropcal::report::plot::history(
            &out.join("history"),
            &dropcal::report::plot::History {
                title: "Regression history: mean relative deviations".into(),
                points: &points,
            },
        )?;
        return Ok(out.join("history.png"));
    }
    // a comma-separated folder list and `--out` or its default
    let folders = |dirs: &str, default: &str| -> (Vec<PathBuf>, PathBuf) {
        let dirs = dirs.split(',').map(|d| PathBuf::from(d.trim())).collect();
        (
            dirs,
            a.out.clone().unwrap_or_else(|| PathBuf::from(default)),
        )
    };
    if let Some(dirs) = &a.laplace_seeds {
        let (dirs, out) = folders(dirs, "reports/runs/laplace-seeds");
        let masses = match &a.laplace_masses {
            Some(m) => Some(parse_masses(m, "--laplace-masses")?),
            None => None,
        };
        return dropcal::validate::write_laplace_seeds(&out, &dirs, masses.as_deref());
    }
    if let Some(dirs) = &a.equilibrium {
        let (dirs, out) = folders(dirs, "reports/runs/equilibrium-merged");
        return dropcal::validate::write_equilibrium_of_folders(&out, &dirs);
    }
    let from = a
        .from
        .as_ref()
        .expect("clap requires --from, --history, --laplace-seeds or --equilibrium");
    let res = dropcal::report::load_results(from)?;
    let obs = experiment::load(&a.data).map_err(|e| e.to_string())?;
    let thesis = dropcal::report::thesis::load(&a.thesis, res.dim)?;
    let out = a.out.clone().unwrap_or_else(|| from.join("report"));
    dropcal::report::write_report(&out, &res, &obs, &thesis)?;
    Ok(out.join("report.md"))
}

/// A comma-separated list of distinct positive masses.
fn parse_masses(s: &str, what: &str) -> Result<Vec<f64>, String> {
    parse_positive_list(s, what, "masses", " mg")
}

/// A comma-separated list of distinct positive `noun` (in `unit`, for the messages).
fn parse_positive_list(s: &str, what: &str, noun: &str, unit: &str) -> Result<Vec<f64>, String> {
    let mut out: Vec<f64> = Vec::new();
    for part in s.split(',') {
        let v: f64 = part
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{}` is not a number", part.trim()))?;
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{what}: {noun} must be positive (got {v})"));
        }
        if out.contains(&v) {
            return Err(format!("{what}: {v}{unit} is listed twice"));
        }
        out.push(v);
    }
    Ok(out)
}

fn param_index(name: &str) -> Result<usize, String> {
    calibrate::NAMES
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| format!("unknown parameter `{name}`: use s_ff, s_fw, s_fn or c"))
}

fn calibrate(a: CalibrateArgs) -> ExitCode {
    match calibrate_inner(a) {
        Ok(code) => code,
        Err(e) => input_error(e),
    }
}

fn calibrate_inner(a: CalibrateArgs) -> Result<ExitCode, String> {
    let dim = a.dim as usize;
    let masses = parse_masses(&a.masses, "--masses")?;
    let holdout = match &a.holdout {
        Some(h) => parse_masses(h, "--holdout")?,
        None => Vec::new(),
    };
    let method = a.method;
    let pool = thread_pool(a.opts.threads)?;
    let obs = experiment::load(&a.data).map_err(|e| e.to_string())?;
    let base = match a.opts.config.as_deref() {
        Some(file) => Config::resolve(Some(dim), Some(file), &a.opts.sets),
        None => Config::calibration_start(dim, &a.opts.sets),
    }
    .map_err(|e| e.to_string())?;
    let space = parse_space(dim, &a.fixes, &a.bounds)?;
    let out = a.out.clone().unwrap_or_else(|| {
        let ms: Vec<String> = masses.iter().map(|m| m.to_string()).collect();
        PathBuf::from(format!("reports/runs/calibrate-{dim}d-{}", ms.join("_")))
    });
    let job = calibrate::job::CalibrateJob {
        base,
        masses,
        holdout,
        method,
        budget: a.budget,
        seed: a.seed,
        seeds: a.seeds,
        space,
        obs,
        data_name: a.data.display().to_string(),
        out: out.clone(),
        validate: a.validate,
        fresh_seeds: a.fresh_seeds,
    };
    if dropcal::farm::ranks() > 1 {
        eprintln!(
            "simulations farmed over {} MPI ranks; which one each rank runs: {}",
            dropcal::farm::ranks(),
            out.join("farm.txt").display()
        );
    }
    for w in job.start_warnings() {
        eprintln!("warning: {w}");
    }
    let bar = progress_bar_n(a.budget as u64);
    let mut progress = |p: &calibrate::job::Progress| {
        let (e, best) = (p.evaluation, p.best);
        let line = format!(
            "eval {}/{}: s_ff={:.4e} s_fw={:.4e} s_fn={:.4e} c={:.2} → J={:.3} (θR {:.2} %, θA {:.2} %, {} wrong status, {} failed); best J={:.3}; {:.0} s elapsed, ≤{:.0} s to go",
            e.index,
            p.budget,
            e.params[0],
            e.params[1],
            e.params[2],
            e.params[3],
            e.objective.total,
            e.objective.mean_dev_receding_pct,
            e.objective.mean_dev_advancing_pct,
            e.objective.wrong_status,
            e.objective.failed,
            best.objective.total,
            p.elapsed_s,
            p.eta_s
        );
        match &bar {
            Some(b) => {
                b.set_position(e.index as u64);
                b.set_message(format!("best J = {:.3}", best.objective.total));
                b.println(line);
            }
            None => eprintln!("{line}"),
        }
    };
    let summary = pool.install(|| calibrate::job::run(&job, &mut progress))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report_args = ReportArgs {
        from: Some(out.clone()),
        history: None,
        laplace_seeds: None,
        laplace_masses: None,
        equilibrium: None,
        out: None,
        data: a.data.clone(),
        thesis: a.data.with_file_name("thesis_results.csv"),
    };
    match report(&report_args) {
        Ok(md) => eprintln!("report: {}", md.display()),
        Err(e) => eprintln!("warning: no report: {e}"),
    }
    print_calibration(&summary, &job.obs, a.seeds, &out);
    Ok(ExitCode::SUCCESS)
}

/// The search space from the defaults, `--fix NAME=V` and `--bounds NAME=LO:HI`.
fn parse_space(
    dim: usize,
    fixes: &[String],
    bounds: &[String],
) -> Result<calibrate::Space, String> {
    let mut space = calibrate::Space::defaults(dim);
    for f in fixes {
        let (n, v) = f
            .split_once('=')
            .ok_or_else(|| format!("--fix expects NAME=VALUE (got `{f}`)"))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("--fix {f}: `{v}` is not a number"))?;
        space.fixed[param_index(n.trim())?] = Some(v);
    }
    for b in bounds {
        let (n, r) = b
            .split_once('=')
            .ok_or_else(|| format!("--bounds expects NAME=LO:HI (got `{b}`)"))?;
        let (lo, hi) = r
            .split_once(':')
            .ok_or_else(|| format!("--bounds expects NAME=LO:HI (got `{b}`)"))?;
        let k = param_index(n.trim())?;
        space.lo[k] = lo
            .trim()
            .parse()
            .map_err(|_| format!("--bounds {b}: `{lo}` is not a number"))?;
        space.hi[k] = hi
            .trim()
            .parse()
            .map_err(|_| format!("--bounds {b}: `{hi}` is not a number"))?;
    }
    Ok(space)
}

/// The closing lines of a calibration: the result (the best point with fresh seeds), then
/// what the search read there, the plausible region and the simulations' accounting.
fn print_calibration(
    s: &calibrate::job::CalibrationSummary,
    obs: &[experiment::Observation],
    seeds: usize,
    out: &std::path::Path,
) {
    let p = &s.best_params;
    let (Some(f), Some(h)) = (&s.fresh, &s.plausible) else {
        println!("{}: a summary without its fresh-seed result", out.display());
        return;
    };
    println!(
        "best of {} evaluations (reached at {}): s_ff={:.5e} s_fw={:.5e} s_fn={:.5e} c={:.3} m/s",
        s.evaluations, s.evaluations_to_best, p.s_ff, p.s_fw, p.s_fn, p.c
    );
    let line = |o: &calibrate::objective::Objective| {
        format!(
            "J {:.3}: mean deviation θR {:.2} %, θA {:.2} %, {} wrong and {} undecided status, {} failed runs",
            o.total,
            o.mean_dev_receding_pct,
            o.mean_dev_advancing_pct,
            o.wrong_status,
            o.undecided_status,
            o.failed
        )
    };
    println!(
        "  result with {} fresh seeds {:?}: {}",
        f.seeds.len(),
        f.seeds,
        line(&f.objective)
    );
    let pm = |r: Option<dropcal::results::Reading>| match r {
        Some(r) => format!("{:.2} ± {:.2}", r.deg, r.err_deg),
        None => "—".into(),
    };
    for (o, held) in f
        .outcomes
        .iter()
        .map(|o| (o, false))
        .chain(f.holdout_outcomes.iter().map(|o| (o, true)))
    {
        let e = experiment::at(obs, o.mass_mg).expect("checked by the job");
        println!(
            "  {:>5} mg{}: θR {} (exp {:.2}), θA {} (exp {:.2}), {} (exp {})",
            o.mass_mg,
            if held { " held out" } else { "" },
            pm(o.angles.receding),
            e.receding_deg,
            pm(o.angles.advancing),
            e.advancing_deg,
            match (o.stable, o.status) {
                (false, _) => "unstable".into(),
                (true, None) => "no status".into(),
                (true, Some(s)) => s.to_string(),
            },
            e.status
        );
    }
    if let Some(h) = &f.holdout_objective {
        println!(
            "  held out {:?} mg (experiment interpolated between masses): {}",
            s.holdout_masses_mg,
            line(h)
        );
    }
    println!(
        "  the search read at this point (seeds {:?}, biased low by the choice): {}",
        s.jitter_seeds,
        line(&s.best_objective)
    );
    if let Some(sc) = &f.scatter {
        println!(
            "  seed scatter at the best point: θR sd {:.1}°, θA sd {:.1}° ({} fresh seeds); an exact model would still read J ≈ {:.1} with one seed, {:.1} with {}",
            sc.sd_receding_deg,
            sc.sd_advancing_deg,
            sc.seeds.len(),
            sc.floor_one_seed.objective,
            sc.floor_all_seeds.objective,
            sc.seeds.len()
        );
    }
    let kept = h.points.iter().filter(|p| p.plausible).count();
    let region = |k: usize| format!("{:.4e}–{:.4e}", h.region_lo[k], h.region_hi[k]);
    println!(
        "  plausible (implausibility < {} at every mass and angle, statuses right): {kept} of {} points{}; s_ff {}, s_fw {}, s_fn {}, c {:.2}–{:.2} m/s",
        h.cutoff,
        h.points.len(),
        if h.none_plausible {
            " (none: the range is the three least implausible)"
        } else {
            ""
        },
        region(0),
        region(1),
        region(2),
        h.region_lo[3],
        h.region_hi[3]
    );
    let ran = s.simulations_run;
    let requested = s.evaluations * s.fitted_masses_mg.len() * seeds
        + (s.fitted_masses_mg.len() + s.holdout_masses_mg.len()) * f.seeds.len();
    println!(
        "{ran} simulations run, {} taken from the store ({} were stored before); {:.0} s; results in {}",
        requested.saturating_sub(ran),
        s.simulations_in_store_before,
        s.wall_time_s + s.holdout_wall_time_s,
        out.display()
    );
}

fn progress_bar_n(n: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(n);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} evaluations {elapsed_precise} eta {eta} {msg}",
        )
        .expect("valid template"),
    );
    Some(b)
}

/// The worker pool of `--threads N` (all cores when not given); 0 threads is bad input.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    if threads == Some(0) {
        return Err("--threads must be at least 1".into());
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| format!("thread pool: {e}"))
}

pub fn input_error(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_INPUT)
}

fn simulate(a: SimulateArgs) -> ExitCode {
    let mut sets = a.opts.sets.clone();
    if let Some(m) = a.mass {
        sets.push(format!("scene.mass_mg={m:?}"));
    }
    if let Some(t) = a.t_end {
        sets.push(format!("run.t_end={t:?}"));
    }
    let cfg = match Config::resolve(a.dim.map(usize::from), a.opts.config.as_deref(), &sets) {
        Ok(c) => c,
        Err(e) => return input_error(e),
    };
    if a.mass.is_none() && a.opts.config.is_none() {
        return input_error("the droplet mass is not given: use --mass MG");
    }
    if a.steps == Some(0) {
        return input_error("--steps must be at least 1");
    }
    let pool = match thread_pool(a.opts.threads) {
        Ok(p) => p,
        Err(e) => return input_error(e),
    };
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "reports/runs/sim-{}d-{}mg",
            cfg.scene.dim, cfg.scene.mass_mg
        ))
    });
    let opts = RunOptions {
        max_steps: a.steps,
        vtk_every: a.vtk_every,
        vtk_dir: (a.vtk_every > 0).then(|| out.join("vtk")),
    };
    let bar = progress_bar();
    let mut observer = |p: &Progress| {
        if let Some(b) = &bar {
            let frac = match p.max_steps {
                Some(n) => p.steps as f64 / n as f64,
                None => p.t / p.t_end,
            };
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!("t = {:.4} s, step {}", p.t, p.steps));
        }
    };
    let result = pool.install(|| match cfg.scene.dim {
        2 => run::simulate::<2>(&cfg, &opts, &mut observer).and_then(|r| finish(&out, &r)),
        _ => run::simulate::<3>(&cfg, &opts, &mut observer).and_then(|r| finish(&out, &r)),
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    match result {
        Ok((stable, line)) => {
            println!("{line}");
            if stable {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(EXIT_UNSTABLE)
            }
        }
        Err(RunError::Config(e)) => input_error(e),
        Err(RunError::UnstableStart(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_UNSTABLE)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Write the results and describe them in one line.
fn finish<const D: usize>(
    out: &std::path::Path,
    r: &run::RunResult<D>,
) -> Result<(bool, String), RunError> {
    run::write_outputs(out, r)?;
    let s = &r.summary;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    let mut line = format!(
        "{}D {} mg: {} fluid + {} wall particles, {} steps to t = {:.4} s in {:.2} s ({:.0} steps/s)",
        s.dim, s.mass_mg, s.n_fluid, s.n_wall, s.steps, s.t_end_s, s.wall_time_s, s.steps_per_s
    );
    if let Some(sl) = s.slide_mm {
        line += &format!(
            ", slid {sl:.3} mm, moving down at {:.2} mm/s",
            s.final_speed_down_mm_s
        );
    }
    if s.stop_reason == StopReason::WallEnd {
        line += ", reached the lower end of the wall";
    }
    if let Some(i) = &s.instability {
        eprintln!("error: {i}");
    }
    line += &format!("\nresults in {}", out.display());
    Ok((s.stable, line))
}

fn progress_bar() -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(1000);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% {elapsed_precise} eta {eta} {msg}",
        )
        .expect("valid template"),
    );
    Some(b)
}
