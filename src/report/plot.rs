//! Figures with plotters, drawn with an embedded font (DejaVu Sans from the `dejavu` crate), so
//! no system fonts are needed: θR and θA against mass (thesis figures 4.6, 4.7, 4.13, 4.14).

use super::detail::Detail;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // the bytes are a valid TrueType font shipped by the crate
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// The legend every figure draws: a framed, lightly opaque box of the series labels.
fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
}

/// One curve of an angle-against-mass figure: (mass mg, angle °, optional ± °).
pub struct Series<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64, Option<f64>)>,
    pub color: RGBColor,
    /// join the points with a line (a series of measured curves) or show markers only
    pub line: bool,
}

fn draw_vs_mass<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    series: &[Series],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let all: Vec<(f64, f64, Option<f64>)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    if all.is_empty() {
        return Err("nothing to plot".into());
    }
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, y, e) in &all {
        let e = e.unwrap_or(0.0);
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(y - e);
        y1 = y1.max(y + e);
    }
    let (x0, x1) = (x0 - 2.5, x1 + 2.5);
    let pad = 0.1 * (y1 - y0).max(5.0);
    let (y0, y1) = ((y0 - pad).max(0.0), (y1 + pad).min(180.0));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("droplet mass (mg)")
        .y_desc("angle (°)")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    for s in series {
        let color = s.color;
        let mut pts = s.points.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let line: Vec<(f64, f64)> = if s.line {
            pts.iter().map(|p| (p.0, p.1)).collect()
        } else {
            Vec::new()
        };
        chart
            .draw_series(LineSeries::new(line, color.stroke_width(2)))
            .map_err(err)?
            .label(s.label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.0, p.1), 4, color.filled())),
            )
            .map_err(err)?;
        chart
            .draw_series(pts.iter().filter_map(|p| {
                p.2.map(|e| {
                    ErrorBar::new_vertical(p.0, p.1 - e, p.1, p.1 + e, color.stroke_width(1), 8)
                })
            }))
            .map_err(err)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 15)?;
    root.present().map_err(err)
}

/// Something drawable on any plotters backend.
trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

/// Write a figure as `<stem>.png` and `<stem>.svg`, each drawn into a temporary file first and
/// renamed, so an interrupted report never leaves half a figure.
fn save<F: Figure>(stem: &Path, fig: &F) -> Result<(), String> {
    register_font();
    let dir = stem.parent().unwrap_or(Path::new("."));
    let name = stem
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let io = |e: std::io::Error| format!("{}: {e}", stem.display());
    let png_tmp = dir.join(format!(".{name}.tmp.png"));
    let svg_tmp = dir.join(format!(".{name}.tmp.svg"));
    fig.draw(BitMapBackend::new(&png_tmp, fig.size()).into_drawing_area())?;
    fig.draw(SVGBackend::new(&svg_tmp, fig.size()).into_drawing_area())?;
    // appended, not `with_extension`: a stem such as `side_m12.5` keeps its `.5`
    std::fs::rename(&png_tmp, dir.join(format!("{name}.png"))).map_err(io)?;
    std::fs::rename(&svg_tmp, dir.join(format!("{name}.svg"))).map_err(io)?;
    Ok(())
}

struct VsMass<'a> {
    title: &'a str,
    series: &'a [Series<'a>],
}

impl Figure for VsMass<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        draw_vs_mass(root, self.title, self.series)
    }
}

/// θR or θA against mass (figures 4.6, 4.7, 4.13, 4.14), as `<stem>.png` and `<stem>.svg`.
pub fn angle_vs_mass(stem: &Path, title: &str, series: &[Series]) -> Result<(), String> {
    save(stem, &VsMass { title, series })
}

const RECEDING: RGBColor = RGBColor(31, 119, 180);
const ADVANCING: RGBColor = RGBColor(214, 39, 40);
const GREY: RGBColor = RGBColor(120, 120, 120);

/// θR and θA of one simulation against time (figures 4.15–4.19), with the experimental angles
/// as dashed lines, gravity's switch-on and the averaging window of the reported angles.
pub struct AngleVsTime<'a> {
    pub title: String,
    pub detail: &'a Detail,
    /// experimental (θR, θA) (°), if there is data for this mass
    pub experiment: Option<(f64, f64)>,
}

impl Figure for AngleVsTime<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 500)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let d = self.detail;
        let ms = |t: f64| t * 1e3;
        let pick = |r: bool| -> Vec<(f64, f64)> {
            d.series
                .iter()
                .filter_map(|s| s.angles.get(r).map(|a| (ms(s.t_s), a.deg)))
                .collect()
        };
        let (rec, adv) = (pick(true), pick(false));
        let mut ys: Vec<f64> = rec.iter().chain(&adv).map(|p| p.1).collect();
        if let Some((r, a)) = self.experiment {
            ys.extend([r, a]);
        }
        if ys.is_empty() {
            return Err("no angle was measured over time".into());
        }
        let y0 = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let y1 = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // room above the curves for the legend
        let (y0, y1) = ((y0 - 10.0).max(0.0), y1 + 10.0 + 0.5 * (y1 - y0 + 20.0));
        let x1 = ms(d.t_end_s).max(1e-6);
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (ms)")
            .y_desc("contact angle (°)")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        chart
            .draw_series([Rectangle::new(
                [(ms(d.t_window_s), y0), (x1, y1)],
                GREY.mix(0.15).filled(),
            )])
            .map_err(err)?
            .label("averaging window")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], GREY.mix(0.3).filled()));
        if d.t_gravity_s > 0.0 {
            chart
                .draw_series(DashedLineSeries::new(
                    [(ms(d.t_gravity_s), y0), (ms(d.t_gravity_s), y1)],
                    4,
                    4,
                    GREY.stroke_width(1),
                ))
                .map_err(err)?
                .label("gravity on")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], GREY));
        }
        for (pts, color, label, exp) in [
            (&rec, RECEDING, "θR simulated", self.experiment.map(|e| e.0)),
            (
                &adv,
                ADVANCING,
                "θA simulated",
                self.experiment.map(|e| e.1),
            ),
        ] {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if let Some(e) = exp {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0.0, e), (x1, e)],
                        8,
                        5,
                        color.stroke_width(1),
                    ))
                    .map_err(err)?
                    .label(format!("{} experiment", &label[..3]))
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], color.stroke_width(1))
                    });
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
        root.present().map_err(err)
    }
}

/// θR and θA of one simulation against time, as `<stem>.png` and `<stem>.svg`.
pub fn angle_vs_time(stem: &Path, fig: &AngleVsTime) -> Result<(), String> {
    save(stem, fig)
}

/// The end state's side view (figures 4.1–4.12): the particles of the measured section, the
/// wall, the fitted profile and its tangents at both contact points, at equal scales on both
/// axes.
pub struct SideView<'a> {
    pub title: String,
    pub detail: &'a Detail,
}

impl SideView<'_> {
    /// Plotting ranges in mm with equal scales, and the figure's pixel size.
    fn frame(&self) -> ((f64, f64), (f64, f64), (u32, u32)) {
        let d = self.detail;
        let mut x1 = d.wall_x_m;
        let (mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &d.side {
            x1 = x1.max(p[0]);
            z0 = z0.min(p[1]);
            z1 = z1.max(p[1]);
        }
        if !z0.is_finite() {
            (z0, z1) = (0.0, 1e-3);
        }
        let pad = 0.12 * (z1 - z0).max(x1 - d.wall_x_m).max(1e-4);
        let xr = ((d.wall_x_m - 0.5 * pad) * 1e3, (x1 + pad) * 1e3);
        let zr = ((z0 - pad) * 1e3, (z1 + pad) * 1e3);
        // the plot area is about 560 px on its long side; axes and caption take ~100 px
        let (w, h) = (xr.1 - xr.0, zr.1 - zr.0);
        let px = 560.0 / w.max(h);
        // a narrow droplet gets a wider range, so the caption fits and the scales stay equal
        let min_w = 460.0 / px;
        let xr = if w < min_w { (xr.0, xr.0 + min_w) } else { xr };
        let w = xr.1 - xr.0;
        let size = ((w * px) as u32 + 100, (h * px) as u32 + 110);
        (xr, zr, size)
    }
}

impl Figure for SideView<'_> {
    fn size(&self) -> (u32, u32) {
        self.frame().2
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let d = self.detail;
        if d.side.is_empty() {
            return Err("no particles to draw".into());
        }
        let (xr, zr, _) = self.frame();
        let angle = |t: &Option<super::detail::Tangent>| {
            t.as_ref()
                .map(|t| format!("{:.1}° ± {:.1}°", t.deg, t.err_deg))
                .unwrap_or_else(|| "not measured".into())
        };
        let caption = format!(
            "{}: θR = {}, θA = {}",
            self.title,
            angle(&d.receding),
            angle(&d.advancing)
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr.0..xr.1, zr.0..zr.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("distance from the wall (mm)")
            .y_desc("height (mm)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let xw = d.wall_x_m * 1e3;
        chart
            .draw_series([Rectangle::new(
                [(xr.0, zr.0), (xw, zr.1)],
                GREY.mix(0.35).filled(),
            )])
            .map_err(err)?;
        chart
            .draw_series(
                d.side
                    .iter()
                    .map(|p| Circle::new((p[0] * 1e3, p[1] * 1e3), 2, RECEDING.mix(0.7).filled())),
            )
            .map_err(err)?;
        if !d.profile.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    d.profile.iter().map(|p| (p[0] * 1e3, p[1] * 1e3)),
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
        }
        let length = match (&d.receding, &d.advancing) {
            (Some(r), Some(a)) => 0.45 * (r.contact_m[1] - a.contact_m[1]).abs().max(5e-4),
            _ => 1e-3,
        };
        for (t, receding) in [(&d.receding, true), (&d.advancing, false)] {
            let Some(t) = t else { continue };
            let e = Detail::tangent_end(t, receding, length);
            let c = (t.contact_m[0] * 1e3, t.contact_m[1] * 1e3);
            chart
                .draw_series(LineSeries::new(
                    [c, (e[0] * 1e3, e[1] * 1e3)],
                    ADVANCING.stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series([Circle::new(c, 4, ADVANCING.filled())])
                .map_err(err)?;
        }
        root.present().map_err(err)
    }
}

/// The side view of one simulation's end state, as `<stem>.png` and `<stem>.svg`.
pub fn side_view(stem: &Path, fig: &SideView) -> Result<(), String> {
    save(stem, fig)
}

/// The calibration's objective against evaluation number, with the best so far.
pub struct ObjectiveHistory<'a> {
    pub title: String,
    /// (evaluation number, objective)
    pub points: &'a [(usize, f64)],
}

impl Figure for ObjectiveHistory<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 500)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        if self.points.is_empty() {
            return Err("no evaluations".into());
        }
        let n = self.points.iter().map(|p| p.0).max().unwrap_or(1) as f64;
        let jmax = self.points.iter().map(|p| p.1).fold(0.0, f64::max);
        let mut best = Vec::new();
        let mut b = f64::INFINITY;
        for &(i, j) in self.points {
            b = b.min(j);
            best.push((i as f64, b));
        }
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.5..n + 0.5, 0.0..jmax * 1.1 + 1e-9)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("evaluation")
            .y_desc("objective J (%)")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(
                self.points
                    .iter()
                    .map(|p| Circle::new((p.0 as f64, p.1), 4, RECEDING.filled())),
            )
            .map_err(err)?
            .label("evaluation")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RECEDING.filled()));
        chart
            .draw_series(LineSeries::new(best, ADVANCING.stroke_width(2)))
            .map_err(err)?
            .label("best so far")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], ADVANCING.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::UpperRight, 15)?;
        root.present().map_err(err)
    }
}

/// The objective against evaluation number, as `<stem>.png` and `<stem>.svg`.
pub fn objective_history(stem: &Path, fig: &ObjectiveHistory) -> Result<(), String> {
    save(stem, fig)
}

/// The regression history: each case's mean θR and θA deviations against the run number.
pub struct History<'a> {
    pub title: String,
    pub points: &'a [crate::results::HistoryPoint],
}

impl Figure for History<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 500)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let mut cases: Vec<&str> = self.points.iter().map(|p| p.case.as_str()).collect();
        cases.sort();
        cases.dedup();
        let ymax = self
            .points
            .iter()
            .flat_map(|p| [p.receding_dev_pct, p.advancing_dev_pct])
            .flatten()
            .fold(0.0, f64::max);
        if self.points.is_empty() {
            return Err("the history is empty".into());
        }
        let n = self.points.iter().map(|p| p.run).max().unwrap_or(1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.5..n + 0.5, 0.0..ymax * 1.4 + 1.0)
            .map_err(err)?;
        // each run labelled by its commit (the time is in history.csv)
        let commit_of = |x: &f64| {
            let k = x.round();
            if (x - k).abs() > 1e-6 {
                return String::new();
            }
            self.points
                .iter()
                .find(|p| p.run as f64 == k)
                .map(|p| format!("{} {}", p.run, p.commit.chars().take(7).collect::<String>()))
                .unwrap_or_default()
        };
        chart
            .configure_mesh()
            .x_desc("regress run and its commit")
            .y_desc("mean deviation (%)")
            .x_labels(self.points.iter().map(|p| p.run).max().unwrap_or(1) + 2)
            .x_label_formatter(&commit_of)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let palette = [
            RECEDING,
            ADVANCING,
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
        ];
        for (k, case) in cases.iter().enumerate() {
            let color = palette[k % palette.len()];
            for (receding, dash) in [(true, false), (false, true)] {
                let pts: Vec<(f64, f64)> = self
                    .points
                    .iter()
                    .filter(|p| p.case == *case)
                    .filter_map(|p| {
                        if receding {
                            p.receding_dev_pct
                        } else {
                            p.advancing_dev_pct
                        }
                        .map(|y| (p.run as f64, y))
                    })
                    .collect();
                let label = format!("{case} {}", if receding { "θR" } else { "θA" });
                let style = color.stroke_width(2);
                if dash {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))
                        .map_err(err)?
                        .label(label)
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), style))
                        .map_err(err)?
                        .label(label)
                        .legend(move |(x, y)| {
                            PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                }
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))
                    .map_err(err)?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
        root.present().map_err(err)
    }
}

/// The regression history figure, as `<stem>.png` and `<stem>.svg`.
pub fn history(stem: &Path, fig: &History) -> Result<(), String> {
    save(stem, fig)
}

/// The stability map: each run of the time-step sweep at its speed of sound (log axis) and
/// Δt/CFL, green when stable, red with its cause when not.
struct StabilityMap<'a> {
    title: &'a str,
    points: &'a [(f64, f64, Option<String>)],
}

impl Figure for StabilityMap<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 520)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        use plotters::coord::combinators::IntoLogRange;
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        if self.points.is_empty() {
            return Err("no runs of the time-step sweep".into());
        }
        let c0 = self
            .points
            .iter()
            .map(|p| p.0)
            .fold(f64::INFINITY, f64::min);
        let c1 = self.points.iter().map(|p| p.0).fold(0.0, f64::max);
        let f1 = self.points.iter().map(|p| p.1).fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d((c0 / 1.3..c1 * 1.3).log_scale(), 0.0..f1 * 1.4)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("speed of sound c (m/s)")
            .y_desc("Δt / (0.25 h / c)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let green = RGBColor(44, 160, 44);
        chart
            .draw_series(DashedLineSeries::new(
                [(c0 / 1.3, 1.0), (c1 * 1.3, 1.0)],
                6,
                4,
                GREY.stroke_width(1),
            ))
            .map_err(err)?
            .label("acoustic CFL limit")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], GREY));
        chart
            .draw_series(
                self.points
                    .iter()
                    .filter(|p| p.2.is_none())
                    .map(|p| Circle::new((p.0, p.1), 6, green.filled())),
            )
            .map_err(err)?
            .label("stable")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, green.filled()));
        chart
            .draw_series(
                self.points
                    .iter()
                    .filter(|p| p.2.is_some())
                    .map(|p| Cross::new((p.0, p.1), 6, ADVANCING.stroke_width(3))),
            )
            .map_err(err)?
            .label("unstable (cause)")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, ADVANCING.stroke_width(3)));
        chart
            .draw_series(self.points.iter().filter_map(|p| {
                p.2.as_ref().map(|c| {
                    Text::new(
                        c.clone(),
                        (p.0 * 1.05, p.1 + 0.04 * f1),
                        ("sans-serif", 12).into_font().color(&ADVANCING),
                    )
                })
            }))
            .map_err(err)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
        root.present().map_err(err)
    }
}

/// The stability map (`(c, Δt/CFL, cause)` per run), as `<stem>.png` and `<stem>.svg`.
pub fn stability_map(
    stem: &Path,
    title: &str,
    points: &[(f64, f64, Option<String>)],
) -> Result<(), String> {
    save(stem, &StabilityMap { title, points })
}

/// Run time against error: each run at (wall time, |Δθ| from the finest run), labelled, the
/// Pareto front joined.
struct ErrorVsTime<'a> {
    title: &'a str,
    points: &'a [(String, f64, f64, bool)],
}

impl Figure for ErrorVsTime<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 520)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        use plotters::coord::combinators::IntoLogRange;
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let t0 = self
            .points
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        let t1 = self.points.iter().map(|p| p.1).fold(0.0, f64::max);
        let e1 = self.points.iter().map(|p| p.2).fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d((t0 / 1.5..t1 * 1.5).log_scale(), 0.0..e1 * 1.25 + 0.5)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("wall time (s)")
            .y_desc("mean |Δθ| from the finest run (°)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let mut front: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.3)
            .map(|p| (p.1, p.2))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front, ADVANCING.stroke_width(2)))
            .map_err(err)?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], ADVANCING.stroke_width(2)));
        chart
            .draw_series(
                self.points
                    .iter()
                    .map(|p| Circle::new((p.1, p.2), 5, RECEDING.filled())),
            )
            .map_err(err)?
            .label("run")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RECEDING.filled()));
        chart
            .draw_series(self.points.iter().map(|p| {
                Text::new(
                    p.0.clone(),
                    (p.1 * 1.04, p.2 + 0.02 * (e1 + 0.5)),
                    ("sans-serif", 13).into_font(),
                )
            }))
            .map_err(err)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
        root.present().map_err(err)
    }
}

/// The run-time-against-error figure, as `<stem>.png` and `<stem>.svg`.
pub fn error_vs_time(
    stem: &Path,
    title: &str,
    points: &[(String, f64, f64, bool)],
) -> Result<(), String> {
    save(stem, &ErrorVsTime { title, points })
}

/// The evaluated points of a calibration, pairwise (six panels of s_ff, s_fw, s_fn on log axes
/// and c), coloured by implausibility: plausible points filled, the others open and paler with
/// it, failed runs as crosses.
struct PlausiblePairs<'a> {
    title: &'a str,
    points: &'a [([f64; 4], Option<f64>, bool)],
    cutoff: f64,
}

impl Figure for PlausiblePairs<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 800)
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(self.title, ("sans-serif", 22)).map_err(err)?;
        let names = ["s_ff", "s_fw", "s_fn", "c (m/s)"];
        // log10 of the strengths, c as it is
        let coord = |p: &[f64; 4], k: usize| if k < 3 { p[k].log10() } else { p[k] };
        let range = |k: usize| {
            let (lo, hi) = self
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                    (a.0.min(coord(&p.0, k)), a.1.max(coord(&p.0, k)))
                });
            // a parameter held fixed still gets an axis around its value
            let pad = ((hi - lo) * 0.08).max(0.05 * hi.abs()).max(1e-3);
            (lo - pad)..(hi + pad)
        };
        let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
        let panels = root.split_evenly((2, 3));
        for (panel, &(a, b)) in panels.iter().zip(&pairs) {
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(range(a), range(b))
                .map_err(err)?;
            let label = |k: usize| {
                if k < 3 {
                    format!("log10 {}", names[k])
                } else {
                    names[k].to_string()
                }
            };
            chart
                .configure_mesh()
                .x_desc(label(a))
                .y_desc(label(b))
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(err)?;
            for (p, imp, plausible) in self.points {
                let xy = (coord(p, a), coord(p, b));
                match imp {
                    None => {
                        chart
                            .draw_series(std::iter::once(Cross::new(xy, 5, BLACK.stroke_width(2))))
                            .map_err(err)?;
                    }
                    Some(i) => {
                        // paler with the implausibility, up to three cut-offs
                        let t = (i / (3.0 * self.cutoff)).clamp(0.0, 1.0);
                        let c = RECEDING.mix(1.0 - 0.8 * t);
                        let style = if *plausible {
                            ADVANCING.filled()
                        } else {
                            c.stroke_width(2)
                        };
                        chart
                            .draw_series(std::iter::once(Circle::new(xy, 5, style)))
                            .map_err(err)?;
                    }
                }
            }
        }
        root.present().map_err(err)
    }
}

/// The plausible-region figure (points as `(params, implausibility, plausible)`), as
/// `<stem>.png` and `<stem>.svg`.
pub fn plausible_pairs(
    stem: &Path,
    title: &str,
    points: &[([f64; 4], Option<f64>, bool)],
    cutoff: f64,
) -> Result<(), String> {
    save(
        stem,
        &PlausiblePairs {
            title,
            points,
            cutoff,
        },
    )
}
