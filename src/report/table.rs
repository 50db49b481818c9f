//! D°MM′ formatting, deviations, and the status / receding / advancing tables.

use super::thesis::ThesisRow;
use crate::calibrate::objective::deviation_pct;
use crate::experiment::Observation;
use crate::results::SimOutcome;

/// An angle in degrees as D°MM′, rounded to the nearest minute (59.99′ carries into the next
/// degree: 68.99999° is 69°00′).
pub fn dms(deg: f64) -> String {
    let total = (deg * 60.0).round() as i64;
    let (d, m) = (total.div_euclid(60), total.rem_euclid(60));
    format!("{d}°{m:02}′")
}

/// Parse D°MM′ (also D°MM' and plain decimal degrees).
pub fn parse_dms(s: &str) -> Option<f64> {
    let s = s.trim();
    if let Some((d, rest)) = s.split_once('°') {
        let m = rest.trim_end_matches(['′', '\'']).trim();
        let d: f64 = d.trim().parse().ok()?;
        let m: f64 = if m.is_empty() { 0.0 } else { m.parse().ok()? };
        (0.0..60.0).contains(&m).then_some(d + m / 60.0)
    } else {
        s.parse().ok()
    }
}

/// Which angle a table is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Angle {
    Receding,
    Advancing,
}

/// A finished table as Markdown and CSV.
pub struct Table {
    pub markdown: String,
    pub csv: String,
}

fn ours(o: &SimOutcome, a: Angle) -> Option<(f64, f64)> {
    o.angles
        .get(a == Angle::Receding)
        .map(|r| (r.deg, r.err_deg))
}

fn exp_of(e: &Observation, a: Angle) -> f64 {
    match a {
        Angle::Receding => e.receding_deg,
        Angle::Advancing => e.advancing_deg,
    }
}

/// Thesis tables 4.3/4.4 (2D) and 4.7/4.8 (3D): mass, experiment, ours ± uncertainty, our
/// deviation, the thesis's angle, its deviation recomputed and as printed, with a flag where
/// they disagree; the means last.
pub fn angle_table(
    a: Angle,
    outcomes: &[SimOutcome],
    obs: &[Observation],
    thesis: &[ThesisRow],
) -> Table {
    let name = if a == Angle::Receding {
        "Receding angle θR"
    } else {
        "Advancing angle θA"
    };
    let mut md = String::from(
        "| mass (mg) | experimental | this run | deviation % | thesis | thesis deviation % (recomputed) | printed | |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from(
        "mass_mg,experimental_deg,this_run_deg,this_run_err_deg,deviation_pct,thesis_deg,thesis_dev_recomputed_pct,thesis_dev_printed_pct,printed_disagrees\n",
    );
    let (mut ours_dev, mut thesis_dev) = (Vec::new(), Vec::new());
    for o in outcomes {
        let Some(e) = obs.iter().find(|e| e.mass_mg == o.mass_mg) else {
            continue;
        };
        let x = exp_of(e, a);
        let t = thesis.iter().find(|t| t.mass_mg == o.mass_mg);
        let (t_deg, t_printed) = match (t, a) {
            (Some(t), Angle::Receding) => (t.receding_deg, t.receding_dev_printed),
            (Some(t), Angle::Advancing) => (t.advancing_deg, t.advancing_dev_printed),
            (None, _) => (None, None),
        };
        let t_dev = t_deg.map(|v| deviation_pct(v, x));
        let flag = matches!((t_dev, t_printed), (Some(r), Some(p)) if (r - p).abs() > super::thesis::PRINT_TOLERANCE_PP);
        if let Some(d) = t_dev {
            thesis_dev.push(d);
        }
        let (ours_cell, dev_cell, ours_csv) = match ours(o, a) {
            Some((v, err)) => {
                let d = deviation_pct(v, x);
                ours_dev.push(d);
                (
                    format!("{} ± {:.1}°", dms(v), err),
                    format!("{d:.2}"),
                    format!("{v:.4},{err:.4},{d:.4}"),
                )
            }
            None => ("—".to_string(), "—".to_string(), ",,".to_string()),
        };
        let opt =
            |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_else(|| "—".into());
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            o.mass_mg,
            dms(x),
            ours_cell,
            dev_cell,
            opt(t_deg, &|v| dms(v)),
            opt(t_dev, &|v| format!("{v:.2}")),
            opt(t_printed, &|v| format!("{v:.2}")),
            if flag { "printed ≠ recomputed" } else { "" }
        );
        csv += &format!(
            "{},{x:.4},{ours_csv},{},{},{},{}\n",
            o.mass_mg,
            t_deg.map(|v| format!("{v:.4}")).unwrap_or_default(),
            t_dev.map(|v| format!("{v:.4}")).unwrap_or_default(),
            t_printed.map(|v| format!("{v:.2}")).unwrap_or_default(),
            flag
        );
    }
    let mean = |v: &[f64]| {
        if v.is_empty() {
            "—".to_string()
        } else {
            format!("{:.2}", v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    md += &format!(
        "| **mean** | | | **{}** | | **{}** | | |\n",
        mean(&ours_dev),
        mean(&thesis_dev)
    );
    Table {
        markdown: format!("### {name}\n\n{md}"),
        csv,
    }
}

/// Thesis tables 4.2/4.6: mass, experimental and numerical status, the thesis's status.
pub fn status_table(outcomes: &[SimOutcome], obs: &[Observation], thesis: &[ThesisRow]) -> Table {
    let mut md = String::from(
        "### Status\n\n| mass (mg) | experimental | this run | thesis |\n|---|---|---|---|\n",
    );
    let mut csv = String::from("mass_mg,experimental,this_run,thesis\n");
    for o in outcomes {
        let Some(e) = obs.iter().find(|e| e.mass_mg == o.mass_mg) else {
            continue;
        };
        let ours = o.status.map(|s| s.to_string()).unwrap_or_else(|| {
            if o.stable {
                "no status".into()
            } else {
                "unstable".into()
            }
        });
        let th = thesis
            .iter()
            .find(|t| t.mass_mg == o.mass_mg)
            .and_then(|t| t.status.clone())
            .unwrap_or_default();
        md += &format!("| {} | {} | {} | {} |\n", o.mass_mg, e.status, ours, th);
        csv += &format!("{},{},{},{}\n", o.mass_mg, e.status, ours, th);
    }
    Table { markdown: md, csv }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dms_rounds_to_the_minute_and_carries() {
        assert_eq!(dms(68.0 + 38.0 / 60.0), "68°38′");
        assert_eq!(dms(68.0 + 59.99 / 60.0), "69°00′");
        assert_eq!(dms(68.0 + 59.4 / 60.0), "68°59′");
        assert_eq!(dms(43.5), "43°30′");
        assert_eq!(dms(0.0), "0°00′");
        assert_eq!(parse_dms("68°38′"), Some(68.0 + 38.0 / 60.0));
        assert_eq!(parse_dms("51°00'"), Some(51.0));
        assert_eq!(parse_dms("12.5"), Some(12.5));
        assert_eq!(parse_dms("12°75′"), None);
        for d in [36.1667, 79.6833, 80.9333] {
            assert!((parse_dms(&dms(d)).unwrap() - d).abs() <= 0.5 / 60.0 + 1e-9);
        }
    }
}
