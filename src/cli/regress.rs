//! `dropcal regress`: re-run the reference cases and compare with the baseline.

use super::input_error;
use dropcal::experiment;
use dropcal::regress;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code of a regression (a deviation worse than the tolerance, a flipped status, a run
/// that became unstable, or a case whose configuration no longer matches its baseline).
const EXIT_REGRESSION: u8 = 1;

#[derive(clap::Args)]
pub struct RegressArgs {
    /// the reference cases
    #[arg(long, default_value = "data/regress/cases.toml")]
    cases: PathBuf,
    /// the baseline to compare with
    #[arg(long, default_value = "reports/baseline.json")]
    baseline: PathBuf,
    /// run only this case (repeatable; default: every case of the cases file)
    #[arg(long = "case", value_name = "NAME")]
    case: Vec<String>,
    /// largest allowed worsening of a per-mass deviation, in percentage points
    #[arg(long, default_value_t = 2.0)]
    tolerance: f64,
    /// rewrite the baseline's entries of the cases run with their new results
    #[arg(long)]
    update_baseline: bool,
    /// the history CSV that gets one row per case run
    #[arg(long, default_value = "reports/history.csv")]
    history: PathBuf,
    /// do not append to the history
    #[arg(long)]
    no_history: bool,
    /// the experiment CSV
    #[arg(long, default_value = "data/experiment.csv")]
    data: PathBuf,
    /// worker threads (default: all cores); results do not depend on it
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn regress(a: RegressArgs) -> ExitCode {
    match inner(a) {
        Ok(code) => code,
        Err(e) => input_error(e),
    }
}

fn inner(a: RegressArgs) -> Result<ExitCode, String> {
    let pool = super::thread_pool(a.threads)?;
    let job = regress::RegressJob {
        cases_file: a.cases.clone(),
        cases: a.case.clone(),
        baseline: a.baseline.clone(),
        tolerance_pp: a.tolerance,
        update_baseline: a.update_baseline,
        history: (!a.no_history).then(|| a.history.clone()),
        obs: experiment::load(&a.data).map_err(|e| e.to_string())?,
    };
    let r = pool.install(|| regress::run_job(&job, &mut |line| eprintln!("{line}")))?;
    println!("{}", r.markdown);
    if let Some(h) = &job.history {
        eprintln!("history: {} (+{} rows)", h.display(), r.history_rows);
    }
    if a.update_baseline {
        println!(
            "baseline {} updated: {} (the changes are the table above)",
            a.baseline.display(),
            r.updated.join(", ")
        );
        return Ok(ExitCode::SUCCESS);
    }
    if !r.changed_config.is_empty() {
        println!(
            "REGRESSION CHECK INVALID: the configuration of {} differs from its baseline's; compare by hand and run with --update-baseline",
            r.changed_config.join(", ")
        );
        return Ok(ExitCode::from(EXIT_REGRESSION));
    }
    if r.failed {
        println!(
            "REGRESSION: a deviation worsened by more than {} pp, a status flipped or a run became unstable (rows in capitals above)",
            a.tolerance
        );
        Ok(ExitCode::from(EXIT_REGRESSION))
    } else {
        println!("no regression (tolerance {} pp)", a.tolerance);
        Ok(ExitCode::SUCCESS)
    }
}
