//! One contact-angle reading with its uncertainty, and a droplet's pair of them: the type every
//! record, window mean and deviation works with.

use serde::{Deserialize, Serialize};

/// An angle through the liquid and its standard uncertainty (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    pub deg: f64,
    pub err_deg: f64,
}

impl Reading {
    pub fn new(deg: f64, err_deg: f64) -> Self {
        Reading { deg, err_deg }
    }
}

/// A droplet's receding (upper contact) and advancing (lower contact) readings, each absent
/// when it could not be read.
///
/// On disk, inside the record that holds it (`#[serde(flatten)]`), it is four flat keys
/// `receding_deg`, `receding_err_deg`, `advancing_deg`, `advancing_err_deg` (null when absent),
/// so JSON records keep the layout they always had and older files read. An angle whose
/// uncertainty is missing reads with an uncertainty of 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "FlatReadings", into = "FlatReadings")]
pub struct Readings {
    pub receding: Option<Reading>,
    pub advancing: Option<Reading>,
}

impl Readings {
    pub fn new(receding: Option<Reading>, advancing: Option<Reading>) -> Self {
        Readings {
            receding,
            advancing,
        }
    }

    /// The receding reading for `receding`, else the advancing one.
    pub fn get(&self, receding: bool) -> Option<Reading> {
        if receding {
            self.receding
        } else {
            self.advancing
        }
    }

    pub fn receding_deg(&self) -> Option<f64> {
        self.receding.map(|r| r.deg)
    }

    pub fn advancing_deg(&self) -> Option<f64> {
        self.advancing.map(|r| r.deg)
    }

    pub fn receding_err_deg(&self) -> Option<f64> {
        self.receding.map(|r| r.err_deg)
    }

    pub fn advancing_err_deg(&self) -> Option<f64> {
        self.advancing.map(|r| r.err_deg)
    }

    /// Both angles read.
    pub fn both(&self) -> Option<(Reading, Reading)> {
        self.receding.zip(self.advancing)
    }
}

/// The on-disk layout of [`Readings`].
#[derive(Clone, Copy, Serialize, Deserialize)]
struct FlatReadings {
    #[serde(default)]
    receding_deg: Option<f64>,
    #[serde(default)]
    receding_err_deg: Option<f64>,
    #[serde(default)]
    advancing_deg: Option<f64>,
    #[serde(default)]
    advancing_err_deg: Option<f64>,
}

impl From<FlatReadings> for Readings {
    fn from(f: FlatReadings) -> Self {
        let one = |d: Option<f64>, e: Option<f64>| d.map(|d| Reading::new(d, e.unwrap_or(0.0)));
        Readings {
            receding: one(f.receding_deg, f.receding_err_deg),
            advancing: one(f.advancing_deg, f.advancing_err_deg),
        }
    }
}

impl From<Readings> for FlatReadings {
    fn from(r: Readings) -> Self {
        FlatReadings {
            receding_deg: r.receding.map(|x| x.deg),
            receding_err_deg: r.receding.map(|x| x.err_deg),
            advancing_deg: r.advancing.map(|x| x.deg),
            advancing_err_deg: r.advancing.map(|x| x.err_deg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Row {
        mass_mg: f64,
        #[serde(flatten)]
        angles: Readings,
        seed: u64,
    }

    #[test]
    fn readings_are_four_flat_keys_inside_their_record() {
        let row = Row {
            mass_mg: 10.0,
            angles: Readings::new(Some(Reading::new(50.5, 1.25)), None),
            seed: 3,
        };
        let text = serde_json::to_string(&row).unwrap();
        assert_eq!(
            text,
            r#"{"mass_mg":10.0,"receding_deg":50.5,"receding_err_deg":1.25,"advancing_deg":null,"advancing_err_deg":null,"seed":3}"#
        );
        assert_eq!(serde_json::from_str::<Row>(&text).unwrap(), row);
    }

    #[test]
    fn an_older_record_without_uncertainties_reads_them_as_zero() {
        let r: Row =
            serde_json::from_str(r#"{"mass_mg":20,"advancing_deg":70.0,"seed":1}"#).unwrap();
        assert_eq!(r.angles.receding, None);
        assert_eq!(r.angles.advancing, Some(Reading::new(70.0, 0.0)));
    }
}
