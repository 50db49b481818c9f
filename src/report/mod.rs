//! Tables like the thesis's 4.2–4.8 from plain result rows: angles as D°MM′ (decimal degrees in
//! the CSV), relative deviations, means, and the thesis's own numbers beside ours with every
//! printed deviation recomputed from its angles. Knows nothing of the solver.

pub use crate::results::detail;
pub mod plot;
pub mod table;
pub mod thesis;

use crate::experiment::Observation;
use crate::output::write_atomic;
use crate::results::Detail;
use crate::results::SimOutcome;
use crate::results::SimulationSummary;
use crate::results::calibration::{CalibrationSummary, HistoryMatch};
use std::path::Path;
use table::{Angle, angle_table, status_table};
use thesis::{ThesisRow, erratum_flags};

/// The saved results a report is made of.
#[derive(Clone, Debug, Default)]
pub struct Results {
    pub dim: usize,
    /// where they come from ("calibration" or "simulation"), for the title
    pub kind: &'static str,
    pub fitted: Vec<SimOutcome>,
    pub held_out: Vec<SimOutcome>,
    /// the time and side-view data of each mass (fitted and held out), where saved
    pub details: Vec<Detail>,
    /// (evaluation, objective) of a calibration
    pub objective: Vec<(usize, f64)>,
    /// the table of `dropcal validate` of the best parameters (`DIR/validation/validation.md`)
    pub validation_md: Option<String>,
    /// the experiment at held-out masses between measured ones (interpolated)
    pub holdout_experiment: Vec<Observation>,
    /// a calibration's evaluated points and its plausible region
    pub plausible: Option<HistoryMatch>,
    /// the fresh seeds of a calibration's result, and what the search read at its best point
    pub fresh_seeds: Vec<u64>,
    pub search_best: Vec<SimOutcome>,
}

pub use crate::results::{BEST_DIR, VALIDATION_DIR, detail_file};

/// Read a calibration folder (`summary.json` with `best_outcomes`, `best/m<mass>.json`,
/// `evaluations.csv`) or a simulation folder (`summary.json` of `simulate`, `detail.json`),
/// each summary with the type that wrote it. A folder without `summary.json`, or whose summary
/// is of another or older format, is an error that says so.
pub fn load_results(dir: &Path) -> Result<Results, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "no results in {}: cannot read {} ({e})",
            dir.display(),
            path.display()
        )
    })?;
    /// The keys that tell a calibration's summary from a simulation's.
    #[derive(serde::Deserialize)]
    struct Kind {
        dim: Option<usize>,
        best_outcomes: Option<serde::de::IgnoredAny>,
        n_fluid: Option<serde::de::IgnoredAny>,
    }
    let kind: Kind =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON ({e})", path.display()))?;
    if !matches!(kind.dim, Some(2 | 3)) {
        return Err(format!(
            "{}: no `dim` of 2 or 3: not a dropcal result",
            path.display()
        ));
    }
    if kind.best_outcomes.is_some() {
        calibration_results(dir, &CalibrationSummary::read(&path)?)
    } else if kind.n_fluid.is_some() {
        let s = SimulationSummary::read(&path)?;
        let dim = s.dim;
        let wall_time_s = s.wall_time_s;
        let outcome = SimOutcome::from_summary(s, wall_time_s);
        let details = read_detail(&dir.join("detail.json"))?.into_iter().collect();
        Ok(Results {
            dim,
            kind: "simulation",
            fitted: vec![outcome],
            details,
            ..Default::default()
        })
    } else {
        Err(format!(
            "{}: neither a calibration's nor a simulation's summary, or from an older format",
            path.display()
        ))
    }
}

/// A saved figure file, if there is one.
fn read_detail(p: &Path) -> Result<Option<Detail>, String> {
    match std::fs::read_to_string(p) {
        Ok(t) => serde_json::from_str(&t)
            .map(Some)
            .map_err(|e| format!("{}: older or unknown format ({e})", p.display())),
        Err(_) => Ok(None),
    }
}

/// A calibration's results: the best point with fresh seeds where the calibration made one
/// (older summaries have only the search's reading of it).
fn calibration_results(dir: &Path, s: &CalibrationSummary) -> Result<Results, String> {
    let (fitted, held_out, fresh_seeds, search_best) = match &s.fresh {
        Some(f) => (
            f.outcomes.clone(),
            f.holdout_outcomes.clone(),
            f.seeds.clone(),
            s.best_outcomes.clone(),
        ),
        None => (
            s.best_outcomes.clone(),
            s.holdout_outcomes.clone(),
            Vec::new(),
            Vec::new(),
        ),
    };
    let mut details = Vec::new();
    for o in fitted.iter().chain(&held_out) {
        if let Some(d) = read_detail(&dir.join(BEST_DIR).join(detail_file(o.mass_mg)))? {
            details.push(d);
        }
    }
    Ok(Results {
        dim: s.dim,
        kind: "calibration",
        fitted,
        held_out,
        details,
        objective: read_objective(&dir.join("evaluations.csv"))?,
        validation_md: std::fs::read_to_string(dir.join(VALIDATION_DIR).join("validation.md")).ok(),
        holdout_experiment: s.holdout_experiment.clone(),
        plausible: s.plausible.clone(),
        fresh_seeds,
        search_best,
    })
}

/// (evaluation, objective) from a calibration's `evaluations.csv`; none if it is missing.
fn read_objective(path: &Path) -> Result<Vec<(usize, f64)>, String> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(Vec::new());
    };
    let mut r = crate::output::csv_reader(&text);
    let bad = |line: u64, e: &dyn std::fmt::Display| format!("{} line {line}: {e}", path.display());
    let header = r.headers().map_err(|e| bad(1, &e))?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| bad(1, &format!("no `{name}` column")))
    };
    let (ci, cj) = (col("evaluation")?, col("objective")?);
    let mut out = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let line = k as u64 + 2;
        let rec = rec.map_err(|e| bad(line, &e))?;
        let i = rec.get(ci).and_then(|x| x.parse().ok());
        let j = rec.get(cj).and_then(|x| x.parse().ok());
        match (i, j) {
            (Some(i), Some(j)) => out.push((i, j)),
            _ => return Err(bad(line, &"evaluation or objective is not a number")),
        }
    }
    Ok(out)
}

/// Write every table and figure of `res` into `out`, with `report.md` showing them in order;
/// returns the Markdown. Nothing is simulated.
pub fn write_report(
    out: &Path,
    res: &Results,
    obs: &[Observation],
    thesis: &[ThesisRow],
) -> Result<String, String> {
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    // the held-out masses between measured ones are compared with the interpolated experiment
    let mut all_obs = obs.to_vec();
    for h in &res.holdout_experiment {
        if !all_obs.iter().any(|o| o.mass_mg == h.mass_mg) {
            all_obs.push(h.clone());
        }
    }
    let obs = &all_obs[..];
    let mut md = String::new();
    if !res.fresh_seeds.is_empty() {
        md += &format!(
            "The result: the best point of the search re-simulated with fresh jitter seeds {:?}, never used in the search; angles are the seed means, ± the seeds' standard error combined with the ruler's.

",
            res.fresh_seeds
        );
    }
    md = write_tables(out, res.dim, &res.fitted, &res.held_out, obs, thesis, &md).map_err(io)?;
    if !res.search_best.is_empty() {
        md += &search_table(&res.search_best, &res.fitted);
    }
    if let Some(p) = &res.plausible {
        md += &plausible_section(out, res.dim, p)?;
    }
    md += &write_figures(out, res, obs)?;
    if let Some(v) = &res.validation_md {
        // the validation's own title becomes a section of this report
        let body: String = v.lines().skip(1).collect::<Vec<_>>().join("\n");
        md += &format!("\n## Physical validation of the best parameters\n{body}\n");
    }
    write_atomic(&out.join("report.md"), md.as_bytes()).map_err(io)?;
    Ok(md)
}

/// The tables and the angle-against-mass figures, as Markdown.
fn write_tables(
    out: &Path,
    dim: usize,
    fitted: &[SimOutcome],
    held_out: &[SimOutcome],
    obs: &[Observation],
    thesis: &[ThesisRow],
    preface: &str,
) -> std::io::Result<String> {
    std::fs::create_dir_all(out)?;
    let mut md = format!(
        "# dropcal report, {dim}D\n\nAngles as D°MM′ (decimal degrees in the CSV files); deviation = |num − exp| / exp; \
         the thesis's deviations recomputed from its printed angles. Held-out masses between measured ones are compared \
         with the experiment interpolated linearly between them.\n\n{preface}## Fitted masses\n\n"
    );
    let sections: [(&str, &[SimOutcome]); 2] = [("", fitted), ("holdout_", held_out)];
    for (prefix, rows) in sections {
        if rows.is_empty() {
            continue;
        }
        if !prefix.is_empty() {
            md += "## Held-out masses (not fitted)\n\n";
        }
        let st = status_table(rows, obs, thesis);
        let re = angle_table(Angle::Receding, rows, obs, thesis);
        let ad = angle_table(Angle::Advancing, rows, obs, thesis);
        write_atomic(&out.join(format!("{prefix}status.csv")), st.csv.as_bytes())?;
        write_atomic(
            &out.join(format!("{prefix}receding.csv")),
            re.csv.as_bytes(),
        )?;
        write_atomic(
            &out.join(format!("{prefix}advancing.csv")),
            ad.csv.as_bytes(),
        )?;
        md += &format!("{}\n{}\n{}\n", st.markdown, re.markdown, ad.markdown);
    }
    let flags = erratum_flags(thesis, obs);
    md += "## The thesis's printed deviations that do not follow from its printed angles\n\n";
    if flags.is_empty() {
        md += "None.\n";
    } else {
        md += "| mass (mg) | angle | printed % | recomputed % |\n|---|---|---|---|\n";
        for (m, a, p, r) in &flags {
            md += &format!("| {m} | {a} | {p:.2} | {r:.2} |\n");
        }
    }
    // θR and θA against mass: experiment, this run, the thesis without its misprinted angles
    let misprinted: Vec<_> = flags
        .iter()
        .filter(|f| (f.2 - f.3).abs() > thesis::MISPRINT_PP)
        .collect();
    let mut all: Vec<&SimOutcome> = fitted.iter().chain(held_out).collect();
    all.sort_by(|a, b| a.mass_mg.total_cmp(&b.mass_mg));
    for (angle, name, stem, title) in [
        (
            Angle::Receding,
            "receding",
            "receding_vs_mass",
            "Receding angle θR",
        ),
        (
            Angle::Advancing,
            "advancing",
            "advancing_vs_mass",
            "Advancing angle θA",
        ),
    ] {
        let pick = |o: &SimOutcome| {
            o.angles
                .get(angle == Angle::Receding)
                .map(|r| (o.mass_mg, r.deg, Some(r.err_deg)))
        };
        let exp: Vec<(f64, f64, Option<f64>)> = obs
            .iter()
            .map(|e| {
                (
                    e.mass_mg,
                    if angle == Angle::Receding {
                        e.receding_deg
                    } else {
                        e.advancing_deg
                    },
                    None,
                )
            })
            .collect();
        let th: Vec<(f64, f64, Option<f64>)> = thesis
            .iter()
            .filter_map(|t| {
                if angle == Angle::Receding {
                    t.receding_deg
                } else {
                    t.advancing_deg
                }
                .map(|v| (t.mass_mg, v, None))
            })
            .filter(|p| {
                !misprinted
                    .iter()
                    .any(|(m, a, _, _)| *m == p.0 && *a == name)
            })
            .collect();
        let series = [
            plot::Series {
                label: "experiment (Zhuang et al.)",
                points: exp,
                color: plotters::style::RGBColor(20, 20, 20),
                line: true,
            },
            plot::Series {
                label: "this run",
                points: all.iter().filter_map(|o| pick(o)).collect(),
                color: plotters::style::RGBColor(31, 119, 180),
                line: false,
            },
            plot::Series {
                label: "thesis",
                points: th,
                color: plotters::style::RGBColor(214, 39, 40),
                line: true,
            },
        ];
        plot::angle_vs_mass(
            &out.join(stem),
            &format!("{title} against mass, {dim}D"),
            &series,
        )
        .map_err(std::io::Error::other)?;
        md += &format!("\n![{title} against mass]({stem}.png)\n");
    }
    for (m, a, p, r) in &misprinted {
        md += &format!(
            "\nThe thesis's {a} angle at {m} mg is left out of the figure: its printed deviation {p:.2} % is {:.1} points from the {r:.2} % its printed angle gives, so the angle is misprinted.\n",
            (p - r).abs()
        );
    }
    Ok(md)
}

/// The angle-against-time figures and side views of each mass, and the objective history.
fn write_figures(out: &Path, res: &Results, obs: &[Observation]) -> Result<String, String> {
    let mut md = String::new();
    let mut details: Vec<&Detail> = res.details.iter().collect();
    details.sort_by(|a, b| a.mass_mg.total_cmp(&b.mass_mg));
    let missing: Vec<String> = res
        .fitted
        .iter()
        .chain(&res.held_out)
        .filter(|o| !details.iter().any(|d| d.mass_mg == o.mass_mg))
        .map(|o| format!("{} mg", o.mass_mg))
        .collect();
    if !details.is_empty() {
        md += "\n## Angles against time\n\nThe angles measured at every sample; the reported angle is the mean over the shaded window.\n";
        for d in &details {
            let m = d.mass_mg;
            let stem = format!("angles_vs_time_m{m}");
            let exp = obs
                .iter()
                .find(|e| e.mass_mg == m)
                .map(|e| (e.receding_deg, e.advancing_deg));
            plot::angle_vs_time(
                &out.join(&stem),
                &plot::AngleVsTime {
                    title: format!("Contact angles against time, {}D, {m} mg", d.dim),
                    detail: d,
                    experiment: exp,
                },
            )?;
            write_atomic(&out.join(format!("{stem}.csv")), &angles_csv(d))
                .map_err(|e| format!("{}: {e}", out.display()))?;
            md += &format!("\n![angles against time, {m} mg]({stem}.png)\n");
            if let Some(f) = &d.status_fit {
                md += &format!(
                    "\nStatus {}: centre-of-mass speed {:.2} mm/s down, 95 % interval [{:.2}, {:.2}] mm/s, fitted over {:.3}–{:.3} s.\n",
                    f.status,
                    f.speed_mm_s,
                    f.speed_ci95_mm_s[0],
                    f.speed_ci95_mm_s[1],
                    f.window_s[0],
                    f.window_s[1]
                );
            }
        }
        md += "\n## Side views at the end time\n\nThe particles of the measured section (in 3D the mid-plane slab), the wall (grey) and the tangents fitted at the contact points of the end state (the reported angles are time means, so they differ from these by up to their ±).\n";
        for d in &details {
            let m = d.mass_mg;
            let stem = format!("side_m{m}");
            if d.side.is_empty() {
                md += &format!("\nNo side view of {m} mg: no particles saved.\n");
                continue;
            }
            plot::side_view(
                &out.join(&stem),
                &plot::SideView {
                    title: format!("{}D, {m} mg, t = {:.3} s", d.dim, d.t_end_s),
                    detail: d,
                },
            )?;
            md += &format!("\n![side view, {m} mg]({stem}.png)\n");
            if d.receding.is_none() {
                md += &format!("\n(The end state of {m} mg could not be measured: no tangents.)\n");
            }
        }
    }
    if !missing.is_empty() {
        md += &format!(
            "\nNo angle-against-time or side-view data saved for {} (results of an older version).\n",
            missing.join(", ")
        );
    }
    if !res.objective.is_empty() {
        plot::objective_history(
            &out.join("objective"),
            &plot::ObjectiveHistory {
                title: format!("Calibration objective, {}D", res.dim),
                points: &res.objective,
            },
        )?;
        md +=
            "\n## Objective against evaluation\n\n![objective against evaluation](objective.png)\n";
    }
    Ok(md)
}

/// What the search read at its best point beside the fresh seeds' result: the difference is
/// the winner's curse plus the seeds' scatter.
fn search_table(search: &[SimOutcome], fresh: &[SimOutcome]) -> String {
    let f = |x: Option<f64>| x.map_or("—".into(), |v| format!("{v:.1}"));
    let mut md = "\n## The search's reading of the best point\n\nThe angles the search chose the point on (its own seeds), beside the fresh seeds' result above.\n\n| mass (mg) | θR search (°) | θR fresh (°) | θA search (°) | θA fresh (°) | status search | status fresh |\n|---|---|---|---|---|---|---|\n".to_string();
    for s in search {
        let r = fresh.iter().find(|o| o.mass_mg == s.mass_mg);
        let st = |o: Option<&SimOutcome>| {
            o.and_then(|o| o.status)
                .map_or("—".into(), |s| s.to_string())
        };
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            s.mass_mg,
            f(s.angles.receding_deg()),
            f(r.and_then(|o| o.angles.receding_deg())),
            f(s.angles.advancing_deg()),
            f(r.and_then(|o| o.angles.advancing_deg())),
            st(Some(s)),
            st(r)
        );
    }
    md
}

/// The plausible region: its table, the pairwise scatter of the evaluated points, and
/// `plausible.csv` (every point with its implausibility) for the figure's data.
fn plausible_section(out: &Path, dim: usize, p: &HistoryMatch) -> Result<String, String> {
    let names = ["s_ff", "s_fw", "s_fn", "c (m/s)"];
    let kept = p.points.iter().filter(|x| x.plausible).count();
    let mut md = format!(
        "\n## Plausible region\n\nA point is plausible when at every fitted mass both angles have implausibility |θ̄ − θ_exp| / √(σ²_exp + σ²_model + σ²_sim/n) < {} (σ_exp = {}°, σ_model = {} % of θ_exp, σ_sim the seeds' scatter), every status is right and no run blew up: {kept} of {} evaluated points{}.\n\n| parameter | low | high |\n|---|---|---|\n",
        p.cutoff,
        p.sigma_exp_deg,
        100.0 * p.model_fraction,
        p.points.len(),
        if p.none_plausible {
            "; none is, so the range below is that of the three least implausible"
        } else {
            ""
        }
    );
    for (k, n) in names.iter().enumerate() {
        md += &format!(
            "| {n} | {:.4e} | {:.4e} |\n",
            p.region_lo[k], p.region_hi[k]
        );
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["s_ff", "s_fw", "s_fn", "c", "implausibility", "plausible"])
        .expect("in-memory");
    for x in &p.points {
        let mut r: Vec<String> = x.params.iter().map(|v| format!("{v:.6e}")).collect();
        r.push(
            x.implausibility
                .map_or(String::new(), |i| format!("{i:.3}")),
        );
        r.push(x.plausible.to_string());
        w.write_record(&r).expect("in-memory");
    }
    write_atomic(
        &out.join("plausible.csv"),
        &w.into_inner().expect("in-memory"),
    )
    .map_err(|e| format!("{}: {e}", out.display()))?;
    let points: Vec<([f64; 4], Option<f64>, bool)> = p
        .points
        .iter()
        .map(|x| (x.params, x.implausibility, x.plausible))
        .collect();
    plot::plausible_pairs(
        &out.join("plausible"),
        &format!("Evaluated points by implausibility, {dim}D"),
        &points,
        p.cutoff,
    )?;
    md += "\nEvery evaluated point, pairwise: plausible points filled red, the others open blue and paler the more implausible (up to three cut-offs), crosses where a run blew up.\n\n![evaluated points, pairwise, coloured by implausibility](plausible.png)\n";
    Ok(md)
}

/// One mass's angles against time as CSV (t_s, θR, ±, θA, ±).
fn angles_csv(d: &Detail) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "t_s",
        "receding_deg",
        "receding_err_deg",
        "advancing_deg",
        "advancing_err_deg",
    ])
    .expect("in-memory");
    let o = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    for s in &d.series {
        w.write_record([
            format!("{:.6}", s.t_s),
            o(s.angles.receding_deg()),
            o(s.angles.receding_err_deg()),
            o(s.angles.advancing_deg()),
            o(s.angles.advancing_err_deg()),
        ])
        .expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}
