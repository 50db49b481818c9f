//! Contact angles from particle positions. Knows nothing of the solver: input is fluid
//! positions (one frame, or the frames of an averaging window), the wall plane x = x_w (the
//! wall's liquid-side surface), "up" = the last axis, in 3D the lateral axis y.
//!
//! Two readers, one type each behind [`AngleReader`], chosen by [`Method`]
//! (`measure.method`, `measure --method`):
//! - [`DropShape`] (`drop-shape`, the default): fits one Young–Laplace profile to the whole
//!   interface of the section, forward-modelling the smoothing of the particle indicator, and
//!   reads both angles where the fitted profile meets the wall (drop-shape analysis, as
//!   experimental tensiometers do);
//! - [`CircleWindows`] (`circle`): circles fitted to the half level of the smoothed indicator in
//!   windows around each contact point.
//!
//! Every angle comes with a standard uncertainty (1σ): the interval ±2σ is meant to hold the
//! true angle 95 % of the time, and `docs/measurement.md` gives the measured coverage on
//! Young–Laplace droplets ([`synthetic`]).

pub mod accuracy;
pub mod circle;
pub mod drop_shape;
pub mod first_layer;
pub mod job;
pub mod kernel;
pub mod motion;
pub mod status;
pub mod synthetic;
pub mod young_laplace;

pub use circle::CircleWindows;
pub use drop_shape::DropShape;

use crate::sph::neighbours::CellGrid;
use serde::{Deserialize, Serialize};

/// Which reader measures the angles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// drop-shape analysis: one Young–Laplace profile fitted to the whole section
    #[default]
    DropShape,
    /// circles fitted to the smoothed interface in windows around each contact point
    Circle,
}

impl Method {
    /// The name used in configuration files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::DropShape => "drop-shape",
            Method::Circle => "circle",
        }
    }
}

/// How to measure: the reader and what every reader needs.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureOptions {
    pub method: Method,
    /// the wall's liquid-side plane x = x_w (m)
    pub wall_x: f64,
    /// the circle reader's 3D side-view slab width, in particle spacings
    pub slab_width: f64,
    /// the drop-shape reader's bootstrap replicates (0: no bootstrap)
    pub bootstrap: usize,
    /// the drop-shape reader's sections on each side of the 3D mid-plane
    pub planes: usize,
}

impl Default for MeasureOptions {
    fn default() -> Self {
        Self {
            method: Method::default(),
            wall_x: 0.0,
            slab_width: 1.5,
            bootstrap: 0,
            planes: DropShape::default().planes,
        }
    }
}

/// One contact angle with where it was read.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ContactAngle {
    /// angle through the liquid (degrees)
    pub deg: f64,
    /// its standard uncertainty (degrees)
    pub err_deg: f64,
    /// the contact point on the wall plane (x, up) (m)
    pub contact_m: [f64; 2],
    /// how many fits went into it (window fits, or bootstrap replicates)
    pub fits: usize,
}

/// Both angles of a droplet.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Angles {
    /// receding angle θR at the upper contact point
    pub receding: ContactAngle,
    /// advancing angle θA at the lower contact point
    pub advancing: ContactAngle,
    /// distance between the contact points (m)
    pub contact_length_m: f64,
    /// particle spacing Δ (m)
    pub spacing_m: f64,
    /// particles in the side view, and how many interface (or grid) points were fitted
    pub n_profile: usize,
    pub n_surface: usize,
    /// a one-particle film along the wall beyond the upper and the lower contact point (m)
    pub film_above_m: f64,
    pub film_below_m: f64,
    /// the drop-shape fit's rms residual as a fraction of the bulk indicator
    pub misfit: f64,
    /// iterations of the drop-shape fit
    pub iterations: usize,
    /// frames read jointly
    pub frames: usize,
    /// sections whose profile needed the drop-shape reader's quadratic curvature term
    pub quadratic: usize,
    /// the fitted interface of the last frame's mid-plane section, from the lower to the
    /// upper contact point (x, up) (m); empty for the circle reader
    pub profile_m: Vec<[f64; 2]>,
}

impl Angles {
    /// The two angles with their uncertainties, as the records hold them.
    pub fn readings(&self) -> crate::results::Readings {
        let r = |c: &ContactAngle| Some(crate::results::Reading::new(c.deg, c.err_deg));
        crate::results::Readings::new(r(&self.receding), r(&self.advancing))
    }
}

/// Why an angle could not be read.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum MeasureError {
    #[error("too few particles to measure ({0}; at least 20 are needed)")]
    TooFewParticles(usize),
    #[error("no particle is within 1.5 particle spacings of the wall plane x = {0} m")]
    NoWallContact(f64),
    #[error("the {0} contact angle could not be fitted: {1}")]
    FitFailed(&'static str, String),
    #[error("no droplet profile could be fitted to the section: {0}")]
    ProfileFailed(String),
}

/// A contact-angle reader: one frame, or the frames of an averaging window together.
pub trait AngleReader {
    /// Both angles of one droplet (fluid positions in `D` dimensions, metres).
    fn read_frame<const D: usize>(&self, pts: &[[f64; D]]) -> Result<Angles, MeasureError>;

    /// Both angles of the frames of an averaging window. By default every frame is read on
    /// its own and the readings are averaged ([`window_mean`]).
    fn read_window<const D: usize>(&self, frames: &[&[[f64; D]]]) -> Result<Angles, MeasureError> {
        let readings: Vec<Result<Angles, MeasureError>> =
            frames.iter().map(|f| self.read_frame(f)).collect();
        window_mean(&readings)
    }

    /// One frame of a run's time series, where the reader may start from the previous
    /// frame's fit (`warm`) and read less than for a reported angle. By default
    /// [`AngleReader::read_frame`].
    fn read_series_frame<const D: usize>(
        &self,
        pts: &[[f64; D]],
        warm: &mut Option<drop_shape::Warm>,
    ) -> Result<Angles, MeasureError> {
        let _ = warm;
        self.read_frame(pts)
    }

    /// A window of a run's frames, started from the time series' last fit (left as it was)
    /// and with `bootstrap` replicates where the reader has them. By default
    /// [`AngleReader::read_window`].
    fn read_series_window<const D: usize>(
        &self,
        frames: &[&[[f64; D]]],
        bootstrap: usize,
        warm: &Option<drop_shape::Warm>,
    ) -> Result<Angles, MeasureError> {
        let _ = (bootstrap, warm);
        self.read_window(frames)
    }
}

impl AngleReader for CircleWindows {
    fn read_frame<const D: usize>(&self, pts: &[[f64; D]]) -> Result<Angles, MeasureError> {
        CircleWindows::read_frame(self, pts)
    }
}

impl AngleReader for DropShape {
    fn read_frame<const D: usize>(&self, pts: &[[f64; D]]) -> Result<Angles, MeasureError> {
        self.read(&[pts])
    }

    fn read_window<const D: usize>(&self, frames: &[&[[f64; D]]]) -> Result<Angles, MeasureError> {
        self.read(frames)
    }

    /// The 3D mid-plane alone, from the last frame's fit: cheaper and noisier than a window.
    fn read_series_frame<const D: usize>(
        &self,
        pts: &[[f64; D]],
        warm: &mut Option<drop_shape::Warm>,
    ) -> Result<Angles, MeasureError> {
        DropShape {
            planes: 0,
            ..self.clone()
        }
        .read_warm(&[pts], warm)
    }

    fn read_series_window<const D: usize>(
        &self,
        frames: &[&[[f64; D]]],
        bootstrap: usize,
        warm: &Option<drop_shape::Warm>,
    ) -> Result<Angles, MeasureError> {
        let mut warm = warm.clone();
        DropShape {
            bootstrap,
            ..self.clone()
        }
        .read_warm(frames, &mut warm)
    }
}

/// Evaluates `$body` with `$r` bound to the reader `$opts` configures: the one dispatch on
/// [`Method`], so a new reader is one type implementing [`AngleReader`] and one arm here.
macro_rules! with_reader {
    ($opts:expr, $r:ident => $body:expr) => {
        match $opts.method {
            Method::DropShape => {
                let $r = $opts.drop_shape();
                $body
            }
            Method::Circle => {
                let $r = $opts.circle();
                $body
            }
        }
    };
}

impl MeasureOptions {
    /// The circle reader with these options.
    pub fn circle(&self) -> CircleWindows {
        CircleWindows {
            wall_x: self.wall_x,
            slab_width: self.slab_width,
            ..Default::default()
        }
    }

    /// The drop-shape reader with these options.
    pub fn drop_shape(&self) -> DropShape {
        DropShape {
            wall_x: self.wall_x,
            bootstrap: self.bootstrap,
            planes: self.planes,
            ..Default::default()
        }
    }
}

/// A reader for the consecutive frames of one run: the drop-shape reader starts each frame
/// from the last one's fit (a few iterations instead of a fit from the first guess).
pub struct Session {
    opts: MeasureOptions,
    warm: Option<drop_shape::Warm>,
}

impl Session {
    pub fn new(opts: MeasureOptions) -> Self {
        Self { opts, warm: None }
    }

    /// Both angles of the next frame (the drop-shape reader on the 3D mid-plane alone: a time
    /// series' reading, cheaper and noisier than the window's).
    pub fn read_frame<const D: usize>(&mut self, pts: &[[f64; D]]) -> Result<Angles, MeasureError> {
        let warm = &mut self.warm;
        with_reader!(self.opts, r => r.read_series_frame(pts, warm))
    }

    /// Both angles of an averaging window's frames, with `bootstrap` replicates for the
    /// drop-shape reader's uncertainty.
    pub fn read_window<const D: usize>(
        &mut self,
        frames: &[&[[f64; D]]],
        bootstrap: usize,
    ) -> Result<Angles, MeasureError> {
        let warm = &self.warm;
        with_reader!(self.opts, r => r.read_series_window(frames, bootstrap, warm))
    }
}

/// Both angles of one frame with the chosen reader.
pub fn measure<const D: usize>(
    pts: &[[f64; D]],
    opts: &MeasureOptions,
) -> Result<Angles, MeasureError> {
    with_reader!(opts, r => r.read_frame(pts))
}

/// Both angles of an averaging window's frames with the chosen reader.
pub fn measure_window<const D: usize>(
    frames: &[&[[f64; D]]],
    opts: &MeasureOptions,
) -> Result<Angles, MeasureError> {
    with_reader!(opts, r => r.read_window(frames))
}

/// The mean of per-frame readings (the frames that could be read): each angle's mean, with the
/// standard uncertainty √(sd²/n + mean per-frame uncertainty²) (the scatter of the frames'
/// mean, and the readings' own uncertainty, which the frames share and averaging does not
/// reduce). The contact points and the rest are means too; the first error if none was read.
pub fn window_mean(readings: &[Result<Angles, MeasureError>]) -> Result<Angles, MeasureError> {
    let ok: Vec<&Angles> = readings.iter().filter_map(|r| r.as_ref().ok()).collect();
    let Some(first) = ok.first() else {
        return Err(readings
            .iter()
            .find_map(|r| r.as_ref().err().cloned())
            .unwrap_or(MeasureError::TooFewParticles(0)));
    };
    let n = ok.len() as f64;
    let mean = |f: &dyn Fn(&Angles) -> f64| ok.iter().map(|a| f(a)).sum::<f64>() / n;
    let angle = |f: &dyn Fn(&Angles) -> &ContactAngle| {
        let (m, var) = crate::stats::mean_and_variance(ok.iter().map(|a| f(a).deg))
            .expect("at least one reading");
        let own = ok.iter().map(|a| f(a).err_deg).sum::<f64>() / n;
        let sem2 = if ok.len() > 1 { var / n } else { 0.0 };
        ContactAngle {
            deg: m,
            err_deg: (sem2 + own * own).sqrt(),
            contact_m: [
                f(first).contact_m[0],
                ok.iter().map(|a| f(a).contact_m[1]).sum::<f64>() / n,
            ],
            fits: ok.iter().map(|a| f(a).fits).sum(),
        }
    };
    Ok(Angles {
        receding: angle(&|a| &a.receding),
        advancing: angle(&|a| &a.advancing),
        contact_length_m: mean(&|a| a.contact_length_m),
        spacing_m: mean(&|a| a.spacing_m),
        n_profile: first.n_profile,
        n_surface: first.n_surface,
        film_above_m: mean(&|a| a.film_above_m),
        film_below_m: mean(&|a| a.film_below_m),
        misfit: mean(&|a| a.misfit),
        iterations: ok.iter().map(|a| a.iterations).sum(),
        frames: ok.len(),
        quadratic: ok.iter().map(|a| a.quadratic).sum(),
        profile_m: ok.last().map(|a| a.profile_m.clone()).unwrap_or_default(),
    })
}

/// Median nearest-neighbour distance.
pub fn spacing<const D: usize>(pts: &[[f64; D]]) -> f64 {
    spacing_sampled(pts, usize::MAX)
}

/// Median nearest-neighbour distance of at most `max` particles (every k-th, k the smallest
/// stride that keeps their number within `max`), each to its nearest among all.
pub fn spacing_sampled<const D: usize>(pts: &[[f64; D]], max: usize) -> f64 {
    let (lo, hi) = crate::sph::vector::bounds(pts);
    let vol: f64 = (0..D).map(|d| (hi[d] - lo[d]).max(1e-12)).product();
    let guess = (vol / pts.len() as f64).powf(1.0 / D as f64);
    let stride = pts.len().div_ceil(max.max(1)).max(1);
    let mut radius = 2.0 * guess;
    loop {
        let grid = CellGrid::build(pts, radius);
        let mut nn: Vec<f64> = pts
            .iter()
            .enumerate()
            .step_by(stride)
            .filter_map(|(i, p)| {
                let mut best = f64::INFINITY;
                grid.for_each_within(p, radius, |j, r| {
                    if j as usize != i && r > 0.0 {
                        best = best.min(r);
                    }
                });
                best.is_finite().then_some(best)
            })
            .collect();
        if nn.len() * 2 * stride >= pts.len() {
            nn.sort_by(f64::total_cmp);
            return nn[nn.len() / 2];
        }
        radius *= 2.0;
    }
}

/// The x–up side view of a 3D droplet: the slab of width `width` (m) around the mean y.
pub fn side_view(pts: &[[f64; 3]], width: f64) -> Vec<[f64; 2]> {
    let yc = pts.iter().map(|p| p[1]).sum::<f64>() / pts.len() as f64;
    pts.iter()
        .filter(|p| (p[1] - yc).abs() <= 0.5 * width)
        .map(|p| [p[0], p[2]])
        .collect()
}

/// The side-view particles of a frame, as the figures show them: all of them in 2D, the
/// mid-plane slab of `slab_width` spacings in 3D.
pub fn section<const D: usize>(pts: &[[f64; D]], slab_width: f64) -> Vec<[f64; 2]> {
    CircleWindows {
        slab_width,
        ..Default::default()
    }
    .profile(pts)
    .0
}
