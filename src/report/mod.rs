//! Tables like the thesis's 4.2–4.8 from plain result rows: angles as D°MM′ (decimal degrees in
//! the CSV), relative deviations, means, and the thesis's own numbers beside ours with every
//! printed deviation recomputed from its angles. Knows nothing of the solver.

pub mod plot;
pub mod table;
pub mod thesis;

use crate::calibrate::objective::SimOutcome;
use crate::experiment::Observation;
use crate::output::write_atomic;
use std::path::Path;
use table::{Angle, angle_table, status_table};
use thesis::{ThesisRow, erratum_flags};

/// Write the status, receding and advancing tables (Markdown in `report.md`, one CSV each) and
/// the thesis's errata into `out`; returns the Markdown. Held-out masses get tables of their own.
pub fn write_tables(
    out: &Path,
    dim: usize,
    fitted: &[SimOutcome],
    held_out: &[SimOutcome],
    obs: &[Observation],
    thesis: &[ThesisRow],
) -> std::io::Result<String> {
    std::fs::create_dir_all(out)?;
    let mut md = format!(
        "# dropcal report, {dim}D\n\nAngles as D°MM′ (decimal degrees in the CSV files); deviation = |num − exp| / exp; \
         the thesis's deviations recomputed from its printed angles.\n\n## Fitted masses\n\n"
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
        let pick = |o: &SimOutcome| match angle {
            Angle::Receding => o.receding_deg.map(|v| (o.mass_mg, v, o.receding_err_deg)),
            Angle::Advancing => o.advancing_deg.map(|v| (o.mass_mg, v, o.advancing_err_deg)),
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
    md += "\nFigures of angle against time and side views are not generated yet.\n";
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    Ok(md)
}
