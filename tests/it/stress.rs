//! Stress classification on known cases.

use dropcal::stress::{self, StressRun};

fn run(dim: usize, sets: &[&str], dt_factor: Option<f64>) -> stress::StressOutcome {
    let r = StressRun {
        sweep: "test".into(),
        label: "test".into(),
        sets: sets.iter().map(|s| s.to_string()).collect(),
        dt_factor,
    };
    stress::run_one(&[], None, dim, &r)
}

#[test]
fn a_time_step_of_four_cfl_limits_is_unstable_with_its_cause_step_and_time() {
    let o = run(2, &["run.t_end=0.002"], Some(4.0));
    assert!(!o.stable);
    assert!((o.dt_over_cfl - 4.0).abs() < 1e-9);
    assert!(
        matches!(o.cause.as_deref(), Some("density") | Some("non-finite")),
        "{o:?}"
    );
    let (step, t) = (o.step.unwrap(), o.time_s.unwrap());
    assert!(
        step >= 1 && (t - step as f64 * o.dt_s).abs() < 1e-12,
        "{o:?}"
    );
}

#[test]
fn the_thesis_3d_strengths_read_as_si_forces_are_unstable_not_numbers() {
    let o = run(3, &["surface.s_unit=\"si\"", "run.t_end=0.001"], None);
    assert!(!o.stable, "{o:?}");
    assert_eq!(o.cause.as_deref(), Some("density"), "{o:?}");
    assert_eq!(o.step, Some(1));
    // the same strengths in the default reading are stable over the same time
    let ok = run(3, &["run.t_end=0.001"], None);
    assert!(ok.stable, "{ok:?}");
}

#[test]
fn a_quiet_run_without_gravity_keeps_its_kinetic_energy_bounded() {
    let o = run(2, &["fluid.g=0.0", "run.t_end=0.1"], None);
    assert!(o.stable, "{o:?}");
    let g = o.ke_growth.expect("judged on energy");
    assert!(g < stress::ENERGY_GROWTH, "kinetic energy grew {g}×");
}

#[test]
fn a_strength_far_too_large_is_reported_unstable() {
    let o = run(2, &["surface.s_ff=10.0", "run.t_end=0.002"], None);
    assert!(!o.stable && o.cause.is_some() && o.step.is_some(), "{o:?}");
}

#[test]
fn the_quick_sweep_writes_its_table_and_map() {
    let out = crate::cli::tmp("stress");
    let (code, stdout, err) =
        crate::cli::dropcal(&["stress", "--quick", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("| dt-c | c = 15 m/s, Δt = 4·CFL |"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("stress.csv")).unwrap();
    assert!(csv.starts_with("sweep,label,dim,mass_mg,c_m_s,dt_s,dt_over_cfl"));
    assert_eq!(csv.lines().count(), 1 + stress::plan(2, true).len());
    for f in ["stress.md", "stability_map.png", "stability_map.svg"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    let (code, _, err) = crate::cli::dropcal(&["stress", "--mass", "-3"]);
    assert_eq!(code, 2, "{err}");
    std::fs::remove_dir_all(&out).ok();
}
