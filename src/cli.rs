//! Subcommands and their arguments; all printing happens here.

use clap::{Parser, Subcommand};
use dropcal::angles::{self, MeasureOptions};
use dropcal::config::Config;
use dropcal::run::{self, Progress, RunError, RunOptions, StopReason};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code for bad input (also clap's own).
const EXIT_INPUT: u8 = 2;
/// Exit code for a simulation that blew up.
const EXIT_UNSTABLE: u8 = 3;

#[derive(Parser)]
#[command(
    name = "dropcal",
    version,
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
}

#[derive(clap::Args)]
struct MeasureArgs {
    /// particle CSV with a header x,y (2D) or x,y,z (3D); rows of kind `wall` are skipped
    file: PathBuf,
    /// the wall's liquid-side plane x = M (m)
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    wall_x: f64,
    /// 3D side-view slab width, in particle spacings
    #[arg(long, default_value_t = 1.5)]
    slab_width: f64,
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
    /// TOML configuration (a written config.toml works)
    #[arg(long)]
    config: Option<PathBuf>,
    /// override one configuration value, e.g. --set sph.alpha_visc=0.2 (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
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
    /// worker threads (default: all cores); results do not depend on it
    #[arg(long)]
    threads: Option<usize>,
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Measure(a) => measure(a),
    }
}

fn measure(a: MeasureArgs) -> ExitCode {
    if !(a.slab_width.is_finite() && a.slab_width > 0.0) {
        return input_error(format!(
            "--slab-width must be positive (got {})",
            a.slab_width
        ));
    }
    let (dim, pts) = match dropcal::output::read_fluid_positions(&a.file) {
        Ok(r) => r,
        Err(e) => return input_error(e),
    };
    let opts = MeasureOptions {
        wall_x: a.wall_x,
        slab_width: a.slab_width,
        ..Default::default()
    };
    let res = if dim == 2 {
        let p: Vec<[f64; 2]> = pts.iter().map(|v| [v[0], v[1]]).collect();
        angles::measure::<2>(&p, &opts)
    } else {
        let p: Vec<[f64; 3]> = pts.iter().map(|v| [v[0], v[1], v[2]]).collect();
        angles::measure::<3>(&p, &opts)
    };
    let r = match res {
        Ok(r) => r,
        Err(e) => return input_error(format!("{}: {e}", a.file.display())),
    };
    if a.json {
        let j = serde_json::json!({
            "dim": dim,
            "n_particles": pts.len(),
            "receding_deg": r.receding.deg,
            "receding_err_deg": r.receding.err_deg,
            "advancing_deg": r.advancing.deg,
            "advancing_err_deg": r.advancing.err_deg,
            "receding_contact_m": r.receding.contact_m,
            "advancing_contact_m": r.advancing.contact_m,
            "contact_length_m": r.contact_length_m,
            "spacing_m": r.spacing_m,
            "n_profile": r.n_profile,
        });
        println!("{j}");
    } else {
        let up = if dim == 2 { "y" } else { "z" };
        println!(
            "receding  θR = {:6.2}° ± {:.2}°  at {up} = {:.4} mm",
            r.receding.deg,
            r.receding.err_deg,
            r.receding.contact_m[1] * 1e3
        );
        println!(
            "advancing θA = {:6.2}° ± {:.2}°  at {up} = {:.4} mm",
            r.advancing.deg,
            r.advancing.err_deg,
            r.advancing.contact_m[1] * 1e3
        );
        println!(
            "contact length {:.4} mm = {:.1} particle spacings (Δ = {:.4} mm); {} particles in the side view",
            r.contact_length_m * 1e3,
            r.contact_length_m / r.spacing_m,
            r.spacing_m * 1e3,
            r.n_profile
        );
    }
    ExitCode::SUCCESS
}

fn input_error(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_INPUT)
}

fn simulate(a: SimulateArgs) -> ExitCode {
    let mut sets = a.sets.clone();
    if let Some(m) = a.mass {
        sets.push(format!("scene.mass_mg={m:?}"));
    }
    if let Some(t) = a.t_end {
        sets.push(format!("run.t_end={t:?}"));
    }
    let cfg = match Config::resolve(a.dim.map(usize::from), a.config.as_deref(), &sets) {
        Ok(c) => c,
        Err(e) => return input_error(e),
    };
    if a.mass.is_none() && a.config.is_none() {
        return input_error("the droplet mass is not given: use --mass MG");
    }
    if a.steps == Some(0) {
        return input_error("--steps must be at least 1");
    }
    if a.threads == Some(0) {
        return input_error("--threads must be at least 1");
    }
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
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
    {
        Ok(p) => p,
        Err(e) => return input_error(format!("thread pool: {e}")),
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
