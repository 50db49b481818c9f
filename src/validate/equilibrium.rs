//! The equilibrium angle on a uniformly wetted wall without gravity against Young's relation,
//! at one drop size or several: a drop only a few supports across carries a size correction,
//! and Young's relation is the limit of large drops (modified Young's relation,
//! [`size_limits`]).

use super::*;

/// One equilibrium-angle run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Equilibrium {
    pub ratio: f64,
    /// the drop's mass (mg)
    #[serde(default = "ten_mg")]
    pub mass_mg: f64,
    /// the contact radius (m) of a spherical cap (3D) or circular segment (2D) of the drop's
    /// particles' volume (area in 2D) at `measured_deg` ([`cap_contact_radius`]); NaN without
    /// an angle
    #[serde(default = "nan")]
    pub contact_radius_m: f64,
    pub predicted_deg: f64,
    /// the mean of both contact angles over the last quarter, and its spread
    pub measured_deg: f64,
    pub spread_deg: f64,
    pub stable: bool,
    /// with a cap start (`scene.start = "cap"`): the angle the drop stops at when started
    /// [`BRACKET_DEG`] above Young's, so its contact line advances (θ_A), and below, so it
    /// recedes (θ_R); `measured_deg` is then arccos of their cosines' mean and `spread_deg`
    /// half the window θ_A − θ_R
    #[serde(default)]
    pub from_above_deg: Option<f64>,
    #[serde(default)]
    pub from_below_deg: Option<f64>,
    /// the liquid's first layer at the end, in Δx from the wall's face (the mean of both
    /// starts' when bracketed; [`crate::measure::first_layer::first_layer_dx`])
    #[serde(default)]
    pub first_layer_dx: Option<f64>,
    /// θ(t) of each start (from above, then from below; one for a block start), empty for a
    /// seed mean and in records older than this field: how far each start had still to go
    /// ([`relaxation`], [`drift`])
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub traces: Vec<AngleTrace>,
}

impl Equilibrium {
    /// A bracketed drop that moved less than half-way from both starts is pinned: the
    /// midpoint of symmetric starts about Young's angle would then say nothing.
    pub fn pinned(&self) -> bool {
        match (self.from_above_deg, self.from_below_deg) {
            (Some(a), Some(b)) => a - b > BRACKET_DEG,
            _ => false,
        }
    }
}

fn ten_mg() -> f64 {
    10.0
}

/// The contact radius a (m) of a spherical cap (3D) of volume `size` (m³), or of a circular
/// segment (2D) of area `size` per unit depth (m²), with contact angle θ: a = R sin θ where
/// V = πR³(2 − 3 cos θ + cos³ θ)/3, A = R²(θ − sin θ cos θ). NaN for θ outside (0°, 180°).
pub fn cap_contact_radius(dim: usize, size: f64, theta_deg: f64) -> f64 {
    let t = theta_deg.to_radians();
    if !(t > 0.0 && t < std::f64::consts::PI) {
        return f64::NAN;
    }
    let (s, c) = t.sin_cos();
    let r = if dim == 3 {
        (3.0 * size / (std::f64::consts::PI * (2.0 - 3.0 * c + c * c * c))).cbrt()
    } else {
        (size / (t - s * c)).sqrt()
    };
    r * s
}

/// How far above and below Young's angle a cap start begins (degrees), kept within the
/// start's [20°, 160°]: a contact line pinned by the wall lattice stops short of the
/// equilibrium on both sides, so the two runs bracket the hysteresis window.
pub const BRACKET_DEG: f64 = 25.0;

/// arccos of the mean of two angles' cosines (degrees): the equilibrium estimate from an
/// advancing and a receding angle.
pub fn mean_cosine_angle_deg(a_deg: f64, b_deg: f64) -> f64 {
    (0.5 * (a_deg.to_radians().cos() + b_deg.to_radians().cos()))
        .acos()
        .to_degrees()
}

/// Young's angle (degrees) of a wall wetted everywhere at s_fw, with mean-field tensions:
/// cos θ = 2 (s_fw M_fw)/(s_ff M_ff) − 1, M the profiles' moment that sets the surface tension
/// (∫q⁴f in 3D, ∫q³f in 2D; the wall lattice has the fluid's spacing; the wall's over its own
/// support, [`fw_moment`]), so with one profile and support for both cos θ = 2 s_fw/s_ff − 1.
pub fn young_angle_deg(cfg: &Config) -> f64 {
    let k = if cfg.scene.dim == 3 { 4 } else { 3 };
    let ratio = cfg.surface.s_fw * fw_moment(cfg, k)
        / (cfg.surface.s_ff * profile_moment(ff_profile(cfg), k));
    (2.0 * ratio - 1.0).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Drops on a uniformly wetted wall without gravity at the effective strength ratios
/// `ratios` = (s_fw M_fw)/(s_ff M_ff) (just s_fw/s_ff with one profile for both), s_fn = s_fw.
/// A block start gives one run per ratio; a cap start two, begun [`BRACKET_DEG`] above and
/// below Young's angle.
pub fn equilibrium(base: &Config, mass_mg: f64, ratios: &[f64], t_end: f64) -> Vec<Equilibrium> {
    equilibrium_sizes(base, &[mass_mg], ratios, t_end, None)
}

/// [`equilibrium`] for every mass of `masses` (mg), all runs in one ensemble; the rows by
/// mass, then by ratio. With `answers`, each run is kept there as it finishes and a run kept
/// before is not run again.
pub fn equilibrium_sizes(
    base: &Config,
    masses: &[f64],
    ratios: &[f64],
    t_end: f64,
    answers: Option<&crate::farm::Answers>,
) -> Vec<Equilibrium> {
    let k = if base.scene.dim == 3 { 4 } else { 3 };
    let moments = profile_moment(ff_profile(base), k) / fw_moment(base, k);
    let bracket = base.scene.start == crate::config::StartShape::Cap;
    let mut tasks: Vec<EquilibriumTask> = Vec::new();
    for &mass in masses {
        for &r in ratios {
            // with one profile and support for both the moments cancel exactly: s_fw = r·s_ff
            let s = if ff_profile(base) == fw_profile(base) && base.surface.fw_support == 1.0 {
                r * base.surface.s_ff
            } else {
                r * base.surface.s_ff * moments
            };
            let mut c = base.with_uniform_wall(s);
            c.scene.mass_mg = mass;
            c.fluid.g = 0.0;
            c.run.t_end = t_end;
            c.measure.angle_window = 0.25;
            if bracket {
                let young = young_angle_deg(&c);
                for side in [1.0, -1.0] {
                    let mut c = c.clone();
                    c.scene.cap_angle_deg = (young + side * BRACKET_DEG).clamp(20.0, 160.0);
                    tasks.push(EquilibriumTask { cfg: c, ratio: r });
                }
            } else {
                tasks.push(EquilibriumTask { cfg: c, ratio: r });
            }
        }
    }
    let runs = crate::farm::map_kept(&tasks, answers, |_, _| {});
    if !bracket {
        return runs;
    }
    runs.chunks(2)
        .zip(tasks.chunks(2))
        .map(|(pair, task)| {
            let (above, below) = (&pair[0], &pair[1]);
            let stable = above.stable && below.stable;
            let (a, b) = (above.measured_deg, below.measured_deg);
            let measured_deg = if stable {
                mean_cosine_angle_deg(a, b)
            } else {
                f64::NAN
            };
            Equilibrium {
                ratio: above.ratio,
                mass_mg: above.mass_mg,
                contact_radius_m: task[0].contact_radius_m(measured_deg),
                predicted_deg: above.predicted_deg,
                measured_deg,
                spread_deg: if stable { 0.5 * (a - b) } else { f64::NAN },
                stable,
                from_above_deg: above.stable.then_some(a),
                from_below_deg: below.stable.then_some(b),
                first_layer_dx: match (above.first_layer_dx, below.first_layer_dx) {
                    (Some(x), Some(y)) => Some(0.5 * (x + y)),
                    (x, y) => x.or(y),
                },
                traces: [&above.traces, &below.traces]
                    .into_iter()
                    .flatten()
                    .cloned()
                    .collect(),
            }
        })
        .collect()
}

/// The large-drop limit of one ratio's equilibrium angles: the modified Young relation
/// cos θ(a) = cos θ∞ − λ/a (λ = τ/σ, τ a line tension; Boruvka & Neumann 1977) fitted by least
/// squares to the drops' cosines against their inverse contact radii.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SizeLimit {
    pub ratio: f64,
    pub predicted_deg: f64,
    /// θ∞ = arccos of the fit's intercept (NaN when it leaves [−1, 1])
    pub limit_deg: f64,
    /// λ (m): positive when small drops stand steeper than large ones
    pub lambda_m: f64,
    /// the masses (mg) whose drops entered the fit
    pub masses_mg: Vec<f64>,
    /// the largest gap between a drop's angle and the fitted line's (degrees)
    pub max_residual_deg: f64,
}

/// The line cos θ = cos θ∞ − k·x fitted by least squares to drops' angles `theta_deg` at `x`
/// (the modified Young's relation with x = 1/a, or any size variable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleLimit {
    /// θ∞ = arccos of the intercept (NaN when it leaves [−1, 1])
    pub limit_deg: f64,
    /// k: positive when small drops (large x) stand steeper than large ones
    pub slope: f64,
    /// the largest gap between a drop's angle and the line's (degrees)
    pub max_residual_deg: f64,
}

/// [`AngleLimit`] of the drops at `x` with angles `theta_deg`; `None` with fewer than two
/// distinct x.
pub fn angle_limit(x: &[f64], theta_deg: &[f64]) -> Option<AngleLimit> {
    let y: Vec<f64> = theta_deg.iter().map(|t| t.to_radians().cos()).collect();
    let (c0, slope, _) = fit_line(x, &y)?;
    let on_line = |xi: f64| (c0 + slope * xi).clamp(-1.0, 1.0).acos().to_degrees();
    let max_residual_deg = theta_deg
        .iter()
        .zip(x)
        .map(|(t, &xi)| (t - on_line(xi)).abs())
        .fold(0.0, f64::max);
    Some(AngleLimit {
        limit_deg: if (-1.0..=1.0).contains(&c0) {
            c0.acos().to_degrees()
        } else {
            f64::NAN
        },
        slope: -slope,
        max_residual_deg,
    })
}

/// The distinct values of `items` in the order they first appear.
pub(crate) fn distinct<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// The size-limit verdict: θ∞ within 5° of Young's.
pub(crate) fn limit_verdict(limit_deg: f64, young_deg: f64) -> Verdict {
    Verdict::judge(
        limit_deg
            .is_finite()
            .then(|| (limit_deg - young_deg).abs() <= 5.0),
    )
}

/// One [`SizeLimit`] per ratio of `eq` (in the order the ratios first appear) that has two or
/// more drop sizes with a finite angle, pinned drops ([`Equilibrium::pinned`]) left out.
pub fn size_limits(eq: &[Equilibrium]) -> Vec<SizeLimit> {
    distinct(eq.iter().map(|e| e.ratio))
        .into_iter()
        .filter_map(|r| {
            let rows: Vec<&Equilibrium> = eq
                .iter()
                .filter(|e| {
                    e.ratio == r
                        && e.measured_deg.is_finite()
                        && e.contact_radius_m.is_finite()
                        && !e.pinned()
                })
                .collect();
            let x: Vec<f64> = rows.iter().map(|e| 1.0 / e.contact_radius_m).collect();
            let theta: Vec<f64> = rows.iter().map(|e| e.measured_deg).collect();
            let fit = angle_limit(&x, &theta)?;
            Some(SizeLimit {
                ratio: r,
                predicted_deg: rows[0].predicted_deg,
                limit_deg: fit.limit_deg,
                lambda_m: fit.slope,
                masses_mg: rows.iter().map(|e| e.mass_mg).collect(),
                max_residual_deg: fit.max_residual_deg,
            })
        })
        .collect()
}

/// The size-limit rows: each ratio's θ∞ within 5° of Young's.
pub fn size_limit_checks(limits: &[SizeLimit]) -> Vec<Check> {
    limits
        .iter()
        .map(|l| {
            let masses: Vec<String> = l.masses_mg.iter().map(|m| format!("{m}")).collect();
            let mut c = Check::ratio(
                format!(
                    "large-drop equilibrium angle θ∞, s_fw M_fw = s_fn M_fw = {}·s_ff M_ff",
                    l.ratio
                ),
                l.limit_deg,
                l.predicted_deg,
                "°",
                (0.0, 0.0),
                format!(
                    "cos θ = cos θ∞ − λ/a fitted over the {} mg drops (a the contact radius): \
                     λ = {:.3} mm, largest residual {:.1}°",
                    masses.join(", "),
                    l.lambda_m * 1e3,
                    l.max_residual_deg
                ),
            );
            c.verdict = limit_verdict(l.limit_deg, l.predicted_deg);
            c
        })
        .collect()
}

/// A stable 10 mg drop at `ratio` (Young's angle 90°) that stopped at `above` and `below`
/// from its two starts: the record the tests of the judges build.
#[cfg(test)]
pub(crate) fn bracketed(ratio: f64, above: f64, below: f64) -> Equilibrium {
    Equilibrium {
        ratio,
        mass_mg: 10.0,
        contact_radius_m: f64::NAN,
        predicted_deg: 90.0,
        measured_deg: mean_cosine_angle_deg(above, below),
        spread_deg: 0.5 * (above - below),
        stable: true,
        from_above_deg: Some(above),
        from_below_deg: Some(below),
        first_layer_dx: None,
        traces: Vec::new(),
    }
}

/// One equilibrium run as a farm task: the drop of `cfg` (gravity off, s_fn = s_fw) at the
/// effective strength ratio `ratio`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquilibriumTask {
    pub cfg: Config,
    pub ratio: f64,
}

impl EquilibriumTask {
    /// The contact radius (m) of this run's drop at the angle `theta_deg`: its particles'
    /// volume (area per unit depth in 2D), n·m/ρ₀, as a cap.
    fn contact_radius_m(&self, theta_deg: f64) -> f64 {
        let c = &self.cfg;
        let n = crate::scene::fluid_count(c);
        cap_contact_radius(
            c.scene.dim,
            n as f64 * c.scene.particle_mass_kg / c.fluid.rho0,
            theta_deg,
        )
    }
}

impl crate::farm::Work for EquilibriumTask {
    type Out = Equilibrium;
    const KIND: &'static str = "validate-equilibrium";
    fn label(&self) -> String {
        format!(
            "the equilibrium run at ratio {} ({}D {} mg)",
            self.ratio, self.cfg.scene.dim, self.cfg.scene.mass_mg
        )
    }
    fn run(&self) -> Equilibrium {
        let (c, r) = (&self.cfg, self.ratio);
        let predicted = young_angle_deg(c);
        let res = run::simulate_any(c, false).map(|x| (x.summary, x.samples));
        match res {
            Ok((s, samples)) if s.stable => {
                let m = match s.angles.both() {
                    Some((a, b)) => ((a.deg + b.deg) / 2.0, (a.deg - b.deg).abs() / 2.0),
                    None => (f64::NAN, f64::NAN),
                };
                Equilibrium {
                    ratio: r,
                    mass_mg: c.scene.mass_mg,
                    contact_radius_m: self.contact_radius_m(m.0),
                    predicted_deg: predicted,
                    measured_deg: m.0,
                    spread_deg: m.1,
                    stable: true,
                    from_above_deg: None,
                    from_below_deg: None,
                    first_layer_dx: s.first_layer_dx,
                    traces: vec![AngleTrace::of_samples(&samples)],
                }
            }
            _ => Equilibrium {
                ratio: r,
                mass_mg: c.scene.mass_mg,
                contact_radius_m: f64::NAN,
                predicted_deg: predicted,
                measured_deg: f64::NAN,
                spread_deg: f64::NAN,
                stable: false,
                from_above_deg: None,
                from_below_deg: None,
                first_layer_dx: None,
                traces: Vec::new(),
            },
        }
    }
}

/// The equilibrium check's rows: each drop's angle within 5° of Young's (bracketed: and the
/// hysteresis window θ_A − θ_R at most [`BRACKET_DEG`], half the starts' span), and (with two
/// or more ratios) the angle falling with the ratio, among the drops of the first row's mass.
pub fn equilibrium_checks(eq: &[Equilibrium]) -> Vec<Check> {
    let mut checks = Vec::new();
    for e in eq {
        let mut c = Check::ratio(
            format!(
                "equilibrium angle, s_fw M_fw = s_fn M_fw = {}·s_ff M_ff, no gravity, {} mg",
                e.ratio, e.mass_mg
            ),
            e.measured_deg,
            e.predicted_deg,
            "°",
            (0.0, 0.0),
            match (e.from_above_deg, e.from_below_deg) {
                (Some(a), Some(b)) => format!(
                    "Young: cos θ = 2 (s_fw M_fw)/(s_ff M_ff) − 1; started {BRACKET_DEG}° above \
                     Young's the drop stops at {a:.1}° (advancing), below at {b:.1}° \
                     (receding); θ = arccos of their cosines' mean"
                ),
                _ if !e.stable => {
                    "Young: cos θ = 2 (s_fw M_fw)/(s_ff M_ff) − 1; unstable: a run blew up".into()
                }
                _ => format!(
                    "Young: cos θ = 2 (s_fw M_fw)/(s_ff M_ff) − 1; the two contact angles differ by ±{:.1}°",
                    e.spread_deg
                ),
            },
        );
        if let Some(x) = e.first_layer_dx {
            c.note.push_str(&format!(
                "; the first layer at {x:.3}Δx from the wall's face"
            ));
        }
        let moved = !e.pinned();
        if !moved {
            c.note.push_str(&format!(
                "; pinned: the window θ_A − θ_R = {:.1}° is more than half the starts' {:.0}°",
                2.0 * e.spread_deg,
                2.0 * BRACKET_DEG
            ));
        }
        c.verdict = Verdict::judge(
            e.measured_deg
                .is_finite()
                .then(|| (e.measured_deg - e.predicted_deg).abs() <= 5.0 && moved),
        );
        checks.push(c);
    }
    let first_mass: Vec<Equilibrium> = eq
        .iter()
        .filter(|e| Some(e.mass_mg) == eq.first().map(|f| f.mass_mg))
        .cloned()
        .collect();
    let eq = &first_mass[..];
    if eq.len() >= 2 {
        // more adhesion, a smaller angle: the angles fall with the ratio, each step by at least
        // a third of Young's (an angle that ignores adhesion fails)
        let falls = eq.windows(2).all(|w| {
            let (a, b) = (&w[0], &w[1]);
            let young = a.predicted_deg - b.predicted_deg;
            a.measured_deg - b.measured_deg >= young / 3.0
        });
        let first = eq.first().expect("two or more");
        let last = eq.last().expect("two or more");
        let mut c = Check::ratio(
            format!(
                "equilibrium angle falls with adhesion, ratios {}–{}, {} mg",
                first.ratio, last.ratio, first.mass_mg
            ),
            first.measured_deg - last.measured_deg,
            first.predicted_deg - last.predicted_deg,
            "°",
            (0.0, 0.0),
            "each step of the ratio lowers the angle by at least a third of Young's step",
        );
        c.verdict = Verdict::judge(
            eq.iter()
                .all(|e| e.measured_deg.is_finite())
                .then_some(falls),
        );
        checks.push(c);
    }
    checks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_cosine_angle_is_symmetric_about_90_and_idempotent() {
        assert!((mean_cosine_angle_deg(60.0, 120.0) - 90.0).abs() < 1e-12);
        assert!((mean_cosine_angle_deg(130.0, 130.0) - 130.0).abs() < 1e-12);
        // cos 48.4° = 0.664, cos 74.8° = 0.262: arccos 0.463 = 62.4°
        assert!((mean_cosine_angle_deg(48.4, 74.8) - 62.42).abs() < 0.01);
    }

    /// A hemisphere's (semicircle's) contact radius is its radius; a cap of 60° holds
    /// πR³(2 − 3/2 + 1/8)/3 = 5πR³/24 on a contact radius R sin 60°.
    #[test]
    fn the_cap_contact_radius_inverts_the_cap_volume() {
        let r: f64 = 1.7e-3;
        let pi = std::f64::consts::PI;
        let hemi = cap_contact_radius(3, 2.0 * pi * r.powi(3) / 3.0, 90.0);
        assert!((hemi / r - 1.0).abs() < 1e-12, "{hemi}");
        let semi = cap_contact_radius(2, 0.5 * pi * r * r, 90.0);
        assert!((semi / r - 1.0).abs() < 1e-12, "{semi}");
        let a60 = cap_contact_radius(3, 5.0 * pi * r.powi(3) / 24.0, 60.0);
        assert!((a60 / (r * 60f64.to_radians().sin()) - 1.0).abs() < 1e-12);
        // 2D segment of 60°: A = R²(π/3 − sin 60° cos 60°)
        let seg = r * r * (pi / 3.0 - 60f64.to_radians().sin() * 0.5);
        assert!(
            (cap_contact_radius(2, seg, 60.0) / (r * 60f64.to_radians().sin()) - 1.0).abs() < 1e-12
        );
        assert!(cap_contact_radius(3, 1e-9, 180.0).is_nan());
    }

    /// Drops that obey cos θ = cos θ∞ − λ/a give back θ∞ and λ with no residual; a limit 8°
    /// from Young's fails its row while every finite drop is reported on its own row.
    #[test]
    fn the_size_limit_recovers_the_modified_young_relation() {
        let (limit, lambda) = (114.0f64, 2.0e-4);
        let rows: Vec<Equilibrium> = [(10.0, 1.1e-3), (30.0, 1.7e-3), (90.0, 2.6e-3)]
            .iter()
            .map(|&(m, a)| {
                let th = (limit.to_radians().cos() - lambda / a).acos().to_degrees();
                Equilibrium {
                    ratio: 0.3,
                    mass_mg: m,
                    contact_radius_m: a,
                    predicted_deg: 113.6,
                    measured_deg: th,
                    spread_deg: 0.0,
                    stable: true,
                    from_above_deg: None,
                    from_below_deg: None,
                    first_layer_dx: None,
                    traces: Vec::new(),
                }
            })
            .collect();
        let l = size_limits(&rows);
        assert_eq!(l.len(), 1);
        assert!((l[0].limit_deg - limit).abs() < 1e-9, "{l:?}");
        assert!((l[0].lambda_m - lambda).abs() < 1e-12, "{l:?}");
        assert!(l[0].max_residual_deg < 1e-9);
        assert_eq!(l[0].masses_mg, vec![10.0, 30.0, 90.0]);
        assert_eq!(size_limit_checks(&l)[0].verdict, Verdict::Pass);
        let mut off = l[0].clone();
        off.limit_deg = 121.6;
        assert_eq!(size_limit_checks(&[off])[0].verdict, Verdict::Warn);
        // one size has no limit; a pinned drop is left out of the fit
        assert!(size_limits(&rows[..1]).is_empty());
        let mut stuck = rows.clone();
        (stuck[2].from_above_deg, stuck[2].from_below_deg) = (Some(140.0), Some(100.0));
        assert!(stuck[2].pinned() && !stuck[1].pinned());
        assert_eq!(size_limits(&stuck)[0].masses_mg, vec![10.0, 30.0]);
        let checks = equilibrium_checks(&rows);
        assert_eq!(
            checks.len(),
            3,
            "one row per drop, no falls row for one ratio"
        );
    }

    /// A bracketed drop passes within 5° of Young's with a window of at most half the starts'
    /// span; one that hardly left its starts fails even though their midpoint is Young's.
    #[test]
    fn a_pinned_bracket_fails_however_near_its_midpoint_is() {
        let row = |above: f64, below: f64| bracketed(0.5, above, below);
        let v = |e: Equilibrium| equilibrium_checks(&[e])[0].verdict;
        assert_eq!(v(row(101.4, 81.9)), Verdict::Pass);
        assert_eq!(v(row(114.1, 67.9)), Verdict::Warn);
        // midpoint 87.1°, window 26°
        assert_eq!(v(row(100.0, 74.0)), Verdict::Warn);
        // a narrow window 12° off
        assert_eq!(v(row(104.0, 100.0)), Verdict::Warn);
    }
}
