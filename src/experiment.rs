//! The digitised experiment (Zhuang et al., via the thesis's tables 4.2–4.4): loading and
//! validating `data/experiment.csv`.

use crate::results::status::Status;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One measured droplet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub mass_mg: f64,
    /// receding angle θR (degrees)
    pub receding_deg: f64,
    /// advancing angle θA (degrees)
    pub advancing_deg: f64,
    pub status: Status,
}

/// Why the data file could not be used; names the file and line.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{path}: the header must have the columns mass_mg, receding_deg, advancing_deg and status"
    )]
    Header { path: String },
    #[error("{path}, line {line}: {msg}")]
    Row {
        path: String,
        line: u64,
        msg: String,
    },
}

/// Load the experiment CSV (columns `mass_mg`, `receding_deg`, `advancing_deg`, `status`; others
/// are ignored).
pub fn load(path: &Path) -> Result<Vec<Observation>, DataError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| DataError::Io {
        path: p.clone(),
        source: e,
    })?;
    let mut rdr = crate::output::csv_reader(&text);
    let header = rdr
        .headers()
        .map_err(|_| DataError::Header { path: p.clone() })?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(cm), Some(cr), Some(ca), Some(cs)) = (
        col("mass_mg"),
        col("receding_deg"),
        col("advancing_deg"),
        col("status"),
    ) else {
        return Err(DataError::Header { path: p });
    };
    let mut out: Vec<Observation> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| DataError::Row {
            path: p.clone(),
            line: e.position().map_or(0, |q| q.line()),
            msg: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |q| q.line());
        let row = |msg: String| DataError::Row {
            path: p.clone(),
            line,
            msg,
        };
        let num = |c: usize, name: &str| -> Result<f64, DataError> {
            let f = rec.get(c).unwrap_or("");
            f.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| row(format!("{name} `{f}` is not a number")))
        };
        let m = num(cm, "mass_mg")?;
        let r = num(cr, "receding_deg")?;
        let a = num(ca, "advancing_deg")?;
        if m <= 0.0 {
            return Err(row(format!("mass_mg must be positive (got {m})")));
        }
        for (n, v) in [("receding_deg", r), ("advancing_deg", a)] {
            if !(0.0..180.0).contains(&v) || v == 0.0 {
                return Err(row(format!("{n} must be in (0, 180) degrees (got {v})")));
            }
        }
        let status = match rec.get(cs).unwrap_or("") {
            "retent" => Status::Retent,
            "moving" => Status::Moving,
            s => return Err(row(format!("status must be retent or moving (got `{s}`)"))),
        };
        if out.iter().any(|o| o.mass_mg == m) {
            return Err(row(format!("mass {m} mg appears twice")));
        }
        out.push(Observation {
            mass_mg: m,
            receding_deg: r,
            advancing_deg: a,
            status,
        });
    }
    if out.is_empty() {
        return Err(DataError::Row {
            path: p,
            line: 1,
            msg: "no data rows".into(),
        });
    }
    Ok(out)
}

/// The experiment at `mass_mg`: the measured droplet, or between two measured masses the
/// angles interpolated linearly and the status they share (`Undecided` where they differ, so a
/// held-out mass between a retained and a moving droplet is not scored on its status). `None`
/// outside the measured range.
pub fn at(obs: &[Observation], mass_mg: f64) -> Option<Observation> {
    if let Some(o) = obs.iter().find(|o| o.mass_mg == mass_mg) {
        return Some(o.clone());
    }
    let below = obs
        .iter()
        .filter(|o| o.mass_mg < mass_mg)
        .max_by(|a, b| a.mass_mg.total_cmp(&b.mass_mg))?;
    let above = obs
        .iter()
        .filter(|o| o.mass_mg > mass_mg)
        .min_by(|a, b| a.mass_mg.total_cmp(&b.mass_mg))?;
    let t = (mass_mg - below.mass_mg) / (above.mass_mg - below.mass_mg);
    let lerp = |a: f64, b: f64| a + t * (b - a);
    Some(Observation {
        mass_mg,
        receding_deg: lerp(below.receding_deg, above.receding_deg),
        advancing_deg: lerp(below.advancing_deg, above.advancing_deg),
        status: if below.status == above.status {
            below.status
        } else {
            Status::Undecided
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn between_measured_masses_the_angles_interpolate_and_a_shared_status_carries() {
        let obs = load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/experiment.csv"
        )))
        .unwrap();
        let o = at(&obs, 12.5).unwrap();
        assert!((o.receding_deg - 0.5 * (68.6333 + 47.45)).abs() < 1e-9);
        assert!((o.advancing_deg - 0.5 * (79.6833 + 78.3167)).abs() < 1e-9);
        assert_eq!(o.status, Status::Retent);
        assert_eq!(at(&obs, 22.5).unwrap().status, Status::Undecided);
        assert_eq!(at(&obs, 27.5).unwrap().status, Status::Moving);
        assert_eq!(at(&obs, 20.0).unwrap(), obs[2]);
        assert!(at(&obs, 9.0).is_none() && at(&obs, 31.0).is_none());
    }

    #[test]
    fn the_shipped_data_loads_and_matches_the_spec() {
        let obs = load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/experiment.csv"
        )))
        .unwrap();
        assert_eq!(obs.len(), 5);
        assert_eq!(obs[0].mass_mg, 10.0);
        assert!((obs[0].receding_deg - (68.0 + 38.0 / 60.0)).abs() < 1e-3);
        assert!((obs[4].advancing_deg - (80.0 + 52.0 / 60.0)).abs() < 1e-3);
        assert_eq!(obs[3].status, Status::Moving);
        assert_eq!(obs[2].status, Status::Retent);
    }

    #[test]
    fn malformed_files_name_the_line() {
        let dir = std::env::temp_dir().join(format!("dropcal-exp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("e.csv");
        for (text, needle) in [
            ("mass,x\n1,2\n", "header"),
            (
                "mass_mg,receding_deg,advancing_deg,status\n10,60,70,retent\n15,abc,70,retent\n",
                "line 3",
            ),
            (
                "mass_mg,receding_deg,advancing_deg,status\n10,60,70,stuck\n",
                "retent or moving",
            ),
            (
                "mass_mg,receding_deg,advancing_deg,status\n10,60,70,retent\n10,60,70,retent\n",
                "twice",
            ),
            (
                "mass_mg,receding_deg,advancing_deg,status\n-1,60,70,retent\n",
                "positive",
            ),
        ] {
            std::fs::write(&f, text).unwrap();
            let e = load(&f).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
