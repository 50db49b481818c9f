//! In 2D, a square block without wall or gravity rounding to a disc (caliper ratio).

use super::*;

/// The block-rounding run's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rounding {
    /// largest over smallest width of the particle cloud over 36 directions, at the start and
    /// at the end
    pub caliper_ratio_start: f64,
    pub caliper_ratio: f64,
    pub stable: bool,
}

/// Largest over smallest width of a 2D point cloud over 36 directions: √2 for a square, 1 for
/// a disc.
pub fn caliper_ratio(pts: &[[f64; 2]]) -> f64 {
    let widths: Vec<f64> = (0..36)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 36.0;
            let (c, s) = (a.cos(), a.sin());
            let proj = pts.iter().map(|p| p[0] * c + p[1] * s);
            let (lo, hi) = proj.fold((f64::INFINITY, f64::NEG_INFINITY), |m, v| {
                (m.0.min(v), m.1.max(v))
            });
            hi - lo
        })
        .collect();
    let max = widths.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = widths.iter().cloned().fold(f64::INFINITY, f64::min);
    max / min
}

/// The block-rounding run ([`block_rounding`]) as a farm task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RoundingTask {
    pub base: Config,
    pub t_end: f64,
}

impl crate::farm::Work for RoundingTask {
    type Out = Result<Rounding, String>;
    const KIND: &'static str = "validate-rounding";
    fn label(&self) -> String {
        "the 2D block's rounding".into()
    }
    fn run(&self) -> Self::Out {
        block_rounding(&self.base, self.t_end)
    }
}

/// A square 2D block of the parameter set's fluid (20 × 20 particles) without wall or gravity
/// over `t_end`: a liquid rounds to a disc, a pinned lattice stays a square.
pub fn block_rounding(base: &Config, t_end: f64) -> Result<Rounding, String> {
    let mut c = base.without_wall();
    c.fluid.g = 0.0;
    c.scene.n_particles = 400;
    // the check is whether a square rounds: it starts as one whatever the scheme's start
    c.scene.start = crate::config::StartShape::Block;
    c.run.t_end = t_end;
    c.run.t_gravity = 0.0;
    c.measure.angles_in_timeseries = false;
    let (sim0, _) = run::setup::<2>(&c).map_err(|e| e.to_string())?;
    let start = caliper_ratio(&sim0.fluid.pos);
    let r =
        run::simulate::<2>(&c, &RunOptions::default(), &mut |_| {}).map_err(|e| e.to_string())?;
    Ok(Rounding {
        caliper_ratio_start: start,
        caliper_ratio: caliper_ratio(&r.sim.fluid.pos),
        stable: r.summary.stable,
    })
}

/// The rounding check's row (2D): the block's caliper ratio after `t` s at most 1.1.
pub fn rounding_check(r: &Rounding, t: f64) -> Check {
    let mut c = Check::ratio(
        format!(
            "a square block without wall or gravity rounds: caliper max/min after {} s",
            t
        ),
        r.caliper_ratio,
        1.0,
        "",
        (0.0, 1.1),
        format!(
            "{:.3} at the start (a square: √2); a disc reads 1",
            r.caliper_ratio_start
        ),
    );
    c.verdict = Verdict::judge(Some(r.caliper_ratio <= 1.1));
    c
}
