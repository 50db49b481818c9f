//! Physical checks on small, fast cases, and that a broken input fails them.

use dropcal::config::Config;
use dropcal::validate;

/// A committed configuration file of the repository (path relative to its root) in `dim`
/// dimensions, with `--set` overrides.
fn committed(dim: usize, file: &str, sets: &[String]) -> Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    Config::resolve(Some(dim), Some(&path), sets).unwrap()
}

/// The hand-found 3D set (c = 12 m/s), as `data/hand-3d.toml`.
fn hand_3d(extra: &[&str]) -> Config {
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    committed(3, "data/hand-3d.toml", &sets)
}

#[test]
fn laplace_drops_give_a_surface_tension_near_the_mean_field_one_and_none_without_cohesion() {
    let cfg = hand_3d(&[]);
    let l = validate::laplace(&cfg, &[5.0, 10.0, 20.0], 0.01, None).unwrap();
    eprintln!("{l:#?}");
    assert!(l.drops.iter().all(|d| d.stable));
    // smaller drops, higher pressure
    assert!(l.drops[0].p_mech_pa > l.drops[2].p_mech_pa);
    for s in [l.mech.sigma, l.eos.sigma] {
        assert!(
            (0.6..1.4).contains(&(s / l.sigma_kb)),
            "σ = {s} vs mean field {}",
            l.sigma_kb
        );
    }
    // the energy route: each drop's surface energy, about 0.62–0.64 of the mean field for these
    // 3D drops (measured 0.618 / 0.634 / 0.639; docs/physics.md, finding 15), the row's value
    // the largest drop's
    for (d, want) in l.drops.iter().zip([0.618, 0.634, 0.639]) {
        let got = d.sigma_energy / l.sigma_kb;
        assert!(
            (got - want).abs() < 0.015,
            "{} mg: σ_E {got} of the mean field",
            d.mass_mg
        );
    }
    assert_eq!(l.sigma_energy, l.drops[2].sigma_energy);
    // the pressure tensor's route, ∫(P_N − P_T) dV / S: these drops, 0.01 s after a packed
    // start with no thermostat (the cold glass of finding 20), carry only 0.19–0.25 of the
    // mean field across their surface on the contour (measured 0.246 / 0.188 / 0.206; with
    // the pairs' shares at their ends 0.216 / 0.153 / 0.179) while their centre pressures'
    // slope reads 0.84 of it: a drop not yet in balance, which the row shows
    for (d, contour, ends) in l
        .drops
        .iter()
        .zip([0.246, 0.188, 0.206])
        .zip([0.216, 0.153, 0.179])
        .map(|((d, c), e)| (d, c, e))
    {
        let got = d.sigma_virial_contour / l.sigma_kb;
        assert!(
            (got - contour).abs() < 0.01 && d.sigma_virial_contour_se > 0.0,
            "{} mg: σ_V {got} of the mean field ± {}",
            d.mass_mg,
            d.sigma_virial_contour_se
        );
        let got = d.sigma_virial / l.sigma_kb;
        assert!(
            (got - ends).abs() < 0.01,
            "{} mg: σ_V at the ends {got}",
            d.mass_mg
        );
    }
    assert_eq!(l.sigma_virial, l.drops[2].sigma_virial_contour);
    // the same tensor's account of the centre, P_N(R/2) = 2∫(P_N − P_T)/r dr outside R/2, is
    // 0.51 / 0.82 / 1.41 of the centre's P_mech on the contour (measured; at the ends 1.18 /
    // 1.82 / 1.50): out of mechanical balance, which the balance row fails (the thermostatted
    // drops read 0.96–1.01; findings 30, 35)
    for (d, contour, ends) in l
        .drops
        .iter()
        .zip([0.513, 0.817, 1.414])
        .zip([1.180, 1.819, 1.496])
        .map(|((d, c), e)| (d, c, e))
    {
        let got = d.p_normal_contour_pa / d.p_mech_pa;
        assert!(
            (got - contour).abs() < 0.02 && d.p_normal_contour_se_pa > 0.0,
            "{} mg: P_N(R/2) / P_mech {got}",
            d.mass_mg
        );
        let got = d.p_normal_pa / d.p_mech_pa;
        assert!(
            (got - ends).abs() < 0.02,
            "{} mg: at the ends {got}",
            d.mass_mg
        );
    }
    let balance = validate::laplace_checks(&l, 3)
        .into_iter()
        .find(|c| c.check.starts_with("mechanical balance"))
        .expect("the balance row");
    assert!((balance.ratio - 1.414).abs() < 0.02, "{balance:?}");
    assert_eq!(balance.verdict, validate::Verdict::Warn, "{balance:?}");
    // the line against the surface of tension 1/(R − δ): these unbalanced drops' tension
    // radii on the contour put δ at −1.26Δx, outside R (measured −1.257), and the slope at
    // 1.20 of the mean field (measured 1.204; against 1/R 0.843), a row of its own
    let depth = l.tension_depth_m / l.dx_m;
    assert!((depth + 1.257).abs() < 0.02, "δ {depth}Δx");
    let st = l.mech_st.sigma / l.sigma_kb;
    assert!(
        (st - 1.204).abs() < 0.02 && l.mech_st.sigma_se > 0.0,
        "{st}"
    );
    assert!(
        validate::laplace_checks(&l, 3)
            .iter()
            .any(|c| c.check.contains("surface of tension") && c.ratio == st),
        "the surface-of-tension row"
    );
    // 200 samples of the run's second half, each mean with its standard error, and the
    // kinetic part of the mechanical pressure (the start's motion; no thermostat)
    for d in &l.drops {
        assert!((199..=201).contains(&d.samples), "{} samples", d.samples);
        assert!(d.p_mech_se_pa > 0.0 && d.p_eos_se_pa > 0.0, "{d:?}");
        assert!(
            d.p_kin_pa >= 0.0 && d.p_kin_pa < 0.1 * d.p_mech_pa.abs(),
            "{d:?}"
        );
    }
    assert!(l.mech.sigma_se > 0.0 && l.mech.sigma_se.is_finite());
    // the three cold drops lie off their line by √49 = 7 of their sampling errors (measured
    // χ²_ν 49.2): each drop keeps a pressure of its own that the samples do not average out
    assert!((l.mech.chi2_nu - 49.2).abs() < 2.0, "{}", l.mech.chi2_nu);
    let broken = hand_3d(&["surface.s_ff=0.0"]);
    let b = validate::laplace(&broken, &[5.0, 10.0, 20.0], 0.01, None).unwrap();
    eprintln!("{b:#?}");
    assert_eq!(b.sigma_kb, 0.0);
    assert!(
        b.drops
            .iter()
            .all(|d| d.sigma_energy.abs() < 1e-4 * l.sigma_energy),
        "without cohesion the surface holds no energy"
    );
    assert!(
        b.sigma_virial.abs() < 0.02 * l.sigma_energy,
        "without cohesion the surface carries no tension: σ_V {}",
        b.sigma_virial
    );
    assert!(
        b.mech.sigma.abs() < 0.2 * l.mech.sigma,
        "without cohesion σ_eff = {} (with: {})",
        b.mech.sigma,
        l.mech.sigma
    );
}

#[test]
fn a_kicked_free_drop_oscillates_and_one_without_cohesion_does_not() {
    let cfg = hand_3d(&[]);
    let r = validate::rayleigh(&cfg, 10.0, 0.01, 0.02, 30.0, 0.0).unwrap();
    let fit = r.fit.expect("a damped cosine fits");
    // measured: 3.3 periods, residual 4 % of the amplitude
    assert!(
        r.omega0.is_finite() && fit.periods >= 3.0 && fit.rel_rms < 0.08,
        "{fit:?}"
    );
    // against Rayleigh's ω₀ with the mean-field σ (measured 1.81×: the thesis numerics'
    // free surface is an elastic skin, docs/physics.md)
    let pred = validate::rayleigh_omega(3, 0.118, 1000.0, r.radius_m);
    assert!(
        (r.omega0 / pred) > 1.5 && (r.omega0 / pred) < 2.2,
        "{} vs {pred}",
        r.omega0
    );
    // without cohesion the drop creeps apart: no period to read (measured 0.04 of one)
    let broken = hand_3d(&["surface.s_ff=0.0"]);
    let b = validate::rayleigh(&broken, 10.0, 0.01, 0.02, 30.0, 0.0).unwrap();
    assert!(
        !b.omega0.is_finite() && b.fit.is_none_or(|f| f.periods < 0.25),
        "no restoring force, yet ω₀ = {} ({:?})",
        b.omega0,
        b.fit
    );
}

/// More adhesion, a smaller angle: without gravity, s_fw = s_fn = 0.7 s_ff must read a
/// clearly smaller angle than 0.3 s_ff (measured with the drop-shape reader after 0.02 s:
/// 126.9° and 114.9°; Young's relation says 113.6° and 66.4°, so the response is too weak, a
/// physics finding, see docs/measurement.md). An angle that ignores adhesion fails this.
#[test]
fn more_adhesion_gives_a_smaller_equilibrium_angle() {
    let cfg = hand_3d(&[]);
    let e = validate::equilibrium(&cfg, 10.0, &[0.3, 0.7], 0.02);
    assert!(e.iter().all(|x| x.stable), "{e:?}");
    let fall = e[0].measured_deg - e[1].measured_deg;
    assert!(fall > 6.0, "θ(0.3) − θ(0.7) = {fall}°: {e:?}");
    // and both read within the window's reach of what they read now (a change of the
    // reader or the physics shows here)
    assert!((e[0].measured_deg - 126.9).abs() < 3.0, "{e:?}");
    assert!((e[1].measured_deg - 114.9).abs() < 3.0, "{e:?}");
}

/// `docs/physics/W3-core40-thermostat-c14.toml` is the equilibrium study's cell: its base file
/// with the study's nine `--set`s, and the configuration that study's folder was run from.
#[test]
fn the_cell_file_is_the_studys_base_with_its_sets() {
    let sets: Vec<String> = [
        "surface.core_ff=0.4",
        "surface.core_fw=0.4",
        "surface.s_ff=0.002633294",
        "surface.s_fw=0.002369965",
        "surface.s_fn=0.001316647",
        "sph.nu=1e-8",
        "sph.thermostat_v=0.18",
        "sph.thermostat_rate=100",
        "fluid.c=14",
    ]
    .map(String::from)
    .to_vec();
    let cell = committed(3, "docs/physics/W3-core40-thermostat-c14.toml", &[]);
    assert_eq!(
        cell,
        committed(3, "docs/physics/W3-core-pack-anneal-bd.toml", &sets)
    );
    let saved = "reports/equilibrium-resolution-w3core40-3d/10mg-seed1/config.toml";
    assert_eq!(cell, committed(3, saved, &[]));
}

/// A liquid with a wettability: the packed cap start of `docs/physics/Q2-sum-lam6-pack.toml`
/// begun 25° above and below Young's angle at s_fw = s_fn = 0.7 s_ff stops on either side of
/// Young's 66.4°: the advancing run above it, the receding run below it, so Young's angle lies
/// in the hysteresis window; the drop's angle answers to its adhesion, not to its start alone.
#[test]
fn a_packed_drop_brackets_youngs_angle_from_both_sides() {
    let cfg = committed(3, "docs/physics/Q2-sum-lam6-pack.toml", &[]);
    let e = validate::equilibrium(&cfg, 10.0, &[0.7], 0.02);
    let (above, below) = (e[0].from_above_deg.unwrap(), e[0].from_below_deg.unwrap());
    let young = e[0].predicted_deg;
    assert!(above > young + 3.0 && below < young - 3.0, "{e:?}");
    // measured at dca5455: 75.4° and 47.8° (the 0.08 s runs of seeds 1–3: 74.8 ± 1.2°, 48.4 ± 0.6°)
    assert!(
        (above - 75.4).abs() < 4.0 && (below - 47.8).abs() < 4.0,
        "{e:?}"
    );
}

/// The agitated start closes the hysteresis window: at s_fw = s_fn = 0.5 s_ff the packed drop
/// begun 25° above and below Young's 90° stops 21° apart with water's viscosity throughout, and
/// within a few degrees of each other with ν = 1e-7 for its first 15 ms (0.03 s runs; measured
/// at 9cba272: 102.5° / 81.5° and 92.4° / 96.7°).
#[test]
fn an_agitated_start_closes_the_hysteresis_window() {
    let window = |until: &str| {
        let sets = [format!("sph.nu_start_until_s={until}")];
        let cfg = committed(3, "docs/physics/Q2-sum-lam6-anneal.toml", &sets);
        let e = validate::equilibrium(&cfg, 10.0, &[0.5], 0.03);
        (e[0].from_above_deg.unwrap() - e[0].from_below_deg.unwrap()).abs()
    };
    let (quiet, agitated) = (window("0"), window("0.015"));
    assert!(quiet > 15.0, "water's ν throughout: window {quiet}°");
    assert!(agitated < 7.0, "agitated start: window {agitated}°");
}

/// Drops of two sizes give a large-drop limit: the 2D base of `docs/physics/W3-core-pack-anneal-2d.toml`
/// at s_fw = s_fn = 0.3 s_ff, 10 and 30 mg (0.05 s runs, bracketed). A 2D drop's contact
/// "line" is two points without curvature, so its angle should not depend on its size
/// (docs/physics.md, finding 13): the limit lies near both drops' angles, and λ is small
/// against the drops' contact radii.
#[test]
fn two_drop_sizes_give_the_large_drop_limit() {
    let cfg = committed(2, "docs/physics/W3-core-pack-anneal-2d.toml", &[]);
    let e = validate::equilibrium_sizes(&cfg, &[10.0, 30.0], &[0.3], 0.05, None);
    eprintln!("{e:#?}");
    assert_eq!(e.len(), 2);
    assert!(
        e.iter().all(|x| x.stable && x.measured_deg.is_finite()),
        "{e:?}"
    );
    assert_eq!((e[0].mass_mg, e[1].mass_mg), (10.0, 30.0));
    // the thesis's 2D cross-section grows as the mass to the ⅔ (930 against 440 particles), so
    // at a similar angle the contact radius grows as its square root, 3^⅓
    let widen = e[1].contact_radius_m / e[0].contact_radius_m;
    assert!((widen / 3f64.cbrt() - 1.0).abs() < 0.02, "{widen}");
    let l = validate::size_limits(&e);
    eprintln!("{l:#?}");
    assert_eq!(l.len(), 1);
    assert_eq!(l[0].masses_mg, vec![10.0, 30.0]);
    assert!(l[0].max_residual_deg < 1e-6, "two points lie on their line");
    for x in &e {
        assert!((l[0].limit_deg - x.measured_deg).abs() < 4.0, "{l:?} {e:?}");
    }
    // measured: 113.7° and 113.5°, limit 112.9° (Young 113.6°), λ = 0.017 mm; the 3D
    // drops' λ at this ratio is 0.2 mm
    assert!((l[0].limit_deg - 112.9).abs() < 3.0, "{l:?}");
    assert!(l[0].lambda_m.abs() < 1e-4, "{l:?}");
}

/// The boundary force holds the liquid's first layer off the wall's face (docs/physics.md,
/// finding 14): the 2D base of `docs/physics/W3-core-pack-anneal-2d.toml` without gravity at
/// s_fw = s_fn = 0.3 and 0.7 s_ff, from caps 25° above Young's, 0.03 s. Without the force the
/// first layer sits at 0.491Δx and 0.415Δx (the stronger adhesion pulls it in); with
/// `wall.boundary_d = 0.1` (r₀ = Δx/2) at 0.524Δx and 0.476Δx (measured at the commit that
/// added this test).
#[test]
fn the_boundary_force_holds_the_first_layer_off_the_wall() {
    let file = "docs/physics/W3-core-pack-anneal-2d.toml";
    let s_ff = committed(2, file, &[]).surface.s_ff;
    let layer = |ratio: f64, cap: f64, d: f64| {
        let s = ratio * s_ff;
        let sets = [
            format!("surface.s_fw={s}"),
            format!("surface.s_fn={s}"),
            "fluid.g=0".into(),
            "run.t_end=0.03".into(),
            format!("scene.cap_angle_deg={cap}"),
            format!("wall.boundary_d={d}"),
        ];
        let cfg = committed(2, file, &sets);
        let r = dropcal::run::simulate::<2>(&cfg, &Default::default(), &mut |_| {}).unwrap();
        assert!(r.summary.stable, "ratio {ratio}, D {d}");
        r.summary.first_layer_dx.expect("a drop on the wall")
    };
    let measured = [
        (0.3, 138.6, 0.0, 0.491),
        (0.3, 138.6, 0.1, 0.524),
        (0.7, 91.4, 0.0, 0.415),
        (0.7, 91.4, 0.1, 0.476),
    ];
    let got: Vec<f64> = measured
        .iter()
        .map(|&(r, a, d, _)| layer(r, a, d))
        .collect();
    for (&(r, _, d, want), &x) in measured.iter().zip(&got) {
        assert!(
            (x - want).abs() < 0.01,
            "ratio {r}, D {d}: first layer at {x}Δx"
        );
    }
    assert!(got[1] > got[0] + 0.02 && got[3] > got[2] + 0.04, "{got:?}");
}

/// The cells of column `k` (1 = the mass) of the free drops' table in a validation's Markdown.
fn free_drop_column(md: &str, k: usize) -> Vec<String> {
    md.split("## The free drops")
        .nth(1)
        .expect("the free drops' table")
        .lines()
        .filter(|l| l.ends_with("| yes |") || l.ends_with("| no |"))
        .map(|l| l.split('|').nth(k).unwrap().trim().to_string())
        .collect()
}

#[test]
fn validate_writes_its_table_and_rejects_bad_input() {
    let out = crate::cli::tmp("validate");
    let o = out.to_str().unwrap();
    let args = [
        "validate",
        "--dim",
        "2",
        "--quick",
        "--set",
        "run.t_end=0.02",
        "--out",
        o,
    ];
    let (code, stdout, err) = crate::cli::dropcal(&args);
    assert_eq!(code, 0, "{err}");
    let json = std::fs::read_to_string(out.join("validation.json")).unwrap();
    // the same command again answers every run from the folder's answers: any run started
    // would panic here (every task's label names "2D"), and the record is the same
    let (code, again, err) = crate::cli::dropcal_env(&args, &[("DROPCAL_PANIC_ON", "2D")]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("answered before"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("validation.json")).unwrap(),
        json
    );
    let table = |s: &str| {
        s.lines()
            .filter(|l| l.starts_with('|'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(table(&again), table(&stdout));
    for row in [
        "σ_eff from the mechanical",
        "pressure tensor",
        "surface energy (energy route)",
        "Rayleigh",
        "equilibrium angle",
        "ρgA",
        "Mach",
    ] {
        assert!(stdout.contains(row), "{row}: {stdout}");
    }
    for f in [
        "validation.md",
        "validation.csv",
        "validation.json",
        "config.toml",
    ] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    // the Laplace rows alone: the same free drops, answered from the same folder
    let mut only = args.to_vec();
    only.push("--laplace");
    let (code, lap, err) = crate::cli::dropcal_env(&only, &[("DROPCAL_PANIC_ON", "2D")]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("3 of 3"), "{err}");
    assert!(
        lap.contains("σ_eff from the mechanical") && !lap.contains("Rayleigh"),
        "{lap}"
    );
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert_eq!(free_drop_column(&md, 1).len(), 3, "{md}");
    // longer free drops: 0.036 s instead of the quick plan's 0.01 s run afresh and sample at
    // the full plan's spacing (0.03 s / 400), 480 over the run of which the second half's 241
    // (both its ends) are kept
    // the Laplace rows alone with `extra` options, into a folder of their own
    let laplace_with = |name: &str, extra: &[&str]| -> String {
        let dir = crate::cli::tmp(name);
        let mut l = args.to_vec();
        l.truncate(l.len() - 2);
        l.push("--laplace");
        l.extend(extra);
        l.extend(["--out", dir.to_str().unwrap()]);
        let (code, stdout, err) = crate::cli::dropcal(&l);
        assert_eq!(code, 0, "{err}");
        std::fs::remove_dir_all(&dir).ok();
        stdout
    };
    let lap_t = laplace_with("validate-laplace-t", &["--laplace-t", "0.036"]);
    let kept = |md: &str| -> Vec<u64> {
        free_drop_column(md, 4)
            .iter()
            .map(|c| c.parse().unwrap())
            .collect()
    };
    assert_eq!(kept(&md), vec![200; 3], "{md}");
    assert_eq!(kept(&lap_t), vec![241; 3], "{lap_t}");
    let rejects = |option: &str, bad: &[&str]| {
        for bad in bad {
            let flag = format!("{option}={bad}");
            let mut b = args.to_vec();
            b.push(&flag);
            let (code, _, err) = crate::cli::dropcal(&b);
            assert_eq!(code, 2, "{bad}: {err}");
            assert!(err.contains(option), "{bad}: {err}");
        }
    };
    rejects("--laplace-t", &["0", "-1", "nan", "11"]);
    // free drops of chosen masses, as run: their rows and nothing else
    let lap_m = laplace_with("validate-laplace-masses", &["--laplace-masses", "3,7"]);
    assert_eq!(free_drop_column(&lap_m, 1), ["3.000", "7.000"], "{lap_m}");
    rejects("--laplace-masses", &["5", "5,x", "5,-1", "5,5"]);
    // a wet-rule variant sharing the answers: its free drops, block and uniform-wall
    // equilibrium runs are the first job's (a free drop started would panic), only its
    // droplets on the wall run
    let variant = crate::cli::tmp("validate-variant");
    let shared = out.join("answers");
    let mut v = args.to_vec();
    v.truncate(v.len() - 2);
    v.extend([
        "--set",
        "wall.wet_rule=coverage",
        "--out",
        variant.to_str().unwrap(),
        "--answers",
        shared.to_str().unwrap(),
    ]);
    let (code, _, err) = crate::cli::dropcal_env(&v, &[("DROPCAL_PANIC_ON", "free drop")]);
    assert_eq!(code, 0, "{err}");
    for kind in ["free-drop", "rayleigh-check", "rounding", "equilibrium"] {
        assert!(
            err.lines().any(
                |l| l.contains(&format!("validate-{kind} tasks answered before"))
                    && l.ends_with("running the other 0")
            ),
            "{kind}: {err}"
        );
    }
    assert!(!err.contains("validate-retention tasks answered"), "{err}");
    assert!(!variant.join("answers").exists());
    let json = |dir: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("validation.json")).unwrap())
            .unwrap()
    };
    assert_eq!(json(&variant)["laplace"], json(&out)["laplace"]);
    std::fs::remove_dir_all(&variant).ok();
    let (code, _, _) = crate::cli::dropcal(&["validate", "--dim", "5"]);
    assert_eq!(code, 2);
    let (code, _, err) =
        crate::cli::dropcal(&["validate", "--dim", "3", "--set", "sph.h=-1", "--out", o]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("sph.h"), "{err}");
    std::fs::remove_dir_all(&out).ok();
}

/// The free drops at two seeds (`--seeds 2`): the first seed's drops are the record's
/// `laplace`, the second's are the single run's at `scene.seed=2` (answered from the first
/// job's answers: a drop started would panic), the rows over seeds judge the two seeds' mean
/// with their spread, and `report --laplace-seeds` refits the same routes from the saved
/// folder, or from the drops of two folders (a larger drop run later) as one job over them
/// would. Bad input is refused, saying why.
#[test]
fn the_laplace_rows_over_seeds_judge_the_seeds_mean() {
    let two = crate::cli::tmp("laplace-seeds-two");
    let base = [
        "validate",
        "--dim",
        "2",
        "--quick",
        "--laplace",
        "--laplace-masses",
        "3,7",
    ];
    let mut args = base.to_vec();
    args.extend(["--seeds", "2", "--out", two.to_str().unwrap()]);
    let (code, stdout, err) = crate::cli::dropcal(&args);
    assert_eq!(code, 0, "{err}");
    let json = |dir: &std::path::Path, file: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap()).unwrap()
    };
    let v = json(&two, "validation.json");
    let seeds = &v["laplace_seeds"];
    assert_eq!(seeds["seeds"], serde_json::json!([1, 2]));
    assert_eq!(v["laplace"], seeds["runs"][0]);
    let routes = seeds["routes"].as_array().unwrap();
    assert_eq!(routes.len(), 7);
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    for r in routes {
        let (a, b) = (f(&r["each"][0]), f(&r["each"][1]));
        assert!(
            a != b,
            "{r}: the seeds' starts differ, so do their readings"
        );
        assert!((f(&r["mean"]) - (a + b) / 2.0).abs() < 1e-12, "{r}");
        assert!(
            (f(&r["sd"]) - (a - b).abs() / 2f64.sqrt()).abs() < 1e-12,
            "{r}"
        );
    }
    // what these drops read (R = 7.9 and 10.5Δx, 0.01 s after a jittered block start: a
    // line through two noisy drops): against 1/R, 0.981 and 0.253 of the mean field
    let mech = &routes[0];
    for (k, want) in [0.981, 0.253].into_iter().enumerate() {
        let got = f(&mech["each"][k]);
        assert!((got - want).abs() < 0.005, "seed {}: {got}", k + 1);
    }
    let rows = |md: &str| -> Vec<String> {
        md.lines()
            .filter(|l| l.contains("mean over 2 seeds"))
            .map(String::from)
            .collect()
    };
    assert_eq!(rows(&stdout).len(), 7, "{stdout}");
    assert!(stdout.contains("## Each seed"), "{stdout}");
    // the second seed alone, from the first job's answers: nothing runs
    let one = crate::cli::tmp("laplace-seeds-one");
    let answers = two.join("answers");
    let mut single = base.to_vec();
    single.extend([
        "--set",
        "scene.seed=2",
        "--answers",
        answers.to_str().unwrap(),
        "--out",
        one.to_str().unwrap(),
    ]);
    let (code, _, err) = crate::cli::dropcal_env(&single, &[("DROPCAL_PANIC_ON", "2D")]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&one, "validation.json")["laplace"], seeds["runs"][1]);
    assert!(json(&one, "validation.json")["laplace_seeds"].is_null());
    // the saved folder refitted: the same routes, the same rows
    let rep = crate::cli::tmp("laplace-seeds-report");
    let report = |dirs: &str| {
        crate::cli::dropcal(&[
            "report",
            "--laplace-seeds",
            dirs,
            "--out",
            rep.to_str().unwrap(),
        ])
    };
    let (code, _, err) = report(two.to_str().unwrap());
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&rep, "laplace-seeds.json")["routes"], seeds["routes"]);
    let md = std::fs::read_to_string(rep.join("laplace-seeds.md")).unwrap();
    assert_eq!(rows(&md), rows(&stdout));
    // seed 2 twice, the same run: read once; with another record for its 3 mg drop: refused
    let both = format!("{},{}", two.display(), one.display());
    let (code, _, err) = report(&both);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&rep, "laplace-seeds.json")["routes"], seeds["routes"]);
    let changed = crate::cli::tmp("laplace-seeds-changed");
    std::fs::create_dir_all(&changed).unwrap();
    std::fs::copy(one.join("config.toml"), changed.join("config.toml")).unwrap();
    let mut record = json(&one, "validation.json");
    let p = &mut record["laplace"]["drops"][0]["p_mech_pa"];
    *p = serde_json::json!(p.as_f64().unwrap() + 1.0);
    std::fs::write(changed.join("validation.json"), record.to_string()).unwrap();
    let (code, _, err) = report(&format!("{},{}", two.display(), changed.display()));
    assert!(
        code == 2 && err.contains("seed 2's 3 mg drop differs from the one read from"),
        "{err}"
    );
    // one seed, a folder that is none
    let (code, _, err) = report(one.to_str().unwrap());
    assert!(code == 2 && err.contains("at least two seeds"), "{err}");
    // seed 2 at another sound speed: another parameter set
    let other = crate::cli::tmp("laplace-seeds-other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::copy(one.join("validation.json"), other.join("validation.json")).unwrap();
    let text = std::fs::read_to_string(one.join("config.toml")).unwrap();
    let mut cfg = dropcal::config::Config::from_toml_text(&text).unwrap();
    cfg.scene.seed = 3;
    cfg.fluid.c += 1.0;
    std::fs::write(other.join("config.toml"), cfg.to_toml()).unwrap();
    let (code, _, err) = report(&format!("{},{}", two.display(), other.display()));
    assert!(code == 2 && err.contains("another parameter set"), "{err}");
    let (code, _, err) = report("no-such-folder");
    assert!(code == 2 && err.contains("config.toml"), "{err}");
    let (code, _, err) = crate::cli::dropcal(&["validate", "--laplace", "--seeds", "0"]);
    assert!(code == 2 && err.contains("--seeds"), "{err}");
    // a larger drop run later beside the first ones (3 mg answered, 11 mg run), and the line
    // through 7 and 11 mg gathered from both folders: the routes of one job over those drops
    let eleven = crate::cli::tmp("laplace-seeds-eleven");
    let job = |masses: &str, out: &std::path::Path, env: &[(&str, &str)]| {
        let mut args = base[..5].to_vec();
        args.extend(["--laplace-masses", masses, "--seeds", "2", "--answers"]);
        args.extend([answers.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let (code, _, err) = crate::cli::dropcal_env(&args, env);
        assert_eq!(code, 0, "{err}");
    };
    job("3,11", &eleven, &[]);
    let gathered = format!("{},{}", two.display(), eleven.display());
    let merged = |masses: &str| {
        crate::cli::dropcal(&[
            "report",
            "--laplace-seeds",
            &gathered,
            "--laplace-masses",
            masses,
            "--out",
            rep.to_str().unwrap(),
        ])
    };
    let (code, _, err) = merged("7,11");
    assert_eq!(code, 0, "{err}");
    let direct = crate::cli::tmp("laplace-seeds-direct");
    job("7,11", &direct, &[("DROPCAL_PANIC_ON", "2D")]);
    let got = json(&rep, "laplace-seeds.json");
    assert_eq!(got["seeds"], serde_json::json!([1, 2]));
    assert_eq!(
        got["routes"],
        json(&direct, "validation.json")["laplace_seeds"]["routes"]
    );
    let md = std::fs::read_to_string(rep.join("laplace-seeds.md")).unwrap();
    assert!(md.contains("each seed's drops of 7, 11 mg"), "{md}");
    // all three drops (both folders' 3 mg drops are one run), a mass no folder has, one mass,
    // the option alone
    let (code, _, err) = merged("3,7,11");
    assert_eq!(code, 0, "{err}");
    job("3,7,11", &direct, &[("DROPCAL_PANIC_ON", "2D")]);
    let got = json(&rep, "laplace-seeds.json");
    assert_eq!(
        got["routes"],
        json(&direct, "validation.json")["laplace_seeds"]["routes"]
    );
    let (code, _, err) = merged("7,13");
    assert!(
        code == 2 && err.contains("seed 1 has drops of [7.0] mg"),
        "{err}"
    );
    let (code, _, err) = merged("7");
    assert!(
        code == 2 && err.contains("at least two drop masses"),
        "{err}"
    );
    let (code, _, err) = crate::cli::dropcal(&["report", "--laplace-masses", "3,7"]);
    assert!(code == 2 && err.contains("--laplace-seeds"), "{err}");
    for d in [two, one, rep, eleven, direct, other, changed] {
        std::fs::remove_dir_all(&d).ok();
    }
}

/// The Rayleigh run's energy budget against the conservation law: a 2D drop cooled by a
/// viscous start (ν = 1e-5 for 0.02 s) and kicked, followed for 3 periods with ν = 1e-9, keeps
/// its total energy (kinetic + Tait + pair potential) to 0.4 % of the kick's energy
/// (measured −0.004) while the mode passes 0.52 of it into particle-scale motion; the same
/// drop with ν = 1e-5 loses 1.38 kicks' worth (the kick and the start's remaining motion).
/// A potential that is not the forces' (or a split that is not orthogonal) fails the first.
/// The record's affine stiffness and the smooth share of the scattered motion are asserted
/// at what this drop measures.
#[test]
fn the_rayleigh_budget_conserves_energy_without_viscosity_and_loses_it_with() {
    let cfg = |nu: &str| {
        dropcal::config::Config::resolve(
            Some(2),
            None,
            &[
                "sph.viscosity=\"laminar\"".to_string(),
                format!("sph.nu={nu}"),
                "sph.nu_start=1e-5".to_string(),
                "sph.nu_start_until_s=0.02".to_string(),
            ],
        )
        .unwrap()
    };
    let run = |nu: &str| {
        let task = validate::RayleighTask {
            base: cfg(nu),
            mass_mg: 10.0,
            kick: 1.0,
            t_relax: 0.02,
            periods: 3.0,
        };
        let r = dropcal::farm::Work::run(&task)
            .rayleigh
            .expect("the run finishes");
        let e = r
            .energy
            .expect("the thesis's 2D strengths have an SI reading");
        assert_eq!(e.series.len(), r.series.len());
        for x in &e.series {
            assert!(
                x.kinetic_affine >= 0.0
                    && x.kinetic_rest >= 0.0
                    && (0.0..=x.kinetic_rest).contains(&x.kinetic_rest_smooth),
                "{x:?}"
            );
        }
        let affine = r.affine.expect("the strengths have an SI reading");
        let f_sigma = validate::rayleigh_omega(2, r.sigma_energy, 1000.0, r.radius_m);
        (
            e.summary().expect("the kick adds energy"),
            affine,
            affine.omega / f_sigma,
        )
    };
    let (inviscid, affine, stiff) = run("1e-9");
    assert!(
        inviscid.total_change.abs() < 0.01 && inviscid.rest_rise > 0.3,
        "{inviscid:?}"
    );
    // the scattered motion is partly at the drop's scale here: 0.59 of it smooth over a
    // support, where independent particles read 0.34 at this support (measure::motion)
    assert!(
        (0.5..0.7).contains(&inviscid.rest_smooth_share),
        "{inviscid:?}"
    );
    // against the kick's strain with its particles held on it the drop is 8.0 times as stiff
    // in frequency as its surface, all of it from the equation of state's energy at the
    // summation density (the pair potential's part softens it): docs/physics.md, finding 20
    assert!(
        (7.5..8.5).contains(&stiff) && affine.tait > affine.total && affine.total > 0.0,
        "{stiff} {affine:?}"
    );
    let (viscous, _, _) = run("1e-5");
    assert!(viscous.total_change < -1.0, "{viscous:?}");
}

/// `validate --rayleigh`: each drop at each kick, the table and the record (read back by its
/// own type); bad input is refused before anything runs.
#[test]
fn the_rayleigh_sweep_writes_its_record_and_rejects_bad_input() {
    let out = crate::cli::tmp("rayleigh-sweep");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = crate::cli::dropcal(&[
        "validate",
        "--dim",
        "2",
        "--rayleigh",
        "10",
        "--kicks",
        "1,2",
        "--periods",
        "3",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("| f₀/f(σ_E) |"), "{stdout}");
    for f in ["rayleigh.md", "rayleigh.json", "config.toml"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    let s: validate::RayleighSweep =
        serde_json::from_str(&std::fs::read_to_string(out.join("rayleigh.json")).unwrap()).unwrap();
    assert_eq!(s.runs.len(), 2);
    assert!(
        s.nu.is_none(),
        "the thesis's 2D set has the artificial viscosity"
    );
    assert!((s.runs[1].eps / s.runs[0].eps - 2.0).abs() < 1e-12);
    assert!(
        s.t_relax == 0.02
            && s.runs
                .iter()
                .all(|r| r.rayleigh.as_ref().is_some_and(|r| r.energy.is_some()))
    );
    for run in &s.runs {
        let r = run.rayleigh.as_ref().expect("both runs finish");
        assert!(r.sigma_energy > 0.0, "σ_E {}", r.sigma_energy);
        // the thesis's 2D drop is a crystal: it rings at 4.0× (kick 1) and 4.7× (kick 2) of
        // the frequency of its own tension (measured over 3 mean-field periods)
        let pred = validate::rayleigh_omega(2, r.sigma_energy, s.rho0, r.radius_m);
        assert!(
            r.omega0 > 3.0 * pred,
            "kick {}: {} vs {pred}",
            run.kick,
            r.omega0
        );
    }
    std::fs::remove_dir_all(&out).ok();
    let bad: &[(&[&str], &str)] = &[
        (&["--kicks", "2"], "--rayleigh"),
        (&["--rayleigh", "10,x"], "`x` is not a number"),
        (
            &["--rayleigh", "10", "--kicks", "0"],
            "--kicks: kick strengths must be positive",
        ),
        (&["--rayleigh", "10", "--periods", "0"], "--periods"),
        (
            &["--rayleigh", "10", "--relax", "0"],
            "--relax: the relaxation before the kick must be a positive time",
        ),
        (&["--relax", "0.1"], "--rayleigh"),
        (&["--rayleigh", "10", "--quick"], "--quick"),
    ];
    for (extra, needle) in bad {
        let mut args = vec!["validate", "--dim", "2", "--out", o];
        args.extend_from_slice(extra);
        let (code, _, err) = crate::cli::dropcal(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
}

#[test]
fn the_density_check_tells_a_stiff_fluid_from_a_soft_one() {
    // 2D 10 mg on the wall for 0.02 s: the cohesion compresses the bulk by about (v_s/c)²
    let run = |c: &str, dt: &str| {
        let cfg = Config::resolve(
            Some(2),
            None,
            &[
                format!("fluid.c={c}"),
                format!("sph.dt={dt}"),
                "run.t_end=0.02".into(),
            ],
        )
        .unwrap();
        validate::retention(&cfg, 10.0).unwrap()
    };
    let soft = run("15.0", "1e-6");
    let stiff = run("60.0", "4e-7");
    assert!(soft.stable && stiff.stable);
    assert!(soft.interior_density_error > 0.01, "{soft:?}");
    assert!(stiff.interior_density_error < 0.01, "{stiff:?}");
    assert!(stiff.mach < soft.mach);
    // the particle-scale speed is an rms of part of the motion: above zero in a 0.02 s old
    // block, below the largest speed
    for (r, c) in [(&soft, 15.0), (&stiff, 60.0)] {
        assert!(
            r.particle_speed_m_s > 0.0 && r.particle_speed_m_s <= r.mach * c,
            "{r:?}"
        );
    }
}

/// The 2D block test of a liquid, judged on the caliper ratio's mean over the last l = 2
/// period before 0.05 s (docs/physics.md, finding 27): the thesis's 2D table with α_Π = 0.1
/// stays a square (1.278, hardly moving over the window; the square's is 1.414); without
/// artificial viscosity it rounds but swings between 1.07 and 1.30 (mean 1.167), so the end's
/// 1.078, which an instantaneous reading passed, is the swing's phase; the thermostatted W3
/// cell at c = 15 m/s rounds (1.080, its swing 1.04–1.14). The check tells a pinned lattice and
/// a sloshing block from a rounded liquid.
#[test]
fn a_square_block_rounds_only_when_the_fluid_is_a_liquid() {
    let thesis = Config::resolve(Some(2), None, &[]).unwrap();
    let stuck = validate::block_rounding(&thesis, 0.05).unwrap();
    assert!(
        stuck.stable() && (stuck.caliper_ratio_start - 2f64.sqrt()).abs() < 0.02,
        "{stuck:?}"
    );
    assert!((stuck.caliper_ratio_mean - 1.278).abs() < 0.01, "{stuck:?}");
    assert!(
        stuck.caliper_ratio_max - stuck.caliper_ratio_min < 0.01,
        "{stuck:?}"
    );
    assert_eq!(stuck.readings, 50, "{stuck:?}");
    let inviscid = Config::resolve(Some(2), None, &["sph.alpha_visc=0".into()]).unwrap();
    let sloshing = validate::block_rounding(&inviscid, 0.05).unwrap();
    assert!(
        (sloshing.caliper_ratio - 1.078).abs() < 0.01,
        "{sloshing:?}"
    );
    assert!(
        (sloshing.caliper_ratio_mean - 1.167).abs() < 0.01,
        "{sloshing:?}"
    );
    assert!(
        sloshing.caliper_ratio_max - sloshing.caliper_ratio_min > 0.2,
        "{sloshing:?}"
    );
    let cell = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/physics/W3-core-pack-anneal-2d.toml");
    let thermostat = [
        "sph.nu=1e-8".to_string(),
        "sph.thermostat_v=0.21".into(),
        "sph.thermostat_rate=100".into(),
    ];
    let liquid = Config::resolve(Some(2), Some(&cell), &thermostat).unwrap();
    let round = validate::block_rounding(&liquid, 0.05).unwrap();
    assert!((round.caliper_ratio_mean - 1.080).abs() < 0.01, "{round:?}");
    assert!(round.caliper_ratio_mean <= 1.1, "{round:?}");
    let check = validate::rounding_check(&round, 0.05);
    assert_eq!(check.verdict, validate::Verdict::Pass, "{check:?}");
    let check = validate::rounding_check(&sloshing, 0.05);
    assert_eq!(check.verdict, validate::Verdict::Warn, "{check:?}");
}

/// A run that cannot read a key does not key its stored answer by it: the 2D free drop of the
/// thesis's set and of the same set on another wall (coverage rule, other strengths, more
/// layers, a slipping jittered face) are bit for bit one answer when run afresh, and the second
/// finds the first's answer kept; likewise the uniform-wall equilibrium run under another wet
/// rule. A wall-rule variant of `validate` then reruns only its wall rows.
#[test]
fn runs_that_cannot_read_a_key_share_their_stored_answer() {
    let set = |extra: &[&str]| {
        let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        Config::resolve(Some(2), None, &sets).unwrap()
    };
    let thesis = set(&[]);
    let other_wall = set(&[
        "wall.wet_rule=coverage",
        "wall.wet_coverage=0.9",
        "wall.layers=6",
        "wall.slip=true",
        "wall.jitter=0.2",
        "surface.s_fw=0.6",
        "surface.s_fn=0.1",
    ]);
    let other_rule = set(&[
        "wall.wet_rule=coverage",
        "wall.wet_coverage=0.9",
        "surface.s_fn=0.1",
    ]);
    let dir = std::env::temp_dir().join(format!("dropcal-it-keys-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let answers = dropcal::farm::Answers::open(&dir).unwrap();
    let drop = |c: &Config, a| format!("{:?}", validate::laplace(c, &[2.5], 0.004, a).unwrap());
    let free = drop(&other_wall, None);
    assert_eq!(drop(&thesis, None), free);
    assert_eq!(drop(&thesis, Some(&answers)), free);
    assert_eq!(answers.len(), 1);
    assert_eq!(drop(&other_wall, Some(&answers)), free);
    assert_eq!(answers.len(), 1, "the other wall's free drop ran again");
    let eq = |c: &Config, a| {
        format!(
            "{:?}",
            validate::equilibrium_sizes(c, &[2.5], &[0.5], 0.004, a)
        )
    };
    let fresh = eq(&other_rule, None);
    assert!(fresh.contains("stable: true"), "{fresh}");
    assert_eq!(eq(&thesis, None), fresh);
    assert_eq!(eq(&thesis, Some(&answers)), fresh);
    assert_eq!(answers.len(), 2);
    assert_eq!(eq(&other_rule, Some(&answers)), fresh);
    assert_eq!(
        answers.len(),
        2,
        "the other wet rule's equilibrium ran again"
    );
    // a key the run reads is still its own answer
    let stronger = set(&["surface.s_ff=0.5"]);
    assert_ne!(drop(&stronger, Some(&answers)), free);
    assert_eq!(answers.len(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `validate --equilibrium` over two spacings and two seeds: its Δx × 1 drops are those of
/// the full validation's equilibrium runs on the same set (bit for bit), the finer spacing's
/// drop has (1/0.8)² times the particles, every row is a mean over both seeds, and the two finest spacings give one
/// convergence row per drop; bad input is a one-line error that writes nothing.
#[test]
fn the_equilibrium_study_writes_its_record_and_rejects_bad_input() {
    let out = crate::cli::tmp("equilibrium-study");
    let o = out.to_str().unwrap();
    let common = [
        "validate",
        "--dim",
        "2",
        "--equilibrium",
        "--equilibrium-masses",
        "10",
        "--equilibrium-t",
        "0.004",
    ];
    let mut args = common.to_vec();
    args.extend_from_slice(&["--spacings", "1,0.8", "--seeds", "2", "--out", o]);
    let (code, stdout, err) = crate::cli::dropcal(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("equilibrium angle converged, Δx × 0.8 against × 1, ratio 0.3, 10 mg"),
        "{stdout}"
    );
    for f in [
        "equilibrium.md",
        "equilibrium.csv",
        "equilibrium.json",
        "equilibrium_traces.csv",
        "config.toml",
    ] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    // every run's θ(t): one row per sample that read both angles, each run's drop named
    let traces = std::fs::read_to_string(out.join("equilibrium_traces.csv")).unwrap();
    let mut lines = traces.lines();
    assert_eq!(
        lines.next(),
        Some("spacing_factor,seed,mass_mg,ratio,start,t_s,theta_deg")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for (f, seed, ratio) in [("1", "1", "0.3"), ("0.8", "2", "0.7")] {
        let at: Vec<&Vec<&str>> = rows
            .iter()
            .filter(|r| r[0] == f && r[1] == seed && r[3] == ratio)
            .collect();
        assert!(at.len() >= 2, "{f} {seed} {ratio}: {traces}");
        assert!(
            at.iter()
                .all(|r| r[2] == "10" && r[6].parse::<f64>().unwrap() > 0.0)
        );
        let t: Vec<f64> = at.iter().map(|r| r[5].parse().unwrap()).collect();
        assert!(t.windows(2).all(|w| w[1] > w[0]), "{t:?}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("equilibrium.json")).unwrap())
            .unwrap();
    let levels = j["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    assert_eq!(levels[1]["seeds"], serde_json::json!([1, 2]));
    let n = |l: &serde_json::Value| l["particles"][0].as_f64().unwrap();
    assert_eq!(n(&levels[0]), 440.0, "the thesis's 2D 10 mg drop");
    assert!((n(&levels[1]) / n(&levels[0]) / 0.8f64.powi(-2) - 1.0).abs() < 0.02);
    // the Δx × 1 level is the full plan's equilibrium runs of the base, seed 1
    let base = Config::resolve(Some(2), None, &[]).unwrap();
    let direct = validate::equilibrium_sizes(&base, &[10.0], &[0.3, 0.5, 0.7], 0.004, None);
    let first = levels[0]["runs"][0].as_array().unwrap();
    for (d, r) in direct.iter().zip(first) {
        assert_eq!(r["measured_deg"].as_f64(), Some(d.measured_deg), "{r}");
    }
    assert!(
        (levels[1]["dx_m"].as_f64().unwrap() / levels[0]["dx_m"].as_f64().unwrap() - 0.8).abs()
            < 1e-12
    );
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for r in rows {
        assert_eq!(r["theta_deg"]["n"], 2, "{r}");
        assert!(
            r["theta_deg"]["sd"].as_f64().unwrap() > 0.0,
            "two seeds differ: {r}"
        );
    }
    let converged: Vec<_> = j["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["check"].as_str().unwrap().contains("converged"))
        .collect();
    assert_eq!(converged.len(), 3);
    // a third seed run apart joins the study's finer level as `--seeds 3` would have run it
    let (b, c, merged) = (
        crate::cli::tmp("equilibrium-seed3"),
        crate::cli::tmp("equilibrium-seeds3"),
        crate::cli::tmp("equilibrium-merged"),
    );
    let answers = out.join("answers");
    let shared = ["--spacings", "0.8", "--answers", answers.to_str().unwrap()];
    let mut args = common.to_vec();
    args.extend_from_slice(&shared);
    args.extend_from_slice(&["--set", "scene.seed=3", "--out", b.to_str().unwrap()]);
    let (code, _, err) = crate::cli::dropcal(&args);
    assert_eq!(code, 0, "{err}");
    let mut args = common.to_vec();
    args.extend_from_slice(&shared);
    args.extend_from_slice(&["--seeds", "3", "--out", c.to_str().unwrap()]);
    let (code, _, err) = crate::cli::dropcal(&args);
    assert_eq!(code, 0, "{err}");
    // every seed's drops answered: seeds 1–2 by the first study, seed 3 by the second
    let answered = "3 of 3 validate-equilibrium tasks answered before";
    assert_eq!(err.matches(answered).count(), 3, "{err}");
    let dirs = format!("{o},{}", b.display());
    let m = merged.to_str().unwrap();
    let (code, _, err) = crate::cli::dropcal(&["report", "--equilibrium", &dirs, "--out", m]);
    assert_eq!(code, 0, "{err}");
    let read = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("equilibrium.json")).unwrap()).unwrap()
    };
    let (jm, jc) = (read(&merged), read(&c));
    assert_eq!(jm["levels"][1]["seeds"], serde_json::json!([1, 2, 3]));
    assert_eq!(jm["levels"][1]["runs"], jc["levels"][0]["runs"]);
    let rows_at = |j: &serde_json::Value, f: f64| -> Vec<serde_json::Value> {
        let rows = j["rows"].as_array().unwrap().iter();
        rows.filter(|r| r["spacing_factor"] == f).cloned().collect()
    };
    assert_eq!(rows_at(&jm, 0.8), rows_at(&jc, 0.8));
    // two drops per ratio (one mass at two spacings) fit any line: no limit is judged
    assert_eq!(jm["lattice_limits"], serde_json::json!([]));
    // the same seeds twice are refused, and nothing is written
    let twice = crate::cli::tmp("equilibrium-twice");
    let dirs = format!("{o},{}", c.display());
    let t = twice.to_str().unwrap();
    let (code, _, err) = crate::cli::dropcal(&["report", "--equilibrium", &dirs, "--out", t]);
    assert_ne!(code, 0);
    assert!(err.contains("has seed 1 in an earlier folder too"), "{err}");
    assert!(!twice.exists());
    // one ratio alone: its runs are the study's own, read from the shared answers
    let of_ratios = |ratios: &str, out: &std::path::Path| {
        let mut args = common.to_vec();
        args.extend_from_slice(&shared);
        let out = out.to_str().unwrap();
        args.extend_from_slice(&["--equilibrium-ratios", ratios, "--out", out]);
        crate::cli::dropcal(&args)
    };
    let one = crate::cli::tmp("equilibrium-one-ratio");
    let (code, _, err) = of_ratios("0.7", &one);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("1 of 1 validate-equilibrium tasks answered before"),
        "{err}"
    );
    let j1 = read(&one);
    assert_eq!(j1["levels"][0]["runs"][0].as_array().unwrap().len(), 1);
    assert_eq!(j1["levels"][0]["runs"][0][0], jc["levels"][0]["runs"][0][2]);
    // ... it joins the same seed's other ratios as the study that ran all three ...
    let two = crate::cli::tmp("equilibrium-two-ratios");
    let (code, _, err) = of_ratios("0.5,0.3", &two);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("at ratios [0.3, 0.5]"), "{err}");
    // ... recorded in order of ratio, as the three-ratio study's first two drops
    let j2 = read(&two);
    assert_eq!(
        j2["levels"][0]["runs"][0].as_array().unwrap()[..],
        jc["levels"][0]["runs"][0].as_array().unwrap()[..2]
    );
    let joined = crate::cli::tmp("equilibrium-ratios-joined");
    let dirs = format!("{},{}", one.display(), two.display());
    let (code, _, err) = crate::cli::dropcal(&[
        "report",
        "--equilibrium",
        &dirs,
        "--out",
        joined.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let jj = read(&joined);
    assert_eq!(jj["levels"][0]["runs"][0], jc["levels"][0]["runs"][0]);
    assert_eq!(rows_at(&jj, 0.8).len(), 3);
    // ... but no level of other seeds and other ratios
    let dirs = format!("{},{}", b.display(), one.display());
    let (code, _, err) = crate::cli::dropcal(&["report", "--equilibrium", &dirs, "--out", t]);
    assert_ne!(code, 0);
    assert!(
        err.contains("a level joins one of the same drops as more seeds"),
        "{err}"
    );
    assert!(!twice.exists());
    for d in [&out, &b, &c, &merged, &one, &two, &joined] {
        std::fs::remove_dir_all(d).ok();
    }
    let bad: &[(&[&str], &str)] = &[
        (
            &["--spacings", "1,0"],
            "--spacings: spacing factors must be positive",
        ),
        (
            &["--spacings", "1,5"],
            "spacing factor 5: Δx is scaled by a factor in (0, 4]",
        ),
        (&["--equilibrium-masses", "10,x"], "`x` is not a number"),
        (
            &["--equilibrium-ratios", "0.5,1.5"],
            "--equilibrium-ratios: a ratio above 1 (1.5)",
        ),
        (
            &["--equilibrium-ratios", "0"],
            "--equilibrium-ratios: strength ratios must be positive",
        ),
        (&["--equilibrium-t", "0"], "--equilibrium-t 0"),
        (&["--laplace"], "--laplace"),
    ];
    for (extra, needle) in bad {
        let mut args = vec!["validate", "--dim", "2", "--equilibrium", "--out", o];
        args.extend_from_slice(extra);
        let (code, _, err) = crate::cli::dropcal(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
    let (code, _, err) =
        crate::cli::dropcal(&["validate", "--dim", "2", "--spacings", "1", "--out", o]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--equilibrium"), "{err}");
}
