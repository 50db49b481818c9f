//! The checks' verdicts and the tables they are written as.

use super::*;

/// A check's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Warn,
    /// could not be measured (e.g. the droplet was not retained)
    NotApplicable,
}

impl Verdict {
    /// Pass or warn by a test's outcome; not applicable when there was nothing to test.
    pub fn judge(ok: Option<bool>) -> Self {
        match ok {
            Some(true) => Verdict::Pass,
            Some(false) => Verdict::Warn,
            None => Verdict::NotApplicable,
        }
    }
}

/// One row of the validation table.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub check: String,
    pub measured: f64,
    pub expected: f64,
    pub unit: String,
    pub ratio: f64,
    pub verdict: Verdict,
    pub note: String,
}

impl Check {
    /// A check that passes when measured/expected lies in [lo, hi].
    pub fn ratio(
        check: impl Into<String>,
        measured: f64,
        expected: f64,
        unit: &str,
        (lo, hi): (f64, f64),
        note: impl Into<String>,
    ) -> Self {
        let ratio = measured / expected;
        let verdict = Verdict::judge(ratio.is_finite().then(|| (lo..=hi).contains(&ratio)));
        Check {
            check: check.into(),
            measured,
            expected,
            unit: unit.into(),
            ratio,
            verdict,
            note: note.into(),
        }
    }

    /// A bare number that should lie strictly inside (lo, hi), with no reference to divide by
    /// (expected 0, no ratio): an intercept that should vanish, read against its scale.
    pub fn within(
        check: impl Into<String>,
        measured: f64,
        (lo, hi): (f64, f64),
        note: impl Into<String>,
    ) -> Self {
        Check {
            check: check.into(),
            measured,
            expected: 0.0,
            unit: String::new(),
            ratio: f64::NAN,
            verdict: Verdict::judge(
                measured
                    .is_finite()
                    .then_some(lo < measured && measured < hi),
            ),
            note: note.into(),
        }
    }
}

/// The table as Markdown.
pub fn markdown(checks: &[Check]) -> String {
    let mut s = String::from(
        "| check | measured | expected | unit | ratio | verdict | note |\n|---|---|---|---|---|---|---|\n",
    );
    let g = |v: f64| {
        if !v.is_finite() {
            "–".to_string()
        } else if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
            format!("{v:.3e}")
        } else {
            format!("{v:.4}")
        }
    };
    for c in checks {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            c.check,
            g(c.measured),
            g(c.expected),
            c.unit,
            g(c.ratio),
            match c.verdict {
                Verdict::Pass => "pass",
                Verdict::Warn => "WARN",
                Verdict::NotApplicable => "n/a",
            },
            c.note
        );
    }
    s
}

/// The validation as a Markdown document: title, table, what σ_eff means, the free drops the
/// Laplace rows are fitted to (the first seed's) and, with several seeds, each seed's routes.
pub fn document(v: &Validation, quick: bool) -> String {
    format!(
        "# Physical validation, {}D{}\n\n{}\nσ_eff is the surface tension the strengths produce (N/m); water's is {} N/m. The mean-field σ uses the lattice spacing Δx of the scene.\n\n{}",
        v.dim,
        if quick {
            " (quick: short runs, rough numbers)"
        } else {
            ""
        },
        markdown(&v.checks),
        WATER_SIGMA,
        free_drops_markdown(&v.laplace.drops)
    ) + &v
        .laplace_seeds
        .as_ref()
        .map_or(String::new(), |s| format!("\n{}", seeds_table(s)))
}

/// The free drops of the Laplace rows: radius, centre pressures with their standard errors,
/// the kinetic part, the centre's density error, the energy route's and the pressure tensor's σ,
/// and the tensor's normal pressure at R/2.
pub fn free_drops_markdown(drops: &[FreeDrop]) -> String {
    let mut s = String::from(
        "## The free drops\n\nCentre pressures: volume means (each particle weighted by m/ρ) over the particles within R/2 of the centre of mass, and means over the samples of the run's second half, ± their batch-mean standard errors; P_mech = P_press + P_pair + P_kin, the virials of the pressure and pair forces and the kinetic ρ (v − v̄)²/D of the leapfrog's staggered velocity; P_press would equal P_EOS if the discrete kernel identity held. σ_V: the pressure tensor's ∫(P_N − P_T) dV over the drop's surface; P_N(R/2): the normal pressure at R/2 that the tensor's anisotropy outside R/2 balances, (D − 1)∫(P_N − P_T)/r dr, which equals P_mech if the drop is in mechanical balance and its centre isotropic; each the mean over the same samples ± its standard error; \"on the contour\": the same two with each pair's share laid along the segment between its particles (Irving–Kirkwood) instead of split between its ends.\n\n| mass (mg) | particles | R (mm) | samples | P_EOS (Pa) | P_press (Pa) | P_mech (Pa) | P_N(R/2) (Pa) | P_N(R/2) on the contour (Pa) | P_kin (Pa) | ρ/ρ₀ − 1 | σ_E (N/m) | σ_V (N/m) | σ_V on the contour (N/m) | stable |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for d in drops {
        s += &format!(
            "| {:.3} | {} | {:.3} | {} | {:.1} ± {:.1} | {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} | {:.5} | {:.4} | {:.4} ± {:.4} | {:.4} ± {:.4} | {} |\n",
            d.mass_mg,
            d.n_fluid,
            d.radius_m * 1e3,
            d.samples,
            d.p_eos_pa,
            d.p_eos_se_pa,
            d.p_press_pa,
            d.p_mech_pa,
            d.p_mech_se_pa,
            d.p_normal_pa,
            d.p_normal_se_pa,
            d.p_normal_contour_pa,
            d.p_normal_contour_se_pa,
            d.p_kin_pa,
            d.centre_density_error,
            d.sigma_energy,
            d.sigma_virial,
            d.sigma_virial_se,
            d.sigma_virial_contour,
            d.sigma_virial_contour_se,
            if d.stable { "yes" } else { "no" }
        );
    }
    s
}

/// The table as CSV.
pub fn csv(checks: &[Check]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for c in checks {
        w.serialize(c).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}
