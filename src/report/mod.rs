//! Tables like the thesis's 4.2–4.8 from plain result rows: angles as D°MM′ (decimal degrees in
//! the CSV), relative deviations, means, and the thesis's own numbers beside ours with every
//! printed deviation recomputed from its angles. Knows nothing of the solver.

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
    md += "\nFigures (angle against mass and time, side views) are not generated yet.\n";
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    Ok(md)
}
