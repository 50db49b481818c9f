//! The MPI farm (feature `mpi`): a calibration on two ranks gives what one process gives, and a
//! simulation that panics on a rank ends the job with its name, the finished ones kept in the
//! store for the same command to resume. Needs `mpirun` (OpenMPI) on the path.

use super::cli::{dropcal, tmp};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn mpirun(np: usize, args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut c = Command::new("mpirun");
    c.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "-np",
        &np.to_string(),
    ])
    .arg(env!("CARGO_BIN_EXE_dropcal"))
    .args(args);
    for (k, v) in env {
        // mpirun passes its environment to every rank
        c.env(k, v);
    }
    let out = c.output().expect("mpirun on the path");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A JSON record without the keys that hold wall times (the only values allowed to differ).
fn without_wall_times(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| !k.contains("wall_time"))
                .map(|(k, v)| (k, without_wall_times(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(without_wall_times).collect()),
        x => x,
    }
}

fn json(path: &Path) -> Value {
    without_wall_times(serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap())
}

/// evaluations.csv without its wall-time column.
fn evaluations(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("evaluations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

fn calibration(out: &str) -> Vec<&str> {
    vec![
        "calibrate",
        "--dim",
        "2",
        "--masses",
        "10,30",
        "--holdout",
        "12.5",
        "--set",
        "run.t_end=0.005",
        "--budget",
        "3",
        "--fresh-seeds",
        "2",
        "--threads",
        "1",
        "--out",
        out,
    ]
}

#[test]
fn a_calibration_on_two_ranks_gives_the_outputs_of_one_process() {
    let (one, two) = (tmp("mpi-one"), tmp("mpi-two"));
    for d in [&one, &two] {
        let _ = std::fs::remove_dir_all(d);
    }
    let (code, out1, err) = dropcal(&calibration(one.to_str().unwrap()));
    assert_eq!(code, 0, "{err}");
    let (code, out2, err) = mpirun(2, &calibration(two.to_str().unwrap()), &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        json(&one.join("summary.json")),
        json(&two.join("summary.json"))
    );
    assert_eq!(evaluations(&one), evaluations(&two));
    // every stored simulation, outcome and figure data, is the same
    let mut keys: Vec<_> = std::fs::read_dir(one.join("store"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    keys.sort();
    // 3 evaluations × 2 masses and 3 masses × 2 fresh seeds, each an outcome and its detail
    assert_eq!(keys.len(), (3 * 2 + 3 * 2) * 2);
    for k in &keys {
        let (a, b) = (one.join("store").join(k), two.join("store").join(k));
        assert_eq!(json(&a), json(&b), "{k:?}");
    }
    // and the closing lines but for the times
    let closing = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.contains("J "))
            .map(|l| l.to_string())
            .collect()
    };
    assert!(!closing(&out1).is_empty());
    assert_eq!(closing(&out1), closing(&out2));
    for d in [&one, &two] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_simulation_that_panics_on_a_rank_ends_the_job_named_and_the_same_command_resumes() {
    let dir = tmp("mpi-panic");
    let _ = std::fs::remove_dir_all(&dir);
    let args = calibration(dir.to_str().unwrap());
    // every 30 mg simulation panics, wherever it runs
    let (code, _, err) = mpirun(2, &args, &[("DROPCAL_PANIC_ON", " 30 mg")]);
    assert_ne!(code, 0, "{err}");
    assert!(
        err.contains("2D 30 mg, seed 1 (s_ff")
            && err.contains("panicked: DROPCAL_PANIC_ON matched"),
        "{err}"
    );
    assert!(err.contains("the same command resumes"), "{err}");
    // the 10 mg run of the first evaluation finished and is stored
    let stored = std::fs::read_dir(dir.join("store"))
        .map(|d| d.count())
        .unwrap_or(0);
    assert!(stored >= 2, "{stored} files in the store");
    // the same command, without the fault, takes it from the store
    let (code, out, err) = mpirun(2, &args, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("simulations run, 1 taken from the store"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
