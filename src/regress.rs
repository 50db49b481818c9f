//! Regression tracking of the agreement with experiment: named reference cases (a parameter
//! set and its masses) are re-run and their per-mass relative deviations |num − exp| / exp of
//! θR and θA compared with a committed baseline. A deviation that worsened by more than a
//! tolerance (percentage points), a status that flipped, or a run that became unstable is a
//! regression; an improvement is reported, never a failure. Whether a change is beyond the
//! noise is judged from the angle change Δθ against the combined ± of both runs (two-sided
//! normal p-value, statrs). A case with replicate `seeds` is run once per seed and compared by
//! its seed means, whose ± includes the seeds' standard error; there a deviation worse by more
//! than the tolerance but within the seeds' noise (p ≥ 0.05) is reported, not failed.

use crate::calibrate::SimTask;
use crate::calibrate::objective::deviation_pct;
use crate::config::Config;
use crate::experiment::Observation;
use crate::output::write_atomic;
use crate::results::status::Status;
use crate::results::{Readings, SimOutcome};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};
use std::path::{Path, PathBuf};

/// The baseline file's format; a baseline of another format is rejected.
pub const FORMAT: u32 = 1;

/// A reference case as the cases file defines it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseDef {
    pub name: String,
    pub dim: usize,
    pub masses: Vec<f64>,
    /// a configuration file, relative to the cases file
    pub config: PathBuf,
    /// `section.key=value` overrides on top of it
    #[serde(default)]
    pub set: Vec<String>,
    /// replicate jitter seeds (none: the configuration's own seed, one run per mass)
    #[serde(default)]
    pub seeds: Vec<u64>,
    #[serde(default)]
    pub description: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CasesFile {
    case: Vec<CaseDef>,
}

/// Load and check the cases file (`data/regress/cases.toml`).
pub fn load_cases(path: &Path) -> Result<Vec<CaseDef>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read the cases file {}: {e}", path.display()))?;
    let f: CasesFile =
        toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), e.message()))?;
    let mut names = std::collections::BTreeSet::new();
    for c in &f.case {
        if !names.insert(c.name.clone()) {
            return Err(format!(
                "{}: case `{}` is defined twice",
                path.display(),
                c.name
            ));
        }
        if c.masses.is_empty() || c.masses.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(format!(
                "{}: case `{}` needs positive masses",
                path.display(),
                c.name
            ));
        }
    }
    Ok(f.case)
}

/// A case ready to run: its configuration resolved against the cases file's folder. Refused
/// when a set `scene.n_particles` would give each of the case's masses that one count.
pub fn resolve(def: &CaseDef, cases_file: &Path) -> Result<Config, String> {
    let dir = cases_file.parent().unwrap_or(Path::new("."));
    let file = dir.join(&def.config);
    let cfg = Config::resolve(Some(def.dim), Some(&file), &def.set)
        .map_err(|e| format!("case `{}`: {e}", def.name))?;
    if crate::scene::several(&def.masses) {
        crate::scene::one_count_per_mass(
            &cfg,
            &format!(
                "case `{}` runs a drop of each mass ({})",
                def.name,
                crate::scene::mass_list(&def.masses)
            ),
        )?;
    }
    Ok(cfg)
}

/// One mass of a case as it came out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassResult {
    pub mass_mg: f64,
    pub stable: bool,
    #[serde(flatten)]
    pub angles: Readings,
    pub dev_receding_pct: Option<f64>,
    pub dev_advancing_pct: Option<f64>,
    pub status: Option<Status>,
    pub expected_status: Option<Status>,
    pub instability: Option<String>,
    pub wall_time_s: f64,
    /// with replicate seeds: every seed's angles (the fields above are their means)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seed_receding_deg: Vec<Option<f64>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seed_advancing_deg: Vec<Option<f64>>,
}

/// A case's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub dim: usize,
    /// the resolved configuration (its scene.mass_mg is that of the first mass)
    pub config: String,
    pub version: String,
    pub masses: Vec<MassResult>,
    pub mean_dev_receding_pct: Option<f64>,
    pub mean_dev_advancing_pct: Option<f64>,
    pub wall_time_s: f64,
}

/// The committed baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    pub format: u32,
    pub cases: Vec<CaseResult>,
}

impl Baseline {
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            format!(
                "cannot read the baseline {} ({e}); make one with --update-baseline",
                path.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not JSON ({e})", path.display()))?;
        match v.get("format").and_then(|f| f.as_u64()) {
            Some(f) if f == FORMAT as u64 => {}
            other => {
                return Err(format!(
                    "{}: baseline format {other:?}, this version reads format {FORMAT}",
                    path.display()
                ));
            }
        }
        serde_json::from_value(v)
            .map_err(|e| format!("{}: malformed baseline ({e})", path.display()))
    }

    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("serialises") + "\n";
        write_atomic(path, text.as_bytes())
    }

    pub fn case(&self, name: &str) -> Option<&CaseResult> {
        self.cases.iter().find(|c| c.name == name)
    }
}

fn mean(v: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = v.collect::<Option<Vec<f64>>>()?;
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Per-mass results of outcomes against the experiment.
pub fn mass_results(outcomes: &[SimOutcome], obs: &[Observation]) -> Vec<MassResult> {
    outcomes
        .iter()
        .map(|o| {
            let e = obs.iter().find(|e| e.mass_mg == o.mass_mg);
            let angles = if o.stable {
                o.angles
            } else {
                Readings::default()
            };
            MassResult {
                mass_mg: o.mass_mg,
                stable: o.stable,
                angles,
                dev_receding_pct: angles
                    .receding_deg()
                    .zip(e)
                    .map(|(r, e)| deviation_pct(r, e.receding_deg)),
                dev_advancing_pct: angles
                    .advancing_deg()
                    .zip(e)
                    .map(|(a, e)| deviation_pct(a, e.advancing_deg)),
                status: o.status,
                expected_status: e.map(|e| e.status),
                instability: o.instability.clone(),
                wall_time_s: o.wall_time_s,
                seed_receding_deg: Vec::new(),
                seed_advancing_deg: Vec::new(),
            }
        })
        .collect()
}

/// Run a case: every mass (and seed) in parallel; with replicate seeds each mass is their
/// average ([`crate::calibrate::average_seeds`]).
pub fn run_case(def: &CaseDef, cfg: &Config, obs: &[Observation]) -> CaseResult {
    let started = std::time::Instant::now();
    // without replicates, the configuration's own seed
    let seeds = if def.seeds.is_empty() {
        vec![cfg.scene.seed]
    } else {
        def.seeds.clone()
    };
    let per_mass = crate::calibrate::per_mass_and_seed(&def.masses, &seeds, |runs| {
        let tasks: Vec<SimTask> = runs
            .iter()
            .map(|&(m, seed)| {
                let mut c = cfg.clone();
                c.scene.mass_mg = m;
                c.scene.seed = seed;
                SimTask(c)
            })
            .collect();
        crate::farm::map(&tasks, |_, _| {})
            .into_iter()
            .map(|(o, _)| o)
            .collect()
    });
    let outcomes: Vec<SimOutcome> = per_mass
        .iter()
        .map(|(_, each)| crate::calibrate::average_seeds(each))
        .collect();
    let mut masses = mass_results(&outcomes, obs);
    if seeds.len() > 1 {
        for (m, (_, each)) in masses.iter_mut().zip(&per_mass) {
            m.seed_receding_deg = each.iter().map(|o| o.angles.receding_deg()).collect();
            m.seed_advancing_deg = each.iter().map(|o| o.angles.advancing_deg()).collect();
        }
    }
    CaseResult {
        name: def.name.clone(),
        dim: def.dim,
        config: cfg.to_toml(),
        version: crate::VERSION.to_string(),
        mean_dev_receding_pct: mean(masses.iter().map(|m| m.dev_receding_pct)),
        mean_dev_advancing_pct: mean(masses.iter().map(|m| m.dev_advancing_pct)),
        masses,
        wall_time_s: started.elapsed().as_secs_f64(),
    }
}

/// How one compared quantity changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Same,
    Better,
    /// worse, but within the tolerance
    WorseWithinTolerance,
    /// worse beyond the tolerance, but within the replicate seeds' noise (p ≥ 0.05)
    WorseWithinNoise,
    Worse,
    StatusFlipped,
    BecameUnstable,
    /// no baseline to compare with
    New,
}

impl Verdict {
    pub fn fails(self) -> bool {
        matches!(
            self,
            Verdict::Worse | Verdict::StatusFlipped | Verdict::BecameUnstable
        )
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Same => "same",
            Verdict::Better => "better",
            Verdict::WorseWithinTolerance => "worse, within tolerance",
            Verdict::WorseWithinNoise => "worse, within the seeds' noise",
            Verdict::Worse => "WORSE",
            Verdict::StatusFlipped => "STATUS FLIPPED",
            Verdict::BecameUnstable => "BECAME UNSTABLE",
            Verdict::New => "new",
        })
    }
}

/// One row of the comparison: a mass's angle (or status) now against the baseline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub case: String,
    pub mass_mg: f64,
    /// "θR", "θA" or "status"
    pub what: &'static str,
    pub baseline: String,
    pub now: String,
    /// deviation change in percentage points (positive = worse)
    pub change_pp: Option<f64>,
    /// two-sided p-value of the angle change against both runs' ± (small = beyond noise)
    pub p_noise: Option<f64>,
    pub verdict: Verdict,
}

/// The p-value of an angle change Δ given both runs' uncertainties (taken as standard ones).
pub fn noise_p(delta: f64, err_a: f64, err_b: f64) -> Option<f64> {
    let s = (err_a * err_a + err_b * err_b).sqrt();
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let n = Normal::new(0.0, 1.0).ok()?;
    Some(2.0 * (1.0 - n.cdf((delta / s).abs())))
}

/// Compare a case's results now with its baseline.
pub fn compare(base: Option<&CaseResult>, now: &CaseResult, tolerance_pp: f64) -> Vec<Row> {
    let mut rows = Vec::new();
    let f = |x: Option<f64>| x.map(|v| format!("{v:.2} %")).unwrap_or_else(|| "–".into());
    for m in &now.masses {
        let b = base.and_then(|b| b.masses.iter().find(|x| x.mass_mg == m.mass_mg));
        let row = |what, baseline: String, value: String, change, p, verdict| Row {
            case: now.name.clone(),
            mass_mg: m.mass_mg,
            what,
            baseline,
            now: value,
            change_pp: change,
            p_noise: p,
            verdict,
        };
        let Some(b) = b else {
            rows.push(row(
                "status",
                "–".into(),
                status_text(m),
                None,
                None,
                Verdict::New,
            ));
            for (what, d) in [("θR", m.dev_receding_pct), ("θA", m.dev_advancing_pct)] {
                rows.push(row(what, "–".into(), f(d), None, None, Verdict::New));
            }
            continue;
        };
        let unstable_now = !m.stable && b.stable;
        // against the experiment a status is right (2), undecided (1) or wrong (0): a change
        // towards right is better, any other change of status a flip
        let score = |x: &MassResult| match (x.status, x.expected_status) {
            (Some(s), Some(e)) if s == e => Some(2),
            (Some(Status::Undecided), Some(_)) => Some(1),
            (Some(_), Some(_)) => Some(0),
            _ => None,
        };
        let changed = b.stable && m.stable && b.status != m.status;
        let improved = changed && matches!((score(b), score(m)), (Some(x), Some(y)) if y > x);
        let status_flip = changed && !improved;
        rows.push(row(
            "status",
            status_text(b),
            status_text(m),
            None,
            None,
            if unstable_now {
                Verdict::BecameUnstable
            } else if status_flip {
                Verdict::StatusFlipped
            } else if improved || (!b.stable && m.stable) {
                Verdict::Better
            } else {
                Verdict::Same
            },
        ));
        for (what, db, dn, rb, rn) in [
            (
                "θR",
                b.dev_receding_pct,
                m.dev_receding_pct,
                b.angles.receding,
                m.angles.receding,
            ),
            (
                "θA",
                b.dev_advancing_pct,
                m.dev_advancing_pct,
                b.angles.advancing,
                m.angles.advancing,
            ),
        ] {
            let change = db.zip(dn).map(|(b, n)| n - b);
            let p = rb
                .zip(rn)
                .and_then(|(b, n)| noise_p(n.deg - b.deg, b.err_deg, n.err_deg));
            // replicate seeds on both sides: their ± carries the seeds' scatter, so a change
            // is judged against it
            let replicated = b.seed_receding_deg.len() > 1 && m.seed_receding_deg.len() > 1;
            let verdict = match (db, dn) {
                (Some(_), None) => Verdict::BecameUnstable,
                (None, Some(_)) => Verdict::Better,
                (None, None) => Verdict::Same,
                _ => {
                    let c = change.expect("both present");
                    if c > tolerance_pp && replicated && p.is_some_and(|p| p >= 0.05) {
                        Verdict::WorseWithinNoise
                    } else if c > tolerance_pp {
                        Verdict::Worse
                    } else if c > 0.0 {
                        Verdict::WorseWithinTolerance
                    } else if c < 0.0 {
                        Verdict::Better
                    } else {
                        Verdict::Same
                    }
                }
            };
            rows.push(row(what, f(db), f(dn), change, p, verdict));
        }
    }
    rows
}

fn status_text(m: &MassResult) -> String {
    if !m.stable {
        return "unstable".into();
    }
    let s = m
        .status
        .map(|s| s.to_string())
        .unwrap_or_else(|| "–".into());
    match m.expected_status {
        Some(e) if Some(e) != m.status => format!("{s} (exp. {e})"),
        _ => s,
    }
}

/// The comparison as a Markdown table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| case | mass (mg) | | baseline deviation | now | change (pp) | p (noise) | verdict |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.case,
            r.mass_mg,
            r.what,
            r.baseline,
            r.now,
            r.change_pp.map(|c| format!("{c:+.2}")).unwrap_or_default(),
            r.p_noise.map(|p| format!("{p:.2}")).unwrap_or_default(),
            r.verdict
        );
    }
    s
}

/// One line of `history.csv`.
pub fn history_row(c: &CaseResult, passed: bool, unix_s: u64) -> Vec<String> {
    let o = |x: Option<f64>| x.map(|v| format!("{v:.4}")).unwrap_or_default();
    vec![
        utc(unix_s),
        commit(&c.version),
        c.name.clone(),
        o(c.mean_dev_receding_pct),
        o(c.mean_dev_advancing_pct),
        c.masses
            .iter()
            .filter(|m| m.stable && m.expected_status.is_some() && m.status != m.expected_status)
            .count()
            .to_string(),
        c.masses.iter().filter(|m| !m.stable).count().to_string(),
        format!("{:.1}", c.wall_time_s),
        if passed { "pass" } else { "fail" }.into(),
    ]
}

pub const HISTORY_HEADER: [&str; 9] = [
    "time_utc",
    "commit",
    "case",
    "mean_dev_receding_pct",
    "mean_dev_advancing_pct",
    "wrong_status",
    "unstable",
    "wall_time_s",
    "result",
];

/// Append rows to the history CSV (created with its header), atomically: the whole file is
/// rewritten into a temporary file and renamed.
pub fn append_history(path: &Path, rows: &[Vec<String>]) -> Result<(), String> {
    let old = match std::fs::read_to_string(path) {
        Ok(t) => {
            let first = t.lines().next().unwrap_or("");
            if first != HISTORY_HEADER.join(",") {
                return Err(format!(
                    "{}: not a dropcal history (its header is `{first}`)",
                    path.display()
                ));
            }
            t
        }
        Err(_) => HISTORY_HEADER.join(",") + "\n",
    };
    let mut w = csv::Writer::from_writer(old.into_bytes());
    for r in rows {
        w.write_record(r).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    write_atomic(path, &bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// A regression check: which cases, against which baseline, and what to write.
#[derive(Clone, Debug)]
pub struct RegressJob {
    /// the cases file, and the names to run (empty: every case)
    pub cases_file: PathBuf,
    pub cases: Vec<String>,
    pub baseline: PathBuf,
    /// largest allowed worsening of a per-mass deviation (percentage points)
    pub tolerance_pp: f64,
    /// rewrite the baseline's entries of the cases run
    pub update_baseline: bool,
    /// the history CSV to append one row per case to (None: none)
    pub history: Option<PathBuf>,
    /// the experiment
    pub obs: Vec<Observation>,
}

/// What a regression check found.
#[derive(Clone, Debug)]
pub struct RegressReport {
    /// the comparison tables, one section per case
    pub markdown: String,
    pub results: Vec<CaseResult>,
    /// a deviation worsened beyond the tolerance, a status flipped or a run became unstable
    pub failed: bool,
    /// cases whose configuration differs from their baseline's (the comparison is void)
    pub changed_config: Vec<String>,
    /// rows appended to the history
    pub history_rows: usize,
    /// the cases whose baseline entries were rewritten (with `update_baseline`)
    pub updated: Vec<String>,
}

/// Run the regression check in the current thread pool; `log` gets a line as each case starts.
pub fn run_job(job: &RegressJob, log: &mut dyn FnMut(&str)) -> Result<RegressReport, String> {
    if !(job.tolerance_pp.is_finite() && job.tolerance_pp >= 0.0) {
        return Err(format!(
            "--tolerance {}: must be a number of percentage points ≥ 0",
            job.tolerance_pp
        ));
    }
    let defs = load_cases(&job.cases_file)?;
    for n in &job.cases {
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
        .filter(|d| job.cases.is_empty() || job.cases.contains(&d.name))
        .collect();
    let configs = selected
        .iter()
        .map(|d| resolve(d, &job.cases_file))
        .collect::<Result<Vec<_>, _>>()?;
    let old = match Baseline::load(&job.baseline) {
        Ok(b) => Some(b),
        // a missing baseline is only fine when making one
        Err(_) if job.update_baseline && !job.baseline.exists() => None,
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
        log(&format!(
            "case {}: {}D, masses {:?} mg …",
            def.name, def.dim, def.masses
        ));
        let res = run_case(def, cfg, &job.obs);
        let base = old.as_ref().and_then(|b| b.case(&def.name));
        // the baseline's configuration read as a file over today's defaults, so a key added
        // since (at its default) is no change
        if let Some(b) = base
            && Config::from_toml_text(&b.config)
                .map(|c| c.to_toml())
                .ok()
                .as_ref()
                != Some(&res.config)
        {
            changed_config.push(def.name.clone());
        }
        let rows = compare(base, &res, job.tolerance_pp);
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
            table(&rows)
        );
        for m in &res.masses {
            if let Some(i) = &m.instability {
                md += &format!("\n{} mg: {i}\n", m.mass_mg);
            }
        }
        history.push(history_row(&res, !case_fails, now_s));
        results.push(res);
    }
    if let Some(h) = &job.history {
        append_history(h, &history)?;
    }
    let mut updated = Vec::new();
    if job.update_baseline {
        let mut b = old.unwrap_or(Baseline {
            format: FORMAT,
            cases: Vec::new(),
        });
        for r in &results {
            match b.cases.iter_mut().find(|c| c.name == r.name) {
                Some(c) => *c = r.clone(),
                None => b.cases.push(r.clone()),
            }
        }
        b.save(&job.baseline)
            .map_err(|e| format!("{}: {e}", job.baseline.display()))?;
        updated = selected.iter().map(|d| d.name.clone()).collect();
    }
    Ok(RegressReport {
        markdown: md,
        history_rows: if job.history.is_some() {
            history.len()
        } else {
            0
        },
        results,
        failed,
        changed_config,
        updated,
    })
}

/// The git commit in a [`crate::VERSION`] string ("0.1.0+abc1234" → "abc1234").
pub fn commit(version: &str) -> String {
    version
        .split_once('+')
        .map(|x| x.1)
        .unwrap_or("unknown")
        .to_string()
}

/// Seconds since 1970 as `YYYY-MM-DDTHH:MM:SSZ` (the proleptic Gregorian calendar).
pub fn utc(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    // civil from days (Howard Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

pub use crate::results::HistoryPoint;

/// Read a history CSV for its figure.
pub fn read_history(path: &Path) -> Result<Vec<HistoryPoint>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut r = crate::output::csv_reader(&text);
    let header = r
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    if header.iter().collect::<Vec<_>>() != HISTORY_HEADER {
        return Err(format!("{}: not a dropcal history", path.display()));
    }
    let mut out = Vec::new();
    // rows of one regress run share its time and commit
    let (mut run, mut last) = (0, None);
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{} line {}: {e}", path.display(), k + 2))?;
        let num = |i: usize| rec.get(i).and_then(|x| x.parse::<f64>().ok());
        let key = (rec.get(0).map(String::from), rec.get(1).map(String::from));
        if last.as_ref() != Some(&key) {
            run += 1;
            last = Some(key);
        }
        out.push(HistoryPoint {
            run,
            case: rec.get(2).unwrap_or("").to_string(),
            receding_dev_pct: num(3),
            advancing_dev_pct: num(4),
            commit: rec.get(1).unwrap_or("").to_string(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::Reading;

    fn case(dr: f64, da: f64, status: Status, stable: bool) -> CaseResult {
        CaseResult {
            name: "c".into(),
            dim: 2,
            config: String::new(),
            version: "0.1.0+abc".into(),
            masses: vec![MassResult {
                mass_mg: 10.0,
                stable,
                angles: Readings::new(Some(Reading::new(60.0, 2.0)), Some(Reading::new(80.0, 2.0))),
                dev_receding_pct: stable.then_some(dr),
                dev_advancing_pct: stable.then_some(da),
                status: Some(status),
                expected_status: Some(Status::Retent),
                instability: None,
                wall_time_s: 1.0,
                seed_receding_deg: Vec::new(),
                seed_advancing_deg: Vec::new(),
            }],
            mean_dev_receding_pct: Some(dr),
            mean_dev_advancing_pct: Some(da),
            wall_time_s: 1.0,
        }
    }

    #[test]
    fn verdicts_follow_the_tolerance_status_and_stability() {
        let base = case(5.0, 5.0, Status::Retent, true);
        let v = |now: &CaseResult, tol| {
            compare(Some(&base), now, tol)
                .iter()
                .map(|r| r.verdict)
                .collect::<Vec<_>>()
        };
        use Verdict::*;
        assert_eq!(v(&base, 1.0), [Same, Same, Same]);
        let now = case(5.5, 3.0, Status::Retent, true);
        assert_eq!(v(&now, 1.0), [Same, WorseWithinTolerance, Better]);
        assert_eq!(v(&now, 0.25), [Same, Worse, Better]);
        assert_eq!(
            v(&case(5.0, 5.0, Status::Moving, true), 1.0),
            [StatusFlipped, Same, Same]
        );
        // against the experiment's retent: undecided is worse than right, better than wrong
        assert_eq!(
            v(&case(5.0, 5.0, Status::Undecided, true), 1.0),
            [StatusFlipped, Same, Same]
        );
        let wrong = case(5.0, 5.0, Status::Moving, true);
        let now = case(5.0, 5.0, Status::Undecided, true);
        let verdicts: Vec<Verdict> = compare(Some(&wrong), &now, 1.0)
            .iter()
            .map(|r| r.verdict)
            .collect();
        assert_eq!(verdicts, [Better, Same, Same]);
        let r = v(&case(5.0, 5.0, Status::Retent, false), 1.0);
        assert_eq!(r, [BecameUnstable, BecameUnstable, BecameUnstable]);
        assert!(r.iter().all(|x| x.fails()));
        assert!(!Better.fails() && !WorseWithinTolerance.fails());
    }

    #[test]
    fn with_replicate_seeds_a_change_within_their_noise_does_not_fail() {
        let seeded = |dr: f64, r: f64| {
            let mut c = case(dr, 5.0, Status::Retent, true);
            let m = &mut c.masses[0];
            m.angles.receding = Some(Reading::new(r, 2.0));
            m.seed_receding_deg = vec![Some(r - 3.0), Some(r + 3.0)];
            m.seed_advancing_deg = vec![Some(77.0), Some(83.0)];
            c
        };
        let base = seeded(5.0, 60.0);
        let verdict = |now: &CaseResult| compare(Some(&base), now, 2.0)[1].verdict;
        // 3 pp worse, the angle 1° off against ± 2° on each side: noise
        assert_eq!(verdict(&seeded(8.0, 61.0)), Verdict::WorseWithinNoise);
        assert!(!Verdict::WorseWithinNoise.fails());
        // 10° off: beyond the noise
        assert_eq!(verdict(&seeded(20.0, 70.0)), Verdict::Worse);
        // without replicates the tolerance alone decides
        let one = case(8.0, 5.0, Status::Retent, true);
        assert_eq!(
            compare(Some(&case(5.0, 5.0, Status::Retent, true)), &one, 2.0)[1].verdict,
            Verdict::Worse
        );
    }

    #[test]
    fn the_noise_test_is_a_two_sided_normal_p_value() {
        // Δ = 1.96 σ → p = 0.05
        let p = noise_p(1.96 * 2f64.sqrt(), 1.0, 1.0).unwrap();
        assert!((p - 0.05).abs() < 1e-3, "{p}");
        assert!((noise_p(0.0, 1.0, 1.0).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(noise_p(1.0, 0.0, 0.0), None);
    }

    #[test]
    fn utc_matches_known_dates() {
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_796_999_999), "2026-12-11T14:39:59Z");
        assert_eq!(commit("0.1.0+abc1234-dirty"), "abc1234-dirty");
    }
}
