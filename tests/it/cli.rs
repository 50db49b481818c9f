use std::process::Command;

pub fn dropcal(args: &[&str]) -> (i32, String, String) {
    dropcal_env(args, &[])
}

/// [`dropcal`] with environment variables set.
pub fn dropcal_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dropcal"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("dropcal-cli-{name}-{}", std::process::id()))
}

/// A tiny 2D calibration (10 and 30 mg over 5 ms) into `out`, with `extra` options.
fn tiny_calibration<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "calibrate",
        "--dim",
        "2",
        "--masses",
        "10,30",
        "--set",
        "run.t_end=0.005",
        "--fresh-seeds",
        "1",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    args
}

/// Run a calibration that must succeed, simulating `run` and taking `stored` from the store.
fn calibrate_expecting(args: &[&str], run: usize, stored: usize) -> String {
    let (code, stdout, err) = dropcal(args);
    assert_eq!(code, 0, "{err}");
    let line = format!("{run} simulations run, {stored} taken from the store");
    assert!(stdout.contains(&line), "{stdout}");
    stdout
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_code_2_and_writes_nothing() {
    let out = tmp("bad");
    let o = out.to_str().unwrap();
    let one_count_calibration = tiny_calibration(o, &["--set", "scene.n_particles=500"]);
    let cases: &[(&[&str], &str)] = &[
        (
            &["simulate", "--dim", "2", "--mass", "-1", "--out", o],
            "scene.mass_mg",
        ),
        (
            &["simulate", "--dim", "2", "--mass", "0", "--out", o],
            "scene.mass_mg",
        ),
        (
            &["simulate", "--dim", "2", "--mass", "abc", "--out", o],
            "abc",
        ),
        (&["simulate", "--dim", "4", "--mass", "10", "--out", o], "4"),
        (
            &[
                "simulate",
                "--dim",
                "2",
                "--mass",
                "10",
                "--set",
                "sph.bogus=1",
                "--out",
                o,
            ],
            "unknown key `sph.bogus`",
        ),
        (
            &[
                "simulate", "--dim", "2", "--mass", "10", "--set", "sph.h", "--out", o,
            ],
            "key=value",
        ),
        (
            &[
                "simulate",
                "--dim",
                "2",
                "--mass",
                "10",
                "--config",
                "/nonexistent/c.toml",
                "--out",
                o,
            ],
            "cannot read config",
        ),
        (
            &[
                "simulate", "--dim", "2", "--mass", "10", "--bogus", "--out", o,
            ],
            "--bogus",
        ),
        (&["simulate", "--mass", "10", "--out", o], "--dim"),
        // one set particle count for a job's several masses
        (
            &one_count_calibration,
            "scene.n_particles = 500 gives every drop that count, and a calibration runs a drop of each mass (10, 30 mg)",
        ),
        (
            &[
                "stress",
                "--dim",
                "2",
                "--quick",
                "--set",
                "scene.n_particles=500",
                "--out",
                o,
            ],
            "the stress map's mass sweep runs a drop of each mass (10 mg, 60 mg)",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err) = dropcal(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

#[test]
fn a_short_simulation_writes_its_results() {
    let out = tmp("ok");
    let (code, stdout, err) = dropcal(&[
        "simulate",
        "--dim",
        "2",
        "--mass",
        "10",
        "--steps",
        "50",
        "--vtk-every",
        "25",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("50 steps"), "{stdout}");
    for f in [
        "config.toml",
        "summary.json",
        "timeseries.csv",
        "particles_final.csv",
        "vtk/step_000050.vtu",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_blow_up_exits_3_and_keeps_what_it_has() {
    let out = tmp("boom");
    let (code, _, err) = dropcal(&[
        "simulate",
        "--dim",
        "2",
        "--mass",
        "10",
        "--set",
        "sph.dt=1e-4",
        "--t-end",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("unstable at step"), "{err}");
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"stable\": false"));
    std::fs::remove_dir_all(&out).ok();
}

/// A 2D lattice cap of radius 20 spacings (Δ = 0.1 mm) on the wall x = 0, with a 90° angle
/// at both ends, plus a few wall rows that the reader must skip.
fn cap_csv(path: &std::path::Path) {
    let mut s = String::from("x,y,kind\n");
    let (d, r) = (1e-4, 20.0);
    for i in 0..25 {
        for k in -25..=25 {
            let (x, y) = (i as f64 + 0.5, k as f64 + 0.5);
            if x * x + y * y <= r * r {
                s += &format!("{},{},fluid\n", x * d, y * d);
            }
        }
    }
    for k in -30..30 {
        s += &format!("{},{},wall\n", -0.5 * d, k as f64 * d);
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn measure_reads_a_cap_and_prints_json() {
    let f = tmp("cap.csv");
    cap_csv(&f);
    let (code, out, err) = dropcal(&["measure", f.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for k in [
        "receding_deg",
        "advancing_deg",
        "receding_err_deg",
        "advancing_err_deg",
    ] {
        let v = j[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing: {out}"));
        assert!(v.is_finite());
    }
    for k in ["receding", "advancing"] {
        let a = j[format!("{k}_deg")].as_f64().unwrap();
        let e = j[format!("{k}_err_deg")].as_f64().unwrap();
        assert!((a - 90.0).abs() <= 2.0 * e + 2.0, "{k}: {a} ± {e}");
    }
    let (code, out, _) = dropcal(&["measure", f.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        out.contains("receding") && out.contains("advancing") && out.contains("contact length"),
        "{out}"
    );
    // several files are the frames of one reading; a frame of the other dimension is an error
    let fs = f.to_str().unwrap();
    let (code, out, err) = dropcal(&["measure", fs, fs, "--json"]);
    assert_eq!(code, 0, "{err}");
    let two: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(two["frames"], 2, "{out}");
    assert_eq!(two["method"], "drop-shape");
    let g = tmp("cap3.csv");
    std::fs::write(&g, "x,y,z\n1e-4,0,0\n").unwrap();
    let (code, _, err) = dropcal(&["measure", fs, g.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("a 3D file among 2D frames"), "{err}");
    std::fs::remove_file(&g).ok();
    std::fs::remove_file(&f).ok();
}

#[test]
fn measure_rejects_bad_files_with_exit_code_2() {
    let f = tmp("bad.csv");
    let cases: &[(&str, &str)] = &[
        ("a,b\n1,2\n", "malformed header"),
        ("x,y\n1e-4,abc\n", "line 2"),
        ("x,y\n1e-4,0\n2e-4,0\n", "too few particles"),
    ];
    for (content, needle) in cases {
        std::fs::write(&f, content).unwrap();
        let (code, _, err) = dropcal(&["measure", f.to_str().unwrap()]);
        assert_eq!(code, 2, "{content}: {err}");
        assert!(err.contains(needle), "{content}: {err}");
    }
    // a droplet far from the wall
    let mut far = String::from("x,y\n");
    for i in 0..10 {
        for k in 0..10 {
            far += &format!("{},{}\n", 0.01 + i as f64 * 1e-4, k as f64 * 1e-4);
        }
    }
    std::fs::write(&f, far).unwrap();
    let (code, _, err) = dropcal(&["measure", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("no particle is within"), "{err}");
    // a block away from the wall with one stray particle by it: the wall is within reach, but
    // no droplet meets it, and the message says which file and why
    let mut lonely = String::from("x,y\n");
    for i in 0..10 {
        for k in 0..10 {
            lonely += &format!("{},{}\n", 1.5e-3 + i as f64 * 1e-4, k as f64 * 1e-4);
        }
    }
    lonely += "0.5e-4,4.5e-4\n";
    std::fs::write(&f, lonely).unwrap();
    let (code, _, err) = dropcal(&["measure", f.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.csv")
            && err.contains("no droplet profile could be fitted")
            && err.contains("does not meet the wall"),
        "{err}"
    );
    // the circle reader keeps its own message for the same file
    let (code, _, err) = dropcal(&["measure", f.to_str().unwrap(), "--method", "circle"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = dropcal(&["measure", "/nonexistent/p.csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
    let (code, _, err) = dropcal(&["measure", "/nonexistent/p.csv", "--method", "tangent"]);
    assert_eq!(code, 2);
    assert!(err.contains("tangent"), "{err}");
    std::fs::remove_file(&f).ok();
}

#[test]
fn calibrate_rejects_bad_input_with_exit_code_2_and_writes_nothing() {
    let out = tmp("cal-bad");
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["calibrate", "--dim", "2", "--masses", "10,abc", "--out", o],
            "not a number",
        ),
        (
            &["calibrate", "--dim", "2", "--masses", "10,-5", "--out", o],
            "positive",
        ),
        (
            &["calibrate", "--dim", "2", "--masses", "10,10", "--out", o],
            "twice",
        ),
        (
            &["calibrate", "--dim", "2", "--masses", "12", "--out", o],
            "no experimental data",
        ),
        (
            &["calibrate", "--dim", "2", "--method", "simplex", "--out", o],
            "invalid value 'simplex' for '--method",
        ),
        (
            &["calibrate", "--dim", "2", "--budget", "0", "--out", o],
            "budget",
        ),
        (
            &[
                "calibrate",
                "--dim",
                "2",
                "--bounds",
                "s_fw=0.5:0.1",
                "--out",
                o,
            ],
            "s_fw",
        ),
        (
            &["calibrate", "--dim", "2", "--fix", "sigma=3", "--out", o],
            "unknown parameter",
        ),
        (
            &[
                "calibrate",
                "--dim",
                "2",
                "--data",
                "/nonexistent.csv",
                "--out",
                o,
            ],
            "cannot read",
        ),
        (
            &[
                "calibrate",
                "--dim",
                "2",
                "--masses",
                "10",
                "--holdout",
                "10",
                "--out",
                o,
            ],
            "held out",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err) = dropcal(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

#[test]
fn a_tiny_calibration_runs_and_resumes_from_its_store() {
    let out = tmp("cal-ok");
    let args = tiny_calibration(out.to_str().unwrap(), &["--budget", "2"]);
    // two evaluations of two masses, and both masses with one fresh seed
    calibrate_expecting(&args, 6, 0);
    for f in ["best.toml", "evaluations.csv", "summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let rows = std::fs::read_to_string(out.join("evaluations.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 3, "header and two evaluations");
    // best.toml is a simulate config
    let (code, _, err) = dropcal(&[
        "simulate",
        "--config",
        out.join("best.toml").to_str().unwrap(),
        "--mass",
        "10",
        "--steps",
        "5",
        "--out",
        out.join("sim").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // the same command again simulates nothing
    calibrate_expecting(&args, 0, 6);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn the_surrogate_method_runs_past_its_design_and_resumes_from_the_store() {
    let out = tmp("cal-kriging");
    // five design points (start + one step per parameter) and one surrogate proposal
    let args = tiny_calibration(
        out.to_str().unwrap(),
        &["--method", "kriging", "--budget", "6"],
    );
    calibrate_expecting(&args, 14, 0);
    let csv = std::fs::read_to_string(out.join("evaluations.csv")).unwrap();
    let params: Vec<String> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).take(4).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(params.len(), 6);
    let mut distinct = params.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        6,
        "the proposal repeats an evaluated point: {params:?}"
    );
    // the seeded proposal is the same again, so every simulation comes from the store
    calibrate_expecting(&args, 0, 14);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn several_seeds_simulate_each_mass_once_per_seed() {
    let out = tmp("cal-seeds");
    let o = out.to_str().unwrap();
    let args = tiny_calibration(o, &["--budget", "1", "--seeds", "2"]);
    calibrate_expecting(&args, 6, 0);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["jitter_seeds"], serde_json::json!([1, 2]));
    // the scatter is read from the two seeds' stored runs (no simulation of its own: 4 of
    // the 6 above are the search's, 2 the fresh seed's)
    let sc = &s["seed_scatter"];
    let r = sc["per_mass"][0]["receding_deg"].as_array().unwrap();
    assert_eq!(r.len(), 2);
    let var = |v: &[serde_json::Value]| {
        let x: Vec<f64> = v.iter().map(|x| x.as_f64().unwrap()).collect();
        (x[0] - x[1]).powi(2) / 2.0
    };
    let pooled =
        ((var(r) + var(sc["per_mass"][1]["receding_deg"].as_array().unwrap())) / 2.0).sqrt();
    assert!(
        (sc["sd_receding_deg"].as_f64().unwrap() - pooled).abs() < 1e-9,
        "{sc}"
    );
    let (one, all) = (
        &sc["floor_one_seed"]["objective"],
        &sc["floor_all_seeds"]["objective"],
    );
    assert!((one.as_f64().unwrap() / all.as_f64().unwrap() - 2f64.sqrt()).abs() < 1e-9);
    calibrate_expecting(&args, 0, 6);
    let (code, _, err) = dropcal(&["calibrate", "--dim", "2", "--seeds", "0", "--out", o]);
    assert_eq!(code, 2);
    assert!(err.contains("--seeds"), "{err}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn held_out_masses_are_simulated_at_the_best_parameters_and_reported_apart() {
    let out = tmp("cal-hold");
    let args = tiny_calibration(out.to_str().unwrap(), &["--holdout", "30", "--budget", "1"]);
    let (code, stdout, err) = dropcal(&args);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("held out [30.0] mg"), "{stdout}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["fitted_masses_mg"], serde_json::json!([10.0]));
    assert_eq!(s["holdout_outcomes"].as_array().unwrap().len(), 1);
    assert_eq!(s["holdout_outcomes"][0]["mass_mg"], 30.0);
    assert_eq!(s["best_outcomes"].as_array().unwrap().len(), 1);
    // the held-out run's time is its own, not inside the loop's
    let held_s = s["holdout_wall_time_s"].as_f64().unwrap();
    let sim_s = s["holdout_outcomes"][0]["wall_time_s"].as_f64().unwrap();
    assert!(held_s >= sim_s, "{held_s} < {sim_s}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn report_reads_a_simulation_folder_too() {
    let out = tmp("rep-sim");
    let o = out.to_str().unwrap();
    let (code, _, err) = dropcal(&[
        "simulate",
        "--dim",
        "2",
        "--mass",
        "10",
        "--set",
        "run.t_end=0.01",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = dropcal(&["report", "--from", o]);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    assert!(md.contains("| 10 |") && md.contains("side_m10.png"), "{md}");
    assert!(
        std::fs::metadata(out.join("report/angles_vs_time_m10.png"))
            .unwrap()
            .len()
            > 0
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn report_regenerates_identical_tables_and_rejects_folders_without_results() {
    let out = tmp("rep");
    let o = out.to_str().unwrap();
    let (code, _, err) = dropcal(&tiny_calibration(o, &["--holdout", "30", "--budget", "1"]));
    assert_eq!(code, 0, "{err}");
    let first = std::fs::read(out.join("report/report.md")).unwrap();
    let text = String::from_utf8_lossy(&first);
    assert!(text.contains("### Receding angle θR") && text.contains("Held-out masses"));
    assert!(text.contains("| 10 | 68°38′ |"), "{text}");
    for f in [
        "status.csv",
        "receding.csv",
        "advancing.csv",
        "holdout_receding.csv",
        "receding_vs_mass.png",
        "receding_vs_mass.svg",
        "advancing_vs_mass.png",
        "advancing_vs_mass.svg",
        "angles_vs_time_m10.png",
        "angles_vs_time_m10.svg",
        "angles_vs_time_m10.csv",
        "angles_vs_time_m30.png",
        "side_m10.png",
        "side_m10.svg",
        "side_m30.png",
        "objective.png",
        "objective.svg",
    ] {
        assert!(
            std::fs::metadata(out.join("report").join(f)).unwrap().len() > 0,
            "{f}"
        );
    }
    assert!(text.contains("![side view, 10 mg](side_m10.png)"), "{text}");
    let png = std::fs::read(out.join("report/receding_vs_mass.png")).unwrap();
    let side = std::fs::read(out.join("report/side_m30.svg")).unwrap();
    // from the saved results alone: without the store of simulations
    std::fs::remove_dir_all(out.join("store")).unwrap();
    let (code, _, err) = dropcal(&["report", "--from", o]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(out.join("report/report.md")).unwrap(),
        first,
        "regenerated report differs"
    );
    assert_eq!(
        std::fs::read(out.join("report/receding_vs_mass.png")).unwrap(),
        png,
        "regenerated figure differs"
    );
    assert_eq!(
        std::fs::read(out.join("report/side_m30.svg")).unwrap(),
        side,
        "regenerated side view differs"
    );
    let (code, _, err) = dropcal(&["report", "--from", "/nonexistent"]);
    assert_eq!(code, 2);
    assert!(err.contains("no results in"), "{err}");
    std::fs::write(out.join("summary.json"), "{\"dim\": 2}").unwrap();
    let (code, _, err) = dropcal(&["report", "--from", o]);
    assert_eq!(code, 2);
    assert!(err.contains("older format"), "{err}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_simulation_that_panics_is_named_and_the_same_command_resumes_from_the_store() {
    let out = tmp("panic");
    let _ = std::fs::remove_dir_all(&out);
    let o = out.to_str().unwrap();
    let args = tiny_calibration(o, &["--budget", "2", "--threads", "1"]);
    let run = Command::new(env!("CARGO_BIN_EXE_dropcal"))
        .args(&args)
        .env("DROPCAL_PANIC_ON", " 30 mg")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        err.contains("error: the simulation of 2D 30 mg, seed 1 (s_ff")
            && err.contains("panicked: DROPCAL_PANIC_ON matched"),
        "{err}"
    );
    // the first evaluation's 10 mg run finished (one thread: it ran before the 30 mg one) and
    // is not run again: 2 evaluations and 1 fresh seed at 2 masses, one of the 6 stored
    calibrate_expecting(&args, 5, 1);
    let _ = std::fs::remove_dir_all(&out);
}

/// The pair loops compiled for AVX2 ([`dropcal::sph::lanes`]) and for the SSE2 baseline give
/// the same particles to the bit: 3D at the thesis's numerics (quintic, cosine profile,
/// artificial viscosity), 2D on the wider-support base (Wendland, repulsive cores, fixed
/// wall core, laminar viscosity), 2D with the continuity density and δ-SPH, and the lane form
/// of the forces (AVX2 registers against its scalar twin) in 3D and 2D.
#[test]
fn the_wide_and_the_baseline_pair_loops_give_the_same_bits() {
    for (name, dim, config, t_end, extra) in [
        (
            "3d",
            "3",
            "data/hand-3d.toml",
            "0.002",
            "sph.lane_forces=false",
        ),
        (
            "2d",
            "2",
            "docs/physics/W3-core-pack-anneal-2d.toml",
            "0.01",
            "sph.lane_forces=false",
        ),
        (
            "2dc",
            "2",
            "docs/physics/W3-con-core-2d.toml",
            "0.005",
            "sph.lane_forces=false",
        ),
        (
            "3dl",
            "3",
            "data/hand-3d.toml",
            "0.002",
            "sph.lane_forces=true",
        ),
        (
            "2dl",
            "2",
            "data/thesis-2d.toml",
            "0.01",
            "sph.lane_forces=true",
        ),
    ] {
        let config = format!("{}/{config}", env!("CARGO_MANIFEST_DIR"));
        let run = |no_avx2: bool| {
            let out = tmp(&format!("lanes-{name}-{no_avx2}"));
            let _ = std::fs::remove_dir_all(&out);
            let mut cmd = Command::new(env!("CARGO_BIN_EXE_dropcal"));
            cmd.args([
                "simulate", "--dim", dim, "--mass", "10", "--config", &config,
            ])
            .args(["--set", &format!("run.t_end={t_end}"), "--threads", "1"])
            .args(["--set", extra])
            .arg("--out")
            .arg(&out);
            if no_avx2 {
                cmd.env("DROPCAL_NO_AVX2", "1");
            }
            let status = cmd.output().unwrap();
            assert!(status.status.success(), "{name}: {status:?}");
            let particles = std::fs::read(out.join("particles_final.csv")).unwrap();
            let _ = std::fs::remove_dir_all(&out);
            particles
        };
        assert!(run(false) == run(true), "{name}: the two widths differ");
    }
}
