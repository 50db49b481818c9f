use std::process::Command;

fn dropcal(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dropcal"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("dropcal-cli-{name}-{}", std::process::id()))
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_code_2_and_writes_nothing() {
    let out = tmp("bad");
    let o = out.to_str().unwrap();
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
