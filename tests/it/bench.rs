//! `dropcal bench`: the convergence study's tables, its resumption and its bad input.

use crate::cli::{dropcal, dropcal_env, tmp};

fn study(o: &str) -> Vec<&str> {
    vec![
        "bench",
        "--dim",
        "2",
        "--convergence",
        "--seeds",
        "2",
        "--set",
        "run.t_end=0.003",
        "--set",
        "run.t_gravity=0.001",
        "--threads",
        "1",
        "--out",
        o,
    ]
}

/// A study that dies at its last run keeps the five that finished, and the same command then
/// runs only that one: with every seed-1 run set to panic, it still finishes.
#[test]
fn an_interrupted_convergence_study_resumes_with_what_finished() {
    let out = tmp("bench-resume");
    let _ = std::fs::remove_dir_all(&out);
    let o = out.to_str().unwrap();
    let (code, _, err) = dropcal_env(
        &study(o),
        &[("DROPCAL_PANIC_ON", "convergence ×0.5 Δx, seed Some(2)")],
    );
    assert_ne!(code, 0);
    assert!(
        err.contains("error: the bench point convergence ×0.5 Δx, seed Some(2) panicked"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(out.join("answers")).unwrap().count(), 5);
    let (code, stdout, err) = dropcal_env(&study(o), &[("DROPCAL_PANIC_ON", "seed Some(1)")]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("5 of 6 bench tasks answered before"), "{err}");
    assert!(
        stdout.contains("| Δx factor | fluid particles | seeds read |"),
        "{stdout}"
    );
    let rows = |f: &str| {
        std::fs::read_to_string(out.join(f))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    assert_eq!(rows("bench.csv"), 6);
    assert_eq!(rows("convergence.csv"), 3);
    // nothing left to run: the tables come back the same
    let (code, again, err) = dropcal_env(&study(o), &[("DROPCAL_PANIC_ON", "bench point")]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(again, stdout);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bench_refuses_bad_input_before_it_runs() {
    let out = tmp("bench-bad");
    let o = out.to_str().unwrap();
    let bad: [(&[&str], &str); 4] = [
        (&["--mass=-3"], "--mass"),
        (&["--convergence", "--seeds", "1"], "--seeds"),
        (&["--set", "sph.h=0"], "sph.h"),
        (&["--data", "/nonexistent.csv"], "/nonexistent.csv"),
    ];
    for (extra, needle) in bad {
        let mut args = vec!["bench", "--dim", "2", "--out", o];
        args.extend_from_slice(extra);
        let (code, _, err) = dropcal(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
