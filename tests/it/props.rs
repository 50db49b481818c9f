//! Property tests: random valid configurations never panic (a run may be unstable, which is a
//! result), and random invalid ones are rejected with an error naming the key, never a panic.

use dropcal::config::Config;
use dropcal::run::{self, RunOptions};
use proptest::prelude::*;

fn valid_sets() -> impl Strategy<Value = Vec<String>> {
    (
        (
            1.0f64..60.0,
            0.5f64..100.0,
            1e-8f64..1e-4,
            0.0f64..0.49,
            any::<u64>(),
        ),
        (
            -10.0f64..10.0,
            -10.0f64..10.0,
            -10.0f64..10.0,
            0.0f64..5.0,
            0.0f64..2.0,
        ),
        (
            1u32..=15,
            -100.0f64..100.0,
            0usize..3,
            0usize..2,
            0usize..2,
            any::<bool>(),
        ),
    )
        .prop_map(
            |((m, c, dt, j, seed), (sff, sfw, sfn, a, b), (gamma, g, unit, prof, rule, clamp))| {
                vec![
                    format!("scene.mass_mg={m:?}"),
                    format!("fluid.c={c:?}"),
                    format!("sph.dt={dt:?}"),
                    format!("scene.jitter={j:?}"),
                    format!("scene.seed={}", seed >> 12),
                    format!("surface.s_ff={sff:?}"),
                    format!("surface.s_fw={sfw:?}"),
                    format!("surface.s_fn={sfn:?}"),
                    format!("sph.alpha_visc={a:?}"),
                    format!("sph.beta_visc={b:?}"),
                    format!("fluid.gamma={gamma}"),
                    format!("fluid.g={g:?}"),
                    format!(
                        "surface.s_unit=\"{}\"",
                        ["si", "mm-mg-ms", "acceleration"][unit]
                    ),
                    format!("surface.profile=\"{}\"", ["thesis", "tartakovsky"][prof]),
                    format!("wall.wet_rule=\"{}\"", ["distance", "cell"][rule]),
                    format!("wall.clamp_negative_pressure={clamp}"),
                ]
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn random_valid_2d_configs_run_without_panicking(sets in valid_sets()) {
        let cfg = Config::resolve(Some(2), None, &sets);
        prop_assert!(cfg.is_ok(), "{sets:?}: {:?}", cfg.err());
        let cfg = cfg.unwrap();
        let opts = RunOptions { max_steps: Some(3), ..Default::default() };
        // Ok (stable or not) or an error; a panic fails the property
        if let Ok(r) = run::simulate::<2>(&cfg, &opts, &mut |_| {}) {
            prop_assert_eq!(r.summary.steps <= 3, true);
            if r.summary.stable {
                prop_assert!(r.sim.fluid.pos.iter().flatten().all(|x| x.is_finite()));
            }
        }
    }

    #[test]
    fn random_invalid_values_are_errors_naming_the_key(
        pick in 0usize..12,
        junk in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -1e6f64..-1e-9],
    ) {
        let j = if junk.is_nan() { "nan".to_string() } else if junk.is_infinite() { "inf".to_string() } else { format!("{junk:?}") };
        let (key, value) = [
            ("sph.h", j.clone()),
            ("sph.dt", j.clone()),
            ("fluid.c", j.clone()),
            ("fluid.rho0", j.clone()),
            ("scene.mass_mg", j.clone()),
            ("scene.jitter", j.clone()),
            ("run.t_end", j.clone()),
            ("run.max_compression", j.clone()),
            ("sph.cfl_sound", j.clone()),
            ("measure.slab_width_dx", j.clone()),
            ("fluid.gamma", "0".into()),
            ("scene.no_such_key", "1".into()),
        ][pick].clone();
        let r = Config::resolve(Some(3), None, &[format!("{key}={value}")]);
        prop_assert!(r.is_err(), "{key}={value} was accepted");
        let msg = r.unwrap_err().to_string();
        let leaf = key.rsplit('.').next().unwrap();
        prop_assert!(msg.contains(leaf), "{key}={value}: {msg}");
    }
}
