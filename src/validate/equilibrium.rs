//! The equilibrium angle on a uniformly wetted wall without gravity against Young's relation.

use super::*;

/// One equilibrium-angle run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Equilibrium {
    pub ratio: f64,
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
/// (∫q⁴f in 3D, ∫q³f in 2D; the wall lattice has the fluid's spacing), so with one profile for
/// both cos θ = 2 s_fw/s_ff − 1.
pub fn young_angle_deg(cfg: &Config) -> f64 {
    let k = if cfg.scene.dim == 3 { 4 } else { 3 };
    let ratio = cfg.surface.s_fw * profile_moment(fw_profile(cfg), k)
        / (cfg.surface.s_ff * profile_moment(ff_profile(cfg), k));
    (2.0 * ratio - 1.0).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Drops on a uniformly wetted wall without gravity at the effective strength ratios
/// `ratios` = (s_fw M_fw)/(s_ff M_ff) (just s_fw/s_ff with one profile for both), s_fn = s_fw.
/// A block start gives one run per ratio; a cap start two, begun [`BRACKET_DEG`] above and
/// below Young's angle.
pub fn equilibrium(base: &Config, mass_mg: f64, ratios: &[f64], t_end: f64) -> Vec<Equilibrium> {
    let k = if base.scene.dim == 3 { 4 } else { 3 };
    let moments = profile_moment(ff_profile(base), k) / profile_moment(fw_profile(base), k);
    let bracket = base.scene.start == crate::config::StartShape::Cap;
    let mut tasks: Vec<EquilibriumTask> = Vec::new();
    for &r in ratios {
        let mut c = base.clone();
        c.scene.mass_mg = mass_mg;
        c.fluid.g = 0.0;
        // with one profile for both the moments cancel exactly: s_fw = r·s_ff
        let s = if ff_profile(base) == fw_profile(base) {
            r * c.surface.s_ff
        } else {
            r * c.surface.s_ff * moments
        };
        c.surface.s_fw = s;
        c.surface.s_fn = s;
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
    let runs = crate::farm::map(&tasks, |_, _| {});
    if !bracket {
        return runs;
    }
    runs.chunks(2)
        .map(|pair| {
            let (above, below) = (&pair[0], &pair[1]);
            let stable = above.stable && below.stable;
            let (a, b) = (above.measured_deg, below.measured_deg);
            Equilibrium {
                ratio: above.ratio,
                predicted_deg: above.predicted_deg,
                measured_deg: if stable {
                    mean_cosine_angle_deg(a, b)
                } else {
                    f64::NAN
                },
                spread_deg: if stable { 0.5 * (a - b) } else { f64::NAN },
                stable,
                from_above_deg: above.stable.then_some(a),
                from_below_deg: below.stable.then_some(b),
            }
        })
        .collect()
}

/// One equilibrium run as a farm task: the drop of `cfg` (gravity off, s_fn = s_fw) at the
/// effective strength ratio `ratio`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquilibriumTask {
    pub cfg: Config,
    pub ratio: f64,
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
        let res = run::simulate_any(c, false).map(|x| x.summary);
        match res {
            Ok(s) if s.stable => {
                let m = match s.angles.both() {
                    Some((a, b)) => ((a.deg + b.deg) / 2.0, (a.deg - b.deg).abs() / 2.0),
                    None => (f64::NAN, f64::NAN),
                };
                Equilibrium {
                    ratio: r,
                    predicted_deg: predicted,
                    measured_deg: m.0,
                    spread_deg: m.1,
                    stable: true,
                    from_above_deg: None,
                    from_below_deg: None,
                }
            }
            _ => Equilibrium {
                ratio: r,
                predicted_deg: predicted,
                measured_deg: f64::NAN,
                spread_deg: f64::NAN,
                stable: false,
                from_above_deg: None,
                from_below_deg: None,
            },
        }
    }
}

/// The equilibrium check's rows: each ratio's angle within 5° of Young's (bracketed: and the
/// hysteresis window θ_A − θ_R at most [`BRACKET_DEG`], half the starts' span), and (with two
/// or more ratios) the angle falling with the ratio.
pub fn equilibrium_checks(eq: &[Equilibrium]) -> Vec<Check> {
    let mut checks = Vec::new();
    for e in eq {
        let mut c = Check::ratio(
            format!(
                "equilibrium angle, s_fw M_fw = s_fn M_fw = {}·s_ff M_ff, no gravity",
                e.ratio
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
                _ => format!(
                    "Young: cos θ = 2 (s_fw M_fw)/(s_ff M_ff) − 1; the two contact angles differ by ±{:.1}°",
                    e.spread_deg
                ),
            },
        );
        // a bracketed drop that moved less than half-way from both starts is pinned: the
        // midpoint of symmetric starts about Young's angle would then say nothing
        let moved = match (e.from_above_deg, e.from_below_deg) {
            (Some(a), Some(b)) => a - b <= BRACKET_DEG,
            _ => true,
        };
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
                "equilibrium angle falls with adhesion, ratios {}–{}",
                first.ratio, last.ratio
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

    /// A bracketed drop passes within 5° of Young's with a window of at most half the starts'
    /// span; one that hardly left its starts fails even though their midpoint is Young's.
    #[test]
    fn a_pinned_bracket_fails_however_near_its_midpoint_is() {
        let row = |above: f64, below: f64| Equilibrium {
            ratio: 0.5,
            predicted_deg: 90.0,
            measured_deg: mean_cosine_angle_deg(above, below),
            spread_deg: 0.5 * (above - below),
            stable: true,
            from_above_deg: Some(above),
            from_below_deg: Some(below),
        };
        let v = |e: Equilibrium| equilibrium_checks(&[e])[0].verdict;
        assert_eq!(v(row(101.4, 81.9)), Verdict::Pass);
        assert_eq!(v(row(114.1, 67.9)), Verdict::Warn);
        // midpoint 87.1°, window 26°
        assert_eq!(v(row(100.0, 74.0)), Verdict::Warn);
        // a narrow window 12° off
        assert_eq!(v(row(104.0, 100.0)), Verdict::Warn);
    }
}
