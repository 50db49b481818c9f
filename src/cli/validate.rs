//! `dropcal validate`: the physical checks of a parameter set.

use super::ConfigArgs;
use super::input_error;
use dropcal::config::Config;
use dropcal::farm::Answers;
use dropcal::output::write_files;
use dropcal::validate;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ValidateArgs {
    /// dimension: 2 or 3
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: Option<u8>,
    /// fewer and shorter runs (seconds to a minute; rougher numbers)
    #[arg(long)]
    quick: bool,
    /// output folder [default: reports/runs/validate-<dim>d, with --rayleigh reports/runs/rayleigh-<dim>d,
    /// with --laplace reports/runs/laplace-<dim>d, with --equilibrium reports/runs/equilibrium-<dim>d];
    /// each finished run is kept in its `answers/`, so the same command resumes an interrupted job
    #[arg(long)]
    out: Option<PathBuf>,
    /// keep and read the finished runs' answers in this folder instead of the output folder's
    /// `answers/`: validations of variants of one parameter set can share one, and a run
    /// that reads none of the keys they differ in (the free drops and the Rayleigh and block
    /// runs read no wall key, the uniform-wall equilibrium runs no wet-rule key) runs once
    #[arg(long, value_name = "DIR")]
    answers: Option<PathBuf>,
    /// only the Rayleigh oscillation, of free drops of these masses (mg, comma-separated), each
    /// relaxed as in the full plan: how frequency and damping change with the drop's size
    #[arg(long, value_name = "MASSES", conflicts_with = "quick")]
    rayleigh: Option<String>,
    /// only the Laplace rows: the plan's free drops (centre pressures against 1/R, the energy
    /// route's σ) and their table; the same runs as the full validation's, kept in the same
    /// `answers/`
    #[arg(long, conflicts_with = "rayleigh")]
    laplace: bool,
    /// how long the free drops of the Laplace rows run after their agitated start (s) [default:
    /// the plan's 0.03, with --quick 0.01]; a longer run samples their centre pressures longer
    /// at the same spacing, which shrinks the fit's errors only while the samples' batches
    /// stay independent (2D: up to about 0.15 s; docs/physics.md, finding 28)
    #[arg(long, value_name = "S", conflicts_with = "rayleigh")]
    laplace_t: Option<f64>,
    /// the free drops' masses (mg, comma-separated, at least two) as run, instead of the plan's
    /// 5, 10, 20, 40 mg scaled to the support and doubled until the smallest drop's radius is 3
    /// supports (2D at h = 3Δx: 11.25 to 90 mg; 3D at h = 3Δx: 33.75 to 270 mg): larger drops
    /// show whether the centre pressure's offset stays as R grows
    #[arg(long, value_name = "MASSES", conflicts_with = "rayleigh")]
    laplace_masses: Option<String>,
    /// run the free drops of the Laplace rows (with --equilibrium: the equilibrium drops) at
    /// this many jitter seeds (the configured `scene.seed` and those after it) and judge every
    /// Laplace route over them as well: the seeds' mean, its error their spread (one run's
    /// drops scatter about their line beyond their sampling errors; docs/physics.md, finding 31)
    #[arg(long, default_value_t = 1, conflicts_with = "rayleigh",
          value_parser = clap::value_parser!(u64).range(1..=100))]
    seeds: u64,
    /// only the equilibrium angles: the plan's drops on a uniformly wetted wall without gravity
    /// (10, 20, 30 mg at ratios 0.3, 0.5, 0.7), at each of `--spacings` and `--seeds`, with
    /// their large-drop limits and, over two or more spacings, whether the two finest agree
    /// within 2° with seed sds of at most 3°
    #[arg(long, conflicts_with_all = ["rayleigh", "laplace", "quick"])]
    equilibrium: bool,
    /// with --equilibrium: the drops' masses (mg, comma-separated) instead of 10, 20, 30
    #[arg(long, value_name = "MASSES", requires = "equilibrium")]
    equilibrium_masses: Option<String>,
    /// with --equilibrium: the effective strength ratios (s_fw M_fw)/(s_ff M_ff)
    /// (comma-separated, each at most 1; Young's cos θ = 2·ratio − 1) instead of 0.3, 0.5, 0.7
    #[arg(long, value_name = "RATIOS", requires = "equilibrium")]
    equilibrium_ratios: Option<String>,
    /// with --equilibrium: how long each drop runs (s) [default: the plan's 0.08]; its angle is
    /// the mean over the last quarter
    #[arg(long, value_name = "S", requires = "equilibrium")]
    equilibrium_t: Option<f64>,
    /// with --equilibrium: the lattice spacings as factors of the configuration's Δx
    /// (comma-separated, e.g. 1,0.6667,0.5), each with h/Δx, the drops' masses and the
    /// mean-field σ kept, c ∝ Δx^−½ and Δt at the same fraction of the sound CFL limit
    #[arg(
        long,
        value_name = "FACTORS",
        requires = "equilibrium",
        default_value = "1"
    )]
    spacings: String,
    /// with --rayleigh: kick strengths relative to the standard one (comma-separated): a linear
    /// mode's frequency does not depend on them
    #[arg(long, value_name = "KICKS", requires = "rayleigh", default_value = "1")]
    kicks: String,
    /// with --rayleigh: how long each drop is followed, in periods of its mean-field frequency
    #[arg(long, requires = "rayleigh", default_value_t = 8.0)]
    periods: f64,
    /// with --rayleigh: how long each drop relaxes before the kick (s), never less than the
    /// agitated start's `sph.nu_start_until_s` [default: the full plan's 0.02]: the kick needs
    /// a drop whose particle-scale motion has died (the sweep's energy columns show it)
    #[arg(long, value_name = "S", requires = "rayleigh")]
    relax: Option<f64>,
    #[command(flatten)]
    pub opts: ConfigArgs,
}

pub fn validate(a: ValidateArgs) -> ExitCode {
    let cfg = match Config::resolve(
        a.dim.map(usize::from),
        a.opts.config.as_deref(),
        &a.opts.sets,
    ) {
        Ok(c) => c,
        Err(e) => return input_error(e),
    };
    let pool = match super::thread_pool(a.opts.threads) {
        Ok(p) => p,
        Err(e) => return input_error(e),
    };
    if let Some(masses) = &a.rayleigh {
        return rayleigh_sweep(&a, &cfg, masses, &pool);
    }
    if a.equilibrium {
        return equilibrium_convergence(&a, &cfg, &pool);
    }
    let dim = cfg.scene.dim;
    let out = a.out.clone().unwrap_or_else(|| {
        let job = if a.laplace { "laplace" } else { "validate" };
        PathBuf::from(format!("reports/runs/{job}-{dim}d"))
    });
    let answers = match answers_of(&a, &out) {
        Ok(a) => a,
        Err(e) => return input_error(e),
    };
    let started = std::time::Instant::now();
    eprintln!(
        "validating the {dim}D parameter set{}{}{} …",
        if a.laplace {
            ", the Laplace rows only"
        } else {
            ""
        },
        if a.seeds > 1 {
            format!(", the free drops at {} seeds", a.seeds)
        } else {
            String::new()
        },
        if a.quick { " (quick)" } else { "" }
    );
    let mut plan = validate::Plan::new(a.quick);
    plan.laplace_seeds = a.seeds as usize;
    if let Some(t) = a.laplace_t {
        if !(t.is_finite() && t > 0.0 && t <= 10.0) {
            return input_error(format!(
                "--laplace-t {t}: the free drops' time after their agitated start must be in (0, 10] s"
            ));
        }
        plan.laplace_t = t;
    }
    if let Some(m) = &a.laplace_masses {
        match super::parse_masses(m, "--laplace-masses") {
            Ok(m) if m.len() >= 2 => plan.laplace_masses_as_run = Some(m),
            Ok(_) => {
                return input_error(
                    "--laplace-masses: a line through the centre pressures needs at least two drops",
                );
            }
            Err(e) => return input_error(e),
        }
    }
    let job = if a.laplace {
        validate::validate_laplace
    } else {
        validate::validate
    };
    let v = match pool.install(|| job(&cfg, &plan, Some(&answers))) {
        Ok(v) => v,
        Err(e) => return input_error(e),
    };
    let md = validate::document(&v, a.quick);
    let (json, csv, toml) = (
        serde_json::to_string_pretty(&v).expect("serialises"),
        validate::csv(&v.checks),
        cfg.to_toml(),
    );
    let files: [(&str, &[u8]); 4] = [
        ("validation.md", md.as_bytes()),
        ("validation.csv", &csv),
        ("validation.json", json.as_bytes()),
        ("config.toml", toml.as_bytes()),
    ];
    finish(&out, &files, &md, started)
}

/// The answers folder of a job writing to `out`: `--answers` or `out`'s own.
fn answers_of(a: &ValidateArgs, out: &Path) -> Result<Answers, String> {
    match &a.answers {
        Some(dir) => Answers::open(dir),
        None => Answers::of_output(out),
    }
}

/// Write `files` into the folder `out` (each atomically), print the table `md` and the time.
fn finish<B: AsRef<[u8]>>(
    out: &Path,
    files: &[(&str, B)],
    md: &str,
    started: std::time::Instant,
) -> ExitCode {
    if let Err(e) = write_files(out, files) {
        return input_error(e);
    }
    println!("{md}");
    println!(
        "{:.0} s; results in {}",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    ExitCode::SUCCESS
}

/// `validate --equilibrium`: the equilibrium drops at every spacing and seed, their table
/// printed and written with its JSON and the base's config.
fn equilibrium_convergence(a: &ValidateArgs, cfg: &Config, pool: &rayon::ThreadPool) -> ExitCode {
    let spacings =
        match super::parse_positive_list(&a.spacings, "--spacings", "spacing factors", "") {
            Ok(s) => s,
            Err(e) => return input_error(e),
        };
    let mut plan = validate::Plan::new(false);
    if let Some(m) = &a.equilibrium_masses {
        match super::parse_masses(m, "--equilibrium-masses") {
            Ok(m) => plan.equilibrium_masses = m,
            Err(e) => return input_error(e),
        }
    }
    if let Some(r) = &a.equilibrium_ratios {
        match super::parse_positive_list(r, "--equilibrium-ratios", "strength ratios", "") {
            Ok(r) if r.iter().all(|&x| x <= 1.0) => plan.equilibrium_ratios = r,
            Ok(r) => {
                return input_error(format!(
                    "--equilibrium-ratios: a ratio above 1 ({}) has no Young's angle (cos θ = 2·ratio − 1 > 1)",
                    r.iter().find(|&&x| x > 1.0).expect("one above 1")
                ));
            }
            Err(e) => return input_error(e),
        }
    }
    plan.sort_equilibrium_drops();
    if let Some(t) = a.equilibrium_t {
        if !(t.is_finite() && t > 0.0 && t <= 10.0) {
            return input_error(format!(
                "--equilibrium-t {t}: the drops' time must be in (0, 10] s"
            ));
        }
        plan.equilibrium_t = t;
    }
    // every spacing is refused before anything runs
    for &f in &spacings {
        if let Err(e) = validate::refined(cfg, f) {
            return input_error(format!("--spacings: {e}"));
        }
    }
    let dim = cfg.scene.dim;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("reports/runs/equilibrium-{dim}d")));
    let answers = match answers_of(a, &out) {
        Ok(a) => a,
        Err(e) => return input_error(e),
    };
    let started = std::time::Instant::now();
    eprintln!(
        "the {dim}D equilibrium drops of {:?} mg at ratios {:?}, spacings {spacings:?} × Δx, {} seed(s) …",
        plan.equilibrium_masses, plan.equilibrium_ratios, a.seeds
    );
    let s = match pool.install(|| {
        validate::equilibrium_convergence(cfg, &plan, &spacings, a.seeds as usize, Some(&answers))
    }) {
        Ok(s) => s,
        Err(e) => return input_error(e),
    };
    let files = validate::equilibrium_files(&s, cfg);
    // the table printed is the one written
    let md = String::from_utf8_lossy(&files[0].1);
    finish(&out, &files, &md, started)
}

/// `validate --rayleigh`: the sweep, its table printed and written with its JSON and config.
fn rayleigh_sweep(
    a: &ValidateArgs,
    cfg: &Config,
    masses: &str,
    pool: &rayon::ThreadPool,
) -> ExitCode {
    let masses = match super::parse_masses(masses, "--rayleigh") {
        Ok(m) => m,
        Err(e) => return input_error(e),
    };
    let kicks = match super::parse_positive_list(&a.kicks, "--kicks", "kick strengths", "") {
        Ok(k) => k,
        Err(e) => return input_error(e),
    };
    if !(a.periods.is_finite() && a.periods > 0.0) {
        return input_error(format!(
            "--periods: the observation must be a positive number of periods (got {})",
            a.periods
        ));
    }
    let mut plan = validate::Plan::new(false);
    if let Some(t) = a.relax {
        if !(t.is_finite() && t > 0.0) {
            return input_error(format!(
                "--relax: the relaxation before the kick must be a positive time in s (got {t})"
            ));
        }
        plan.rayleigh_relax = t;
    }
    let dim = cfg.scene.dim;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("reports/runs/rayleigh-{dim}d")));
    let answers = match answers_of(a, &out) {
        Ok(a) => a,
        Err(e) => return input_error(e),
    };
    let started = std::time::Instant::now();
    eprintln!("the Rayleigh oscillation of {dim}D drops of {masses:?} mg at kicks {kicks:?} …");
    let s = match pool.install(|| {
        validate::rayleigh_sweep(cfg, &plan, &masses, &kicks, a.periods, Some(&answers))
    }) {
        Ok(s) => s,
        Err(e) => return input_error(e),
    };
    let md = validate::rayleigh_sweep_markdown(&s);
    let (json, toml) = (
        serde_json::to_string_pretty(&s).expect("serialises"),
        cfg.to_toml(),
    );
    let files: [(&str, &[u8]); 3] = [
        ("rayleigh.md", md.as_bytes()),
        ("rayleigh.json", json.as_bytes()),
        ("config.toml", toml.as_bytes()),
    ];
    finish(&out, &files, &md, started)
}
