//! The thesis's own numerical results (`data/thesis_results.csv`), with every printed deviation
//! recomputed from the printed angles against the experiment.

use crate::calibrate::objective::deviation_pct;
use crate::experiment::Observation;
use std::path::Path;

/// A printed deviation (two decimals) that differs from the recomputed one by more than this
/// (percentage points) is flagged. Rounding the printed angles to the minute moves a deviation by
/// at most about 0.03 points at these angles.
pub const PRINT_TOLERANCE_PP: f64 = 0.05;

/// A printed deviation this far (percentage points) from the one its printed angle gives means the
/// angle itself is misprinted (3D θA at 20 mg: 43°30′ beside a printed 4.41 %); such an angle is
/// left out of the figures.
pub const MISPRINT_PP: f64 = 5.0;

/// One row of the thesis's results.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisRow {
    pub dim: usize,
    pub mass_mg: f64,
    pub receding_deg: Option<f64>,
    pub receding_dev_printed: Option<f64>,
    pub advancing_deg: Option<f64>,
    pub advancing_dev_printed: Option<f64>,
    pub status: Option<String>,
}

/// Load the thesis rows of dimension `dim`.
pub fn load(path: &Path, dim: usize) -> Result<Vec<ThesisRow>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut rdr = crate::output::csv_reader(&text);
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let bad = |what: &str| format!("{}, line {line}: bad {what}", path.display());
        let get = |i: usize| rec.get(i).unwrap_or("").trim();
        let opt_num = |i: usize, what: &str| -> Result<Option<f64>, String> {
            if get(i).is_empty() {
                Ok(None)
            } else {
                get(i).parse().map(Some).map_err(|_| bad(what))
            }
        };
        let opt_dms = |i: usize, what: &str| -> Result<Option<f64>, String> {
            if get(i).is_empty() {
                Ok(None)
            } else {
                super::table::parse_dms(get(i))
                    .map(Some)
                    .ok_or_else(|| bad(what))
            }
        };
        let d: usize = get(0).parse().map_err(|_| bad("dim"))?;
        if d != dim {
            continue;
        }
        out.push(ThesisRow {
            dim: d,
            mass_mg: get(1).parse().map_err(|_| bad("mass_mg"))?,
            receding_deg: opt_dms(2, "receding angle")?,
            receding_dev_printed: opt_num(3, "receding deviation")?,
            advancing_deg: opt_dms(4, "advancing angle")?,
            advancing_dev_printed: opt_num(5, "advancing deviation")?,
            status: (!get(6).is_empty()).then(|| get(6).to_string()),
        });
    }
    Ok(out)
}

/// Every printed deviation that does not follow from the printed angles: (mass, which angle,
/// printed %, recomputed %).
pub fn erratum_flags(
    rows: &[ThesisRow],
    obs: &[Observation],
) -> Vec<(f64, &'static str, f64, f64)> {
    let mut out = Vec::new();
    for r in rows {
        let Some(e) = obs.iter().find(|e| e.mass_mg == r.mass_mg) else {
            continue;
        };
        for (name, deg, printed, x) in [
            (
                "receding",
                r.receding_deg,
                r.receding_dev_printed,
                e.receding_deg,
            ),
            (
                "advancing",
                r.advancing_deg,
                r.advancing_dev_printed,
                e.advancing_deg,
            ),
        ] {
            if let (Some(d), Some(p)) = (deg, printed) {
                let re = deviation_pct(d, x);
                if (re - p).abs() > PRINT_TOLERANCE_PP {
                    out.push((r.mass_mg, name, p, re));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> (Vec<Observation>, Vec<ThesisRow>, Vec<ThesisRow>) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
        let obs = crate::experiment::load(&root.join("experiment.csv")).unwrap();
        let t2 = load(&root.join("thesis_results.csv"), 2).unwrap();
        let t3 = load(&root.join("thesis_results.csv"), 3).unwrap();
        (obs, t2, t3)
    }

    #[test]
    fn recomputed_deviations_match_hand_computed_rows() {
        let (obs, t2, t3) = data();
        // 2D 10 mg θR: |68°12′ − 68°38′| / 68°38′ = 26′ / 4118′ = 0.631 %
        let r = &t2[0];
        assert!(
            (deviation_pct(r.receding_deg.unwrap(), obs[0].receding_deg) - 100.0 * 26.0 / 4118.0)
                .abs()
                < 1e-3
        );
        // 3D 30 mg θA: 80°24′ against 80°52′: 28′ / 4852′ = 0.577 %, printed 0.58
        let r = t3.iter().find(|r| r.mass_mg == 30.0).unwrap();
        assert!(
            (deviation_pct(r.advancing_deg.unwrap(), obs[4].advancing_deg) - 100.0 * 28.0 / 4852.0)
                .abs()
                < 1e-3
        );
        assert_eq!(t3.len(), 9, "five masses plus the four extra ones");
    }

    #[test]
    fn the_known_errata_are_flagged() {
        let (obs, t2, t3) = data();
        let f3 = erratum_flags(&t3, &obs);
        // 3D θA at 20 mg, printed 43°30′ (a typo), deviation printed 4.41 %
        assert!(
            f3.iter()
                .any(|f| f.0 == 20.0 && f.1 == "advancing" && (f.3 - 46.25).abs() < 0.1),
            "{f3:?}"
        );
        let f2 = erratum_flags(&t2, &obs);
        // every flag is a real disagreement, and most rows agree
        for f in f2.iter().chain(&f3) {
            assert!((f.2 - f.3).abs() > PRINT_TOLERANCE_PP);
        }
        // by hand: 2D 30 mg θR |37°24′ − 36°10′| = 74′ of 2170′ = 3.41 %, printed 3.86: flagged;
        // 2D 10 mg θR 26′ of 4118′ = 0.631 %, printed 0.63: agrees
        assert!(f2.iter().any(|f| f.0 == 30.0
            && f.1 == "receding"
            && (f.3 - 100.0 * 74.0 / 2170.0).abs() < 1e-3));
        assert!(!f2.iter().any(|f| f.0 == 10.0 && f.1 == "receding"));
    }
}
