//! `dropcal regress` against a baseline of a tiny 2D case.

use crate::cli::{dropcal, tmp};

/// A cases file with one tiny 2D case, a baseline path and a history path in a fresh folder.
fn setup(name: &str) -> (std::path::PathBuf, [String; 3]) {
    let dir = tmp(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("cases.toml"),
        "[[case]]\nname = \"tiny\"\ndim = 2\nmasses = [10]\nconfig = \"tiny.toml\"\n",
    )
    .unwrap();
    std::fs::write(dir.join("tiny.toml"), "[run]\nt_end = 0.002\n").unwrap();
    let p = |f: &str| dir.join(f).to_str().unwrap().to_string();
    (
        dir.clone(),
        [p("cases.toml"), p("baseline.json"), p("history.csv")],
    )
}

fn regress(paths: &[String; 3], extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "regress",
        "--cases",
        &paths[0],
        "--baseline",
        &paths[1],
        "--history",
        &paths[2],
    ];
    args.extend_from_slice(extra);
    dropcal(&args)
}

fn edit_baseline(path: &str, f: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

#[test]
fn a_baseline_round_trips_and_an_unchanged_one_passes() {
    let (dir, paths) = setup("reg-ok");
    // no baseline yet: an error, unless making one
    let (code, _, err) = regress(&paths, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot read the baseline"), "{err}");
    let (code, out, err) = regress(&paths, &["--update-baseline"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("baseline") && out.contains("updated: tiny"),
        "{out}"
    );
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&paths[1]).unwrap()).unwrap();
    assert_eq!(b["format"], 1);
    let m = &b["cases"][0]["masses"][0];
    assert_eq!(m["mass_mg"], 10.0);
    let dev = m["dev_receding_pct"].as_f64().expect("θR measured");
    let num = m["receding_deg"].as_f64().unwrap();
    assert!((dev - 100.0 * (num - 68.633333).abs() / 68.633333).abs() < 1e-3);
    let (code, out, err) = regress(&paths, &[]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("no regression"), "{out}");
    assert!(
        out.contains("| tiny | 10 | θR |") && out.contains("| same |"),
        "{out}"
    );
    let history = std::fs::read_to_string(&paths[2]).unwrap();
    assert_eq!(
        history.lines().count(),
        3,
        "header + one row per run: {history}"
    );
    assert!(history.starts_with("time_utc,commit,case,"));
    // the history's figure
    let (code, _, err) = dropcal(&[
        "report",
        "--history",
        &paths[2],
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::metadata(dir.join("history.png")).unwrap().len() > 0);
    assert!(std::fs::metadata(dir.join("history.svg")).unwrap().len() > 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_stricter_baseline_fails_with_the_worsened_row() {
    let (dir, paths) = setup("reg-fail");
    let (code, _, err) = regress(&paths, &["--update-baseline", "--no-history"]);
    assert_eq!(code, 0, "{err}");
    // a deviation 5 points better in the baseline than the code can do
    edit_baseline(&paths[1], |v| {
        let m = &mut v["cases"][0]["masses"][0];
        let d = m["dev_receding_pct"].as_f64().unwrap();
        m["dev_receding_pct"] = serde_json::json!(d - 5.0);
    });
    let (code, out, _) = regress(&paths, &["--no-history"]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("REGRESSION:") && out.contains("| +5.00 |") && out.contains("WORSE"),
        "{out}"
    );
    // within a tolerance of 6 points it passes
    let (code, out, _) = regress(&paths, &["--no-history", "--tolerance", "6"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("worse, within tolerance"), "{out}");
    // a flipped status fails whatever the tolerance
    edit_baseline(&paths[1], |v| {
        let m = &mut v["cases"][0]["masses"][0];
        let s = if m["status"] == "retent" {
            "moving"
        } else {
            "retent"
        };
        m["status"] = serde_json::json!(s);
    });
    let (code, out, _) = regress(&paths, &["--no-history", "--tolerance", "100"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("STATUS FLIPPED"), "{out}");
    // a baseline written before a configuration key existed still compares (the key at its
    // default is no change)
    edit_baseline(&paths[1], |v| {
        let c = v["cases"][0]["config"]
            .as_str()
            .unwrap()
            .replace("early_stop = false\n", "");
        assert!(!c.contains("early_stop"));
        v["cases"][0]["config"] = serde_json::json!(c);
    });
    let (code, out, _) = regress(&paths, &["--no-history", "--tolerance", "100"]);
    assert!(!out.contains("differs from its baseline"), "{out}");
    assert_eq!(code, 1, "still the flipped status: {out}");
    // a case whose configuration changed cannot be compared
    std::fs::write(dir.join("tiny.toml"), "[run]\nt_end = 0.0021\n").unwrap();
    let (code, out, _) = regress(&paths, &["--no-history", "--tolerance", "100"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("differs from its baseline"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_baselines_and_options_are_clear_errors() {
    let (dir, paths) = setup("reg-bad");
    for (text, msg) in [
        ("not json", "not JSON"),
        ("{\"format\": 99, \"cases\": []}", "format"),
        (
            "{\"format\": 1, \"cases\": [{\"name\": 3}]}",
            "malformed baseline",
        ),
    ] {
        std::fs::write(&paths[1], text).unwrap();
        let (code, _, err) = regress(&paths, &[]);
        assert_eq!(code, 2, "{text}: {err}");
        assert!(
            err.contains(msg) && err.lines().count() == 1,
            "{text}: {err}"
        );
        // a malformed baseline is not overwritten by --update-baseline either
        let (code, _, _) = regress(&paths, &["--update-baseline"]);
        assert_eq!(code, 2);
        assert_eq!(std::fs::read_to_string(&paths[1]).unwrap(), text);
    }
    let (code, _, err) = regress(&paths, &["--case", "nope"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown case `nope`") && err.contains("tiny"),
        "{err}"
    );
    let (code, _, err) = regress(&paths, &["--tolerance", "-1"]);
    assert_eq!(code, 2, "{err}");
    // a case of two masses whose configuration sets one particle count for both
    std::fs::write(
        &paths[0],
        "[[case]]\nname = \"tiny\"\ndim = 2\nmasses = [10, 30]\nconfig = \"tiny.toml\"\nset = [\"scene.n_particles=500\"]\n",
    )
    .unwrap();
    let (code, _, err) = regress(&paths, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("case `tiny` runs a drop of each mass (10, 30 mg)")
            && err.contains("scene.n_particles = 500"),
        "{err}"
    );
    std::fs::write(&paths[0], "[[case]]\nname = 1\n").unwrap();
    let (code, _, err) = regress(&paths, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("cases.toml"), "{err}");
    assert!(
        !std::path::Path::new(&paths[2]).exists(),
        "no history written"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The library job: make a baseline, then check against it, without the command line.
#[test]
fn the_regress_job_makes_a_baseline_and_passes_against_it() {
    let (dir, p) = setup("job");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let obs = dropcal::experiment::load(&root.join("data/experiment.csv")).unwrap();
    let mut job = dropcal::regress::RegressJob {
        cases_file: p[0].clone().into(),
        cases: vec![],
        baseline: p[1].clone().into(),
        tolerance_pp: 2.0,
        update_baseline: true,
        history: Some(p[2].clone().into()),
        obs,
    };
    let mut log = Vec::new();
    let made = dropcal::regress::run_job(&job, &mut |l| log.push(l.to_string())).unwrap();
    assert_eq!(made.updated, vec!["tiny".to_string()]);
    assert!(log[0].starts_with("case tiny: 2D"), "{log:?}");
    job.update_baseline = false;
    let r = dropcal::regress::run_job(&job, &mut |_| {}).unwrap();
    assert!(!r.failed && r.changed_config.is_empty(), "{}", r.markdown);
    assert_eq!(r.history_rows, 1);
    let angles = |r: &dropcal::regress::RegressReport| {
        let m = &r.results[0].masses[0];
        (m.angles, m.status)
    };
    assert_eq!(angles(&r), angles(&made), "deterministic");
    let lines = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert_eq!(lines.lines().count(), 3, "header and one row per run");
    job.tolerance_pp = -1.0;
    assert!(
        dropcal::regress::run_job(&job, &mut |_| {})
            .unwrap_err()
            .contains("--tolerance")
    );
}
