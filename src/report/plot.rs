//! Figures with plotters, drawn with an embedded font (DejaVu Sans from the `dejavu` crate), so
//! no system fonts are needed: θR and θA against mass (thesis figures 4.6, 4.7, 4.13, 4.14).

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

/// One curve of an angle-against-mass figure: (mass mg, angle °, optional ± °).
pub struct Series<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64, Option<f64>)>,
    pub color: RGBColor,
    /// join the points with a line (a series of measured curves) or show markers only
    pub line: bool,
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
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
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Write the figure as `<stem>.png` and `<stem>.svg`.
pub fn angle_vs_mass(stem: &Path, title: &str, series: &[Series]) -> Result<(), String> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw(
        BitMapBackend::new(&png, (800, 560)).into_drawing_area(),
        title,
        series,
    )?;
    draw(
        SVGBackend::new(&svg, (800, 560)).into_drawing_area(),
        title,
        series,
    )?;
    Ok(())
}
