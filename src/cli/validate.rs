//! `dropcal validate`: the physical checks of a parameter set.

use super::ConfigArgs;
use super::input_error;
use dropcal::config::Config;
use dropcal::output::write_atomic;
use dropcal::validate;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ValidateArgs {
    /// dimension: 2 or 3
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: Option<u8>,
    /// fewer and shorter runs (seconds to a minute; rougher numbers)
    #[arg(long)]
    quick: bool,
    /// output folder [default: reports/runs/validate-<dim>d]
    #[arg(long)]
    out: Option<PathBuf>,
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
    let dim = cfg.scene.dim;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("reports/runs/validate-{dim}d")));
    let started = std::time::Instant::now();
    eprintln!(
        "validating the {dim}D parameter set{} …",
        if a.quick { " (quick)" } else { "" }
    );
    let v = match pool.install(|| validate::validate(&cfg, &validate::Plan::new(a.quick))) {
        Ok(v) => v,
        Err(e) => return input_error(e),
    };
    let md = validate::document(&v, a.quick);
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(&out)?;
        write_atomic(&out.join("validation.md"), md.as_bytes())?;
        write_atomic(&out.join("validation.csv"), &validate::csv(&v.checks))?;
        write_atomic(
            &out.join("validation.json"),
            serde_json::to_string_pretty(&v)
                .expect("serialises")
                .as_bytes(),
        )?;
        write_atomic(&out.join("config.toml"), cfg.to_toml().as_bytes())
    };
    if let Err(e) = write() {
        return input_error(format!("{}: {e}", out.display()));
    }
    println!("{md}");
    println!(
        "{:.0} s; results in {}",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    ExitCode::SUCCESS
}
