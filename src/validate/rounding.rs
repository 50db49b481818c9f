//! In 2D, a square block without wall or gravity rounding to a disc (caliper ratio).

use super::*;

/// The block-rounding run's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rounding {
    /// largest over smallest width of the particle cloud over 36 directions ([`caliper_ratio`])
    /// at the start and at the end
    pub caliper_ratio_start: f64,
    pub caliper_ratio: f64,
    /// the caliper ratio's mean, least and largest value over the run's last `window_s`
    /// ([`rounding_window`]: one period of the rounded block's l = 2 oscillation), read
    /// `readings` times at equal intervals
    pub caliper_ratio_mean: f64,
    pub caliper_ratio_min: f64,
    pub caliper_ratio_max: f64,
    pub window_s: f64,
    pub readings: usize,
    /// where a run that blew up did so: the time (s) and the solver's words
    pub blew_up: Option<(f64, String)>,
}

impl Rounding {
    /// The block ran to its end.
    pub fn stable(&self) -> bool {
        self.blew_up.is_none()
    }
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

/// The block's configuration: the parameter set's fluid as a square of 20 × 20 particles
/// without wall or gravity, run to `t_end`.
fn block_config(base: &Config, t_end: f64) -> Config {
    let mut c = base.without_wall();
    c.fluid.g = 0.0;
    c.scene.n_particles = 400;
    // the check is whether a square rounds: it starts as one whatever the scheme's start
    c.scene.start = crate::config::StartShape::Block;
    c.run.t_end = t_end;
    c.run.t_gravity = 0.0;
    c
}

/// The time over which the block's shape is averaged: one period 2π/ω₂ of the l = 2
/// oscillation of a disc of the block's area (ω₂² = 6σ/(ρR³), [`rayleigh_omega`], σ the
/// set's mean-field tension), at most half the run. A square that rounds overshoots and
/// oscillates: a low-viscosity liquid's block swings between elongations of 5–15 % for longer
/// than 0.05 s, so the caliper ratio at one instant reads the swing's phase (docs/physics.md,
/// finding 27); over a whole period the phase averages out and a square that stays a square
/// still reads its own ratio.
pub fn rounding_window(cfg: &Config, n_particles: usize, t_end: f64) -> f64 {
    let r = equivalent_radius(2, n_particles, cfg);
    let period = mean_field_sigma(cfg)
        .filter(|s| *s > 0.0)
        .map(|s| 2.0 * std::f64::consts::PI / rayleigh_omega(2, s, cfg.fluid.rho0, r));
    period.map_or(0.5 * t_end, |p| p.min(0.5 * t_end))
}

/// A square 2D block of the parameter set's fluid (20 × 20 particles) without wall or gravity
/// over `t_end`: a liquid rounds to a disc, a pinned lattice stays a square. The caliper ratio
/// is read at 50 equal steps over the last [`rounding_window`] and at the end.
pub fn block_rounding(base: &Config, t_end: f64) -> Result<Rounding, String> {
    const READINGS: usize = 50;
    let c = block_config(base, t_end);
    let (mut sim, _) = run::setup::<2>(&c).map_err(|e| e.to_string())?;
    let start = caliper_ratio(&sim.fluid.pos);
    let window_s = rounding_window(&c, sim.fluid.len(), t_end);
    let eps = 1e-6 * c.sph.dt;
    let every = window_s / READINGS as f64;
    let mut next = t_end - window_s + every;
    let mut readings = Vec::with_capacity(READINGS);
    let mut blew_up = None;
    while sim.time() < t_end - eps {
        if let Err(e) = sim.step() {
            blew_up = Some((sim.time(), e.to_string()));
            break;
        }
        if sim.time() >= next - eps {
            readings.push(caliper_ratio(&sim.fluid.pos));
            next += every;
        }
    }
    let mean = match readings.len() {
        0 => f64::NAN,
        n => readings.iter().sum::<f64>() / n as f64,
    };
    let fold = |f: fn(f64, f64) -> f64, init: f64| readings.iter().copied().fold(init, f);
    Ok(Rounding {
        caliper_ratio_start: start,
        caliper_ratio: caliper_ratio(&sim.fluid.pos),
        caliper_ratio_mean: mean,
        caliper_ratio_min: fold(f64::min, f64::INFINITY),
        caliper_ratio_max: fold(f64::max, f64::NEG_INFINITY),
        window_s,
        readings: readings.len(),
        blew_up,
    })
}

/// The rounding check's row (2D): the block's caliper ratio, averaged over the last period of
/// its oscillation before `t` s, at most 1.1; a block that blew up fails.
pub fn rounding_check(r: &Rounding, t: f64) -> Check {
    let note = match &r.blew_up {
        Some((at, why)) => format!("blew up at t = {at:.5} s: {why}"),
        None => format!(
            "mean of {} readings over the last {:.4} s (one l = 2 period of the disc at the \
             mean-field σ); {:.3}–{:.3} over it, {:.3} at the end, {:.3} at the start (a \
             square: √2); a disc reads 1",
            r.readings,
            r.window_s,
            r.caliper_ratio_min,
            r.caliper_ratio_max,
            r.caliper_ratio,
            r.caliper_ratio_start
        ),
    };
    let mut c = Check::ratio(
        format!(
            "a square block without wall or gravity rounds: caliper max/min over the last \
             period before {t} s, mean"
        ),
        r.caliper_ratio_mean,
        1.0,
        "",
        (0.0, 1.1),
        note,
    );
    c.verdict = Verdict::judge(Some(r.stable() && r.caliper_ratio_mean <= 1.1));
    c
}
