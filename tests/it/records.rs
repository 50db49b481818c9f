//! The committed result folders read back with the record types that write them.

use dropcal::report::load_results;
use dropcal::results::calibration::CalibrationSummary;
use std::path::{Path, PathBuf};

/// Every committed `summary.json` under `reports/` (the folders `report --from` takes;
/// `reports/runs/`, where the main job writes by default, is not committed).
fn committed_summaries() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "runs") {
                    walk(&p, out);
                }
            } else if p.file_name().is_some_and(|n| n == "summary.json") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("reports"),
        &mut out,
    );
    out.sort();
    out
}

#[test]
fn every_committed_calibration_reads_with_the_types_that_write_it() {
    let mut read = 0;
    for p in committed_summaries() {
        let text = std::fs::read_to_string(&p).unwrap();
        if !text.contains("\"best_outcomes\"") {
            continue;
        }
        let s = CalibrationSummary::read(&p).unwrap_or_else(|e| panic!("{e}"));
        let r = load_results(p.parent().unwrap()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.dim, s.dim);
        assert!(!r.fitted.is_empty(), "{}", p.display());
        // a summary with a fresh-seed result reports it; an older one its search's best
        match &s.fresh {
            Some(f) => assert_eq!(r.fitted, f.outcomes),
            None => assert_eq!(r.fitted, s.best_outcomes),
        }
        // what was read is what writing it again gives (no key lost or invented)
        let again: CalibrationSummary = serde_json::from_str(&s.to_json()).unwrap();
        assert_eq!(again.best_outcomes, s.best_outcomes, "{}", p.display());
        read += 1;
    }
    assert!(read >= 9, "only {read} committed calibrations found");
}
