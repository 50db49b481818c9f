//! `dropcal regress`: re-run the reference cases and compare with the baseline.

use super::input_error;
use dropcal::experiment;
use dropcal::regress::{self, Baseline};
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
    threads: Option<usize>,
}

pub fn regress(a: RegressArgs) -> ExitCode {
    match inner(a) {
        Ok(code) => code,
        Err(e) => input_error(e),
    }
}

fn inner(a: RegressArgs) -> Result<ExitCode, String> {
    if !(a.tolerance.is_finite() && a.tolerance >= 0.0) {
        return Err(format!(
            "--tolerance {}: must be a number of percentage points ≥ 0",
            a.tolerance
        ));
    }
    let pool = super::thread_pool(a.threads)?;
    let defs = regress::load_cases(&a.cases)?;
    for n in &a.case {
        if !defs.iter().any(|d| &d.name == n) {
            let known: Vec<&str> = defs.iter().map(|d| d.name.as_str()).collect();
            return Err(format!(
                "unknown case `{n}` (the cases file has: {})",
                known.join(", ")
            ));
        }
    }
    let selected: Vec<_> = defs
        .iter()
        .filter(|d| a.case.is_empty() || a.case.contains(&d.name))
        .collect();
    let obs = experiment::load(&a.data).map_err(|e| e.to_string())?;
    let configs = selected
        .iter()
        .map(|d| regress::resolve(d, &a.cases))
        .collect::<Result<Vec<_>, _>>()?;
    let old = match Baseline::load(&a.baseline) {
        Ok(b) => Some(b),
        // a missing baseline is only fine when making one
        Err(_) if a.update_baseline && !a.baseline.exists() => None,
        Err(e) => return Err(e),
    };
    let mut results = Vec::new();
    let mut failed = false;
    let mut changed_config = Vec::new();
    let mut md = String::new();
    let now_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let mut history = Vec::new();
    for (def, cfg) in selected.iter().zip(&configs) {
        eprintln!(
            "case {}: {}D, masses {:?} mg …",
            def.name, def.dim, def.masses
        );
        let res = pool.install(|| regress::run_case(def, cfg, &obs));
        let base = old.as_ref().and_then(|b| b.case(&def.name));
        // the baseline's configuration read as a file over today's defaults, so a key added
        // since (at its default) is no change
        if let Some(b) = base
            && dropcal::config::Config::from_toml_text(&b.config)
                .map(|c| c.to_toml())
                .ok()
                .as_ref()
                != Some(&res.config)
        {
            changed_config.push(def.name.clone());
        }
        let rows = regress::compare(base, &res, a.tolerance);
        let case_fails = rows.iter().any(|r| r.verdict.fails());
        failed |= case_fails;
        let mean = |x: Option<f64>| x.map(|v| format!("{v:.2} %")).unwrap_or_else(|| "–".into());
        md += &format!(
            "\n## {} ({:.0} s): mean deviation θR {}, θA {}{}\n\n{}",
            def.name,
            res.wall_time_s,
            mean(res.mean_dev_receding_pct),
            mean(res.mean_dev_advancing_pct),
            base.map(|b| format!(
                " (baseline {}, {}; made by {})",
                mean(b.mean_dev_receding_pct),
                mean(b.mean_dev_advancing_pct),
                b.version
            ))
            .unwrap_or_else(|| " (no baseline)".into()),
            regress::table(&rows)
        );
        for m in &res.masses {
            if let Some(i) = &m.instability {
                md += &format!("\n{} mg: {i}\n", m.mass_mg);
            }
        }
        history.push(regress::history_row(&res, !case_fails, now_s));
        results.push(res);
    }
    println!("{md}");
    if !a.no_history {
        regress::append_history(&a.history, &history)?;
        eprintln!("history: {} (+{} rows)", a.history.display(), history.len());
    }
    if a.update_baseline {
        let mut b = old.unwrap_or(Baseline {
            format: regress::FORMAT,
            cases: Vec::new(),
        });
        for r in results {
            match b.cases.iter_mut().find(|c| c.name == r.name) {
                Some(c) => *c = r,
                None => b.cases.push(r),
            }
        }
        b.save(&a.baseline)
            .map_err(|e| format!("{}: {e}", a.baseline.display()))?;
        println!(
            "baseline {} updated: {} (the changes are the table above)",
            a.baseline.display(),
            selected
                .iter()
                .map(|d| d.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Ok(ExitCode::SUCCESS);
    }
    if !changed_config.is_empty() {
        println!(
            "REGRESSION CHECK INVALID: the configuration of {} differs from its baseline's; compare by hand and run with --update-baseline",
            changed_config.join(", ")
        );
        return Ok(ExitCode::from(EXIT_REGRESSION));
    }
    if failed {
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
