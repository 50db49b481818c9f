//! Finished simulations on disk, keyed by everything that determines them: the resolved
//! configuration (which holds the dimension, the mass and every parameter) and the code
//! version. Each entry is written atomically, so an interrupted calibration loses nothing and a
//! rerun of the same command re-simulates nothing that finished.

use crate::config::Config;
use crate::output::write_atomic;
use crate::results::Detail;
use crate::results::SimOutcome;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One stored simulation: the code and configuration that made it, and its outcome.
#[derive(Serialize, Deserialize)]
struct Entry {
    version: String,
    /// the sources' hash (`crate::SOURCE_HASH`)
    source: String,
    /// the resolved configuration (`Config::to_toml`)
    config: String,
    outcome: SimOutcome,
}

/// A folder of finished simulations.
#[derive(Clone, Debug)]
pub struct Store {
    dir: PathBuf,
}

pub use crate::fnv::fnv1a;

/// The store key of `cfg` under a code `version` and `source` hash.
fn key_of(version: &str, source: &str, cfg: &Config) -> String {
    let text = format!("dropcal {version} {source}\n{}", cfg.to_toml());
    format!("{:016x}", fnv1a(text.as_bytes()))
}

impl Store {
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The key of a configuration under this code: its version and its sources' hash.
    pub fn key(cfg: &Config) -> String {
        key_of(crate::VERSION, crate::SOURCE_HASH, cfg)
    }

    fn path(&self, cfg: &Config) -> PathBuf {
        self.dir.join(format!("{}.json", Self::key(cfg)))
    }

    /// The stored outcome of this configuration, if it finished before (and the stored config is
    /// the same, guarding against a hash collision).
    pub fn get(&self, cfg: &Config) -> Option<SimOutcome> {
        let text = std::fs::read_to_string(self.path(cfg)).ok()?;
        let e: Entry = serde_json::from_str(&text).ok()?;
        (e.config == cfg.to_toml()).then_some(e.outcome)
    }

    pub fn put(&self, cfg: &Config, outcome: &SimOutcome) -> std::io::Result<()> {
        let e = Entry {
            version: crate::VERSION.to_string(),
            source: crate::SOURCE_HASH.to_string(),
            config: cfg.to_toml(),
            outcome: outcome.clone(),
        };
        // through a JSON value: its keys sorted at every level
        let v = serde_json::to_value(&e).expect("serialises");
        write_atomic(
            &self.path(cfg),
            serde_json::to_string_pretty(&v)
                .expect("serialises")
                .as_bytes(),
        )
    }

    fn detail_path(&self, cfg: &Config) -> PathBuf {
        self.dir.join(format!("{}.detail.json", Self::key(cfg)))
    }

    /// The figures' data of a stored simulation (written before its outcome, so a stored
    /// outcome always has it unless the disk failed in between).
    pub fn get_detail(&self, cfg: &Config) -> Option<Detail> {
        let text = std::fs::read_to_string(self.detail_path(cfg)).ok()?;
        serde_json::from_str(&text).ok()
    }

    pub fn put_detail(&self, cfg: &Config, detail: &Detail) -> std::io::Result<()> {
        write_atomic(
            &self.detail_path(cfg),
            serde_json::to_string(detail)
                .expect("serialises")
                .as_bytes(),
        )
    }

    /// Number of stored simulations.
    pub fn len(&self) -> usize {
        std::fs::read_dir(&self.dir)
            .map(|d| {
                d.filter(|e| {
                    e.as_ref().is_ok_and(|e| {
                        e.file_name().to_string_lossy().ends_with(".json")
                            && !e.file_name().to_string_lossy().ends_with(".detail.json")
                    })
                })
                .count()
            })
            .unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_follows_the_sources_the_version_and_the_config() {
        let cfg = Config::defaults(3).unwrap();
        let k = key_of("0.1.0+abc", "0000000000000001", &cfg);
        assert_eq!(k, key_of("0.1.0+abc", "0000000000000001", &cfg));
        // the same commit with other sources (an edited tree) is another key
        assert_ne!(k, key_of("0.1.0+abc", "0000000000000002", &cfg));
        assert_ne!(k, key_of("0.1.0+abd", "0000000000000001", &cfg));
        let mut other = cfg.clone();
        other.surface.s_fw *= 1.0 + 1e-12;
        assert_ne!(k, key_of("0.1.0+abc", "0000000000000001", &other));
        assert_eq!(crate::SOURCE_HASH.len(), 16);
        assert_eq!(
            Store::key(&cfg),
            key_of(crate::VERSION, crate::SOURCE_HASH, &cfg)
        );
    }
}
