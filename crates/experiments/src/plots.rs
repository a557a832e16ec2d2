//! The report's figures, each written as PNG and SVG with plotters. Text is drawn with
//! DejaVu Sans from the system's fonts (Debian `fonts-dejavu-core`), so plotters needs no
//! fontconfig or freetype build dependency.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::Trace;
use cosim_master::Error;

const FONT_FILES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

fn font() -> Result<(), Error> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes = FONT_FILES
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| {
                    format!("no DejaVu Sans font in {FONT_FILES:?}: install fonts-dejavu-core")
                })?;
            plotters::style::register_font(
                "sans-serif",
                FontStyle::Normal,
                Box::leak(bytes.into_boxed_slice()),
            )
            .map_err(|_| "DejaVu Sans is not a usable font".to_string())
        })
        .clone()
        .map_err(Error::Invalid)
}

struct Line {
    name: String,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
}

struct Plot {
    title: String,
    x_desc: String,
    y_desc: String,
    lines: Vec<Line>,
    markers: Vec<(f64, f64)>,
    /// Same scale on both axes (trajectories).
    equal_aspect: bool,
}

fn bounds(plot: &Plot) -> ((f64, f64), (f64, f64)) {
    let all = plot
        .lines
        .iter()
        .flat_map(|l| l.points.iter())
        .chain(&plot.markers);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let pad = |a: f64, b: f64| {
        let m = ((b - a) * 0.05).max(1e-6);
        (a - m, b + m)
    };
    let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
    if plot.equal_aspect {
        let half = ((xr.1 - xr.0).max(yr.1 - yr.0)) / 2.0;
        let (cx, cy) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
        xr = (cx - half, cx + half);
        yr = (cy - half, cy + half);
    }
    (xr, yr)
}

fn render<DB: DrawingBackend>(area: DrawingArea<DB, Shift>, plot: &Plot) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let ((x0, x1), (y0, y1)) = bounds(plot);
    let mut chart = ChartBuilder::on(&area)
        .caption(&plot.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_desc.as_str())
        .y_desc(plot.y_desc.as_str())
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for line in &plot.lines {
        let colour = line.colour;
        chart
            .draw_series(LineSeries::new(
                line.points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(e)?
            .label(line.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    if !plot.markers.is_empty() {
        chart
            .draw_series(
                plot.markers
                    .iter()
                    .map(|&p| Circle::new(p, 5, BLACK.stroke_width(2))),
            )
            .map_err(e)?
            .label("key positions")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 13))
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(e)?;
    area.present().map_err(e)
}

/// Writes `<stem>.png` and `<stem>.svg`.
fn write(stem: &Path, plot: &Plot) -> Result<Vec<PathBuf>, Error> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    write_one(&png, plot)?;
    write_one(&svg, plot)?;
    Ok(vec![png, svg])
}

/// Writes `path`, PNG or SVG by its extension.
fn write_one(path: &Path, plot: &Plot) -> Result<(), Error> {
    font()?;
    let size = if plot.equal_aspect {
        (800, 800)
    } else {
        (1000, 500)
    };
    let fail = |e: String| Error::Invalid(format!("plotting {}: {e}", path.display()));
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => render(BitMapBackend::new(path, size).into_drawing_area(), plot),
        Some("svg") => render(SVGBackend::new(path, size).into_drawing_area(), plot),
        _ => return Err(fail("the file name must end in .png or .svg".into())),
    }
    .map_err(fail)
}

/// Ten distinct line colours (matplotlib's tab10), cycled.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// `tunnel-cosim plot`: `columns` (name, values) over `x` (name, values) as one PNG or
/// SVG, by `path`'s extension.
pub fn columns(
    path: &Path,
    title: &str,
    x: (&str, &[f64]),
    columns: &[(&str, &[f64])],
) -> Result<(), Error> {
    let lines = columns
        .iter()
        .enumerate()
        .map(|(k, (name, values))| Line {
            name: name.to_string(),
            points: x.1.iter().copied().zip(values.iter().copied()).collect(),
            colour: PALETTE[k % PALETTE.len()],
        })
        .collect();
    let y_desc = match columns {
        [(name, _)] => name.to_string(),
        _ => String::new(),
    };
    let plot = Plot {
        title: title.into(),
        x_desc: x.0.into(),
        y_desc,
        lines,
        markers: vec![],
        equal_aspect: false,
    };
    write_one(path, &plot)
}

fn series(t: &Trace, column: &str, scale: f64) -> Vec<(f64, f64)> {
    let end = t.end() + 1;
    t.time[..end]
        .iter()
        .zip(&t.column(column)[..end])
        .map(|(&a, &b)| (a, b * scale))
        .collect()
}

/// The settled part of a run: from `from` seconds to the end of the route (E3's window;
/// the start-up turn and the homing on the final stop are not disturbance rejection).
fn settled(t: &Trace, column: &str, scale: f64, from: f64) -> Vec<(f64, f64)> {
    let end = t.route_end();
    t.time[..end]
        .iter()
        .zip(&t.column(column)[..end])
        .filter(|(&a, _)| a >= from)
        .map(|(&a, &b)| (a, b * scale))
        .collect()
}

const BLUE_: RGBColor = PALETTE[0];
const ORANGE: RGBColor = PALETTE[1];
const GREY: RGBColor = RGBColor(120, 120, 120);

/// Fig. 6: the steering-angle deviation of the fixed PID and the FNN-PID on one axis,
/// over the window E3 measures (from `settled_after` to the route's end).
pub fn steering_deviation(
    stem: &Path,
    fnn: &Trace,
    fixed: &Trace,
    settled_after: f64,
) -> Result<Vec<PathBuf>, Error> {
    let deg = 180.0 / std::f64::consts::PI;
    let plot = Plot {
        title: format!("E3 (Fig. 6): steering-angle deviation after {settled_after:.0} s, continuous interference, single scene"),
        x_desc: "time [s]".into(),
        y_desc: "heading error [deg]".into(),
        lines: vec![
            Line { name: "fixed PID".into(), points: settled(fixed, "controller.heading_error", deg, settled_after), colour: ORANGE },
            Line { name: "FNN-PID".into(), points: settled(fnn, "controller.heading_error", deg, settled_after), colour: BLUE_ },
        ],
        markers: vec![],
        equal_aspect: false,
    };
    write(stem, &plot)
}

/// Fig. 4: the effective Kd = Kd0 + ΔKd over time.
pub fn kd_correction(stem: &Path, fnn: &Trace) -> Result<Vec<PathBuf>, Error> {
    let kd = series(fnn, "controller.kd", 1.0);
    let base = kd.first().map(|p| p.1).unwrap_or(0.55);
    let span = (
        kd.first().map(|p| p.0).unwrap_or(0.0),
        kd.last().map(|p| p.0).unwrap_or(1.0),
    );
    let plot = Plot {
        title: "Fig. 4: Kd corrected online by the FNN (E3 run, continuous interference)".into(),
        x_desc: "time [s]".into(),
        y_desc: "Kd".into(),
        lines: vec![
            Line {
                name: "Kd0 (base)".into(),
                points: vec![(span.0, base), (span.1, base)],
                colour: GREY,
            },
            Line {
                name: "Kd0 + dKd".into(),
                points: kd,
                colour: BLUE_,
            },
        ],
        markers: vec![],
        equal_aspect: false,
    };
    write(stem, &plot)
}

/// Fig. 7 / Table 4: the robot's path over the ideal route, with optional markers.
pub fn trajectory(
    stem: &Path,
    title: &str,
    ideal: &[(f64, f64)],
    run: &Trace,
    markers: &[(f64, f64)],
) -> Result<Vec<PathBuf>, Error> {
    let (x, y) = (run.column("robot.x"), run.column("robot.y"));
    let path: Vec<(f64, f64)> = x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    let plot = Plot {
        title: title.into(),
        x_desc: "x [m]".into(),
        y_desc: "y [m]".into(),
        lines: vec![
            Line {
                name: "ideal route".into(),
                points: ideal.to_vec(),
                colour: GREY,
            },
            Line {
                name: "robot (FNN-PID)".into(),
                points: path,
                colour: BLUE_,
            },
        ],
        markers: markers.to_vec(),
        equal_aspect: true,
    };
    write(stem, &plot)
}

/// E6's box plots, one panel per figure: per controller the box spans the quartiles with
/// the median across it, the whiskers reach the 5th and 95th percentiles (the report's
/// p95), and a cross marks the worst run. Runs that did not finish are infinite and
/// only count in the percentiles, off the scale.
pub fn box_plots(
    stem: &Path,
    title: &str,
    controllers: &[&str],
    panels: &[(String, &[Vec<f64>; 3])],
) -> Result<Vec<PathBuf>, Error> {
    font()?;
    let size = (500 * panels.len() as u32, 560);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, e: String| Error::Invalid(format!("plotting {}: {e}", path.display()));
    render_boxes(
        BitMapBackend::new(&png, size).into_drawing_area(),
        title,
        controllers,
        panels,
    )
    .map_err(|e| fail(&png, e))?;
    render_boxes(
        SVGBackend::new(&svg, size).into_drawing_area(),
        title,
        controllers,
        panels,
    )
    .map_err(|e| fail(&svg, e))?;
    Ok(vec![png, svg])
}

fn render_boxes<DB: DrawingBackend>(
    area: DrawingArea<DB, Shift>,
    title: &str,
    controllers: &[&str],
    panels: &[(String, &[Vec<f64>; 3])],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let area = area.titled(title, ("sans-serif", 20)).map_err(e)?;
    let colours = [BLUE_, ORANGE, GREY];
    for (panel, (name, values)) in area.split_evenly((1, panels.len())).iter().zip(panels) {
        let sorted: Vec<Vec<f64>> = values
            .iter()
            .map(|v| {
                let mut s = v.clone();
                s.sort_by(f64::total_cmp);
                s
            })
            .collect();
        let top = sorted
            .iter()
            .flat_map(|s| s.iter().copied().filter(|x| x.is_finite()))
            .fold(0.0, f64::max)
            .max(1e-9)
            * 1.08;
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.5f64..(controllers.len() as f64 - 0.5), 0.0..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(controllers.len())
            .x_label_formatter(&|x| {
                controllers
                    .get(x.round() as usize)
                    .map(|c| c.replace("fixed_pid_", "fixed "))
                    .unwrap_or_default()
            })
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        for (i, s) in sorted.iter().enumerate() {
            let q = |p: f64| super::e6::quantile(s, p).min(top);
            let (x, c) = (i as f64, colours[i % colours.len()]);
            let worst = s.last().copied().unwrap_or(0.0).min(top);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.25, q(0.25)), (x + 0.25, q(0.75))],
                    c.mix(0.35).filled(),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.25, q(0.25)), (x + 0.25, q(0.75))],
                    c.stroke_width(2),
                )))
                .map_err(e)?;
            for seg in [
                vec![(x - 0.25, q(0.5)), (x + 0.25, q(0.5))],
                vec![(x, q(0.75)), (x, q(0.95))],
                vec![(x, q(0.25)), (x, q(0.05))],
                vec![(x - 0.1, q(0.95)), (x + 0.1, q(0.95))],
                vec![(x - 0.1, q(0.05)), (x + 0.1, q(0.05))],
            ] {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        seg,
                        BLACK.stroke_width(2),
                    )))
                    .map_err(e)?;
            }
            chart
                .draw_series(std::iter::once(Cross::new(
                    (x, worst),
                    6,
                    BLACK.stroke_width(2),
                )))
                .map_err(e)?;
        }
    }
    area.present().map_err(e)
}

/// One panel of [`panels`]: its title and its lines (name, points).
pub struct Panel {
    pub title: String,
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
}

/// Line plots in a grid of `(rows, columns)` under one title, as PNG and SVG: E7's
/// error around each change. The lines of a panel take the palette in order, so a name
/// has the same colour in every panel.
pub fn panels(
    stem: &Path,
    title: &str,
    (rows, columns): (usize, usize),
    panels: &[Panel],
) -> Result<Vec<PathBuf>, Error> {
    font()?;
    let plots: Vec<Plot> = panels
        .iter()
        .map(|p| Plot {
            title: p.title.clone(),
            x_desc: String::new(),
            y_desc: String::new(),
            lines: p
                .lines
                .iter()
                .enumerate()
                .map(|(k, (name, points))| Line {
                    name: name.clone(),
                    points: points.clone(),
                    colour: PALETTE[k % PALETTE.len()],
                })
                .collect(),
            markers: vec![],
            equal_aspect: false,
        })
        .collect();
    let size = (450 * columns as u32, 380 * rows as u32 + 40);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, e: String| Error::Invalid(format!("plotting {}: {e}", path.display()));
    render_grid(
        BitMapBackend::new(&png, size).into_drawing_area(),
        title,
        (rows, columns),
        &plots,
    )
    .map_err(|e| fail(&png, e))?;
    render_grid(
        SVGBackend::new(&svg, size).into_drawing_area(),
        title,
        (rows, columns),
        &plots,
    )
    .map_err(|e| fail(&svg, e))?;
    Ok(vec![png, svg])
}

fn render_grid<DB: DrawingBackend>(
    area: DrawingArea<DB, Shift>,
    title: &str,
    grid: (usize, usize),
    plots: &[Plot],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let area = area.titled(title, ("sans-serif", 20)).map_err(e)?;
    for (panel, plot) in area.split_evenly(grid).into_iter().zip(plots) {
        render(panel, plot)?;
    }
    area.present().map_err(e)
}
