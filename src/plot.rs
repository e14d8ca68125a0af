//! Plots as SVG and PNG with plotters, text in an embedded DejaVu Sans (so no
//! system font is needed).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font as "sans-serif" (once per process).
pub fn register_fonts() {
    REGISTER.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            // The embedded font is valid; a failure here would be a build defect.
            plotters::style::register_font("sans-serif", style, FONT)
                .unwrap_or_else(|_| panic!("embedded font is not a valid TrueType file"));
        }
    });
}

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Line {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A shaded band (e.g. mean +- std over seeds), drawn under the lines in
/// the colour of the line with the same index.
#[derive(Debug, Clone)]
pub struct Band {
    pub points: Vec<(f64, f64, f64)>,
}

/// A tick label with the digits its size needs: 2500, 1.5, 0.125, 1.2e-5;
/// large step counts in thousands (300k) or millions (1.5M).
fn tick(v: f64) -> String {
    let a = v.abs();
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    // Axis arithmetic leaves 1e-16 where 0 is meant.
    if a < 1e-10 {
        "0".into()
    } else if a >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if a >= 1e4 {
        format!("{}k", trim(format!("{:.1}", v / 1e3)))
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1e-3 {
        trim(format!("{v:.3}"))
    } else {
        format!("{v:.1e}")
    }
}

/// A panel: title, axis labels, lines; `log_y` plots log10 of y (values are
/// floored at `floor` so that exact zeros show).
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    /// Bands by line index (empty: none).
    pub bands: Vec<Option<Band>>,
    /// What the shaded bands are, a row of the legend of its own (none: no
    /// bands, or the lines' labels say it).
    pub band_note: Option<String>,
    pub log_y: bool,
    pub floor: f64,
}

impl Panel {
    /// A linear-axis panel of lines.
    pub fn lines(title: &str, x_label: &str, y_label: &str, lines: Vec<Line>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines,
            bands: vec![],
            band_note: None,
            log_y: false,
            floor: 0.0,
        }
    }
}

/// A figure that could not be drawn or written, with why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

pub type PlotResult = Result<(), PlotError>;

fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

/// Draws one panel. `raster`: the bitmap backend, whose wide polylines
/// spike at sharp turns (plotters issue 549); there each line is drawn as
/// four one-pixel lines a pixel apart (a two-pixel brush), which has no
/// spikes.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    raster: bool,
) -> PlotResult {
    let (x0, x1, y0, y1) = axis_ranges(panel)?;
    let pad = 0.05 * (y1 - y0);
    let err = |e: String| PlotError(format!("plot '{}': {e}", panel.title));
    // The legend gets a strip of its own under the chart: never on the data.
    let (width, height) = area.dim_in_pixel();
    // Legend columns as wide as the longest label needs (at least 170 px).
    let column = legend_column(area, panel).map_err(|e| err(e.to_string()))?;
    let per_row = ((width as usize).saturating_sub(60) / column as usize).max(1);
    let legend_rows = panel.lines.len().div_ceil(per_row) + usize::from(panel.band_note.is_some());
    let strip = if legend_rows > 0 {
        18 * legend_rows as u32 + 6
    } else {
        0
    };
    let (area, legend) = area.split_vertically(height.saturating_sub(strip));
    let title_size = title_size(&area, &panel.title).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&area)
        .caption(&panel.title, ("sans-serif", title_size))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
        .map_err(|e| err(e.to_string()))?;
    let log_y = panel.log_y;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .y_label_formatter(&|v| {
            if log_y {
                format!("{:.0e}", 10f64.powf(*v))
            } else {
                tick(*v)
            }
        })
        .x_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    draw_bands(&mut chart, panel).map_err(|e| err(e.to_string()))?;
    // One pixel in data units, for the raster brush.
    let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
    let px = (x1.max(x0 + 1e-9) - x0) / plot_w.max(1) as f64;
    let py = (y1 + pad - (y0 - pad)) / plot_h.max(1) as f64;
    draw_lines(&mut chart, panel, raster, (px, py)).map_err(|e| err(e.to_string()))?;
    draw_legend(&legend, panel, per_row, column)
}

/// The largest title size, from 18 down to 9, at which the title fits the
/// panel's width with a margin each side; the smallest when none does.
fn title_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    let room = area.dim_in_pixel().0.saturating_sub(2 * 8);
    fitted_size(area, title, (18, 9), room)
}

/// The largest font size from `largest` down to `smallest` at which `text`
/// is at most `room` pixels wide on `area`; `smallest` when none is.
fn fitted_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    (largest, smallest): (u32, u32),
    room: u32,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    for size in (smallest..=largest).rev() {
        let style = ("sans-serif", size as f64).into_text_style(area);
        if area.estimate_text_size(text, &style)?.0 <= room {
            return Ok(size as f64);
        }
    }
    Ok(smallest as f64)
}

/// A legend column's width: a swatch, a gap and the longest label, at
/// least 170 px.
fn legend_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let style = ("sans-serif", 12.0).into_text_style(area);
    let mut widest = 0;
    for line in &panel.lines {
        widest = widest.max(area.estimate_text_size(&line.label, &style)?.0);
    }
    Ok((widest + 24 + 16).max(170))
}

/// The chart a panel draws on.
type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Each line's band (its interval), shaded in the line's colour.
fn draw_bands<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (i, band) in panel.bands.iter().enumerate() {
        if let Some(band) = band {
            let mut poly: Vec<(f64, f64)> = band
                .points
                .iter()
                .map(|&(x, lo, _)| (x, panel.map_y(lo)))
                .collect();
            poly.extend(
                band.points
                    .iter()
                    .rev()
                    .map(|&(x, _, hi)| (x, panel.map_y(hi))),
            );
            chart.draw_series(std::iter::once(Polygon::new(
                poly,
                palette(i).mix(0.2).filled(),
            )))?;
        }
    }
    Ok(())
}

/// The lines, each with a two-pixel brush: one stroke of width 2, or on a
/// raster four one-pixel strokes a pixel (`(px, py)` in data units) apart.
fn draw_lines<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
    raster: bool,
    (px, py): (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let brush: &[(f64, f64)] = if raster {
        &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
    } else {
        &[(0.0, 0.0)]
    };
    for (i, line) in panel.lines.iter().enumerate() {
        for &(dx, dy) in brush {
            let style = if raster {
                palette(i).stroke_width(1)
            } else {
                palette(i).stroke_width(2)
            };
            chart.draw_series(LineSeries::new(
                line.points
                    .iter()
                    .map(|&(x, y)| (x + dx * px, panel.map_y(y) - dy * py)),
                style,
            ))?;
        }
    }
    Ok(())
}

impl Panel {
    /// A y value as the axis holds it (log10 above the floor on a log axis).
    fn map_y(&self, y: f64) -> f64 {
        if self.log_y {
            y.max(self.floor).log10()
        } else {
            y
        }
    }
}

/// The data's x and y extent (the bands' too), y mapped as the axis holds
/// it and widened when flat; an error when the panel has no points.
fn axis_ranges(panel: &Panel) -> Result<(f64, f64, f64, f64), PlotError> {
    let map_y = |y: f64| panel.map_y(y);
    let xs = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0));
    // The axis holds the bands (intervals) as well as the lines.
    let band_ys = panel
        .bands
        .iter()
        .flatten()
        .flat_map(|b| b.points.iter().flat_map(|p| [map_y(p.1), map_y(p.2)]));
    let ys = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| map_y(p.1)))
        .chain(band_ys)
        .filter(|y| y.is_finite());
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    if !x0.is_finite() {
        return Err(PlotError(format!("panel '{}' has no points", panel.title)));
    }
    if (y1 - y0).abs() < 1e-12 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    Ok((x0, x1, y0, y1))
}

/// The legend strip under the chart: a swatch and a label per line, then
/// the band note on a row of its own beside a shaded swatch.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    panel: &Panel,
    per_row: usize,
    column: u32,
) -> PlotResult {
    let err = |e: String| PlotError(format!("plot '{}': {e}", panel.title));
    if let Some(note) = &panel.band_note {
        let (x, y) = (60, 4 + 18 * panel.lines.len().div_ceil(per_row) as i32);
        legend
            .draw(&Rectangle::new(
                [(x, y + 2), (x + 18, y + 12)],
                palette(7).mix(0.3).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
        let text = format!("shaded: {note}");
        let room = legend.dim_in_pixel().0.saturating_sub(x as u32 + 24 + 8);
        let size = fitted_size(legend, &text, (12, 7), room).map_err(|e| err(e.to_string()))?;
        legend
            .draw(&Text::new(
                text,
                (x + 24, y),
                ("sans-serif", size).into_font(),
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    for (i, line) in panel.lines.iter().enumerate() {
        let (x, y) = (
            60 + column as i32 * (i % per_row) as i32,
            4 + 18 * (i / per_row) as i32,
        );
        legend
            .draw(&PathElement::new(
                vec![(x, y + 7), (x + 18, y + 7)],
                palette(i).stroke_width(3),
            ))
            .map_err(|e| err(e.to_string()))?;
        legend
            .draw(&Text::new(
                line.label.clone(),
                (x + 24, y),
                ("sans-serif", 12).into_font(),
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    Ok(())
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    cols: usize,
    raster: bool,
) -> PlotResult {
    root.fill(&WHITE).map_err(|e| PlotError(e.to_string()))?;
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_panel(area, panel, raster)?;
    }
    root.present().map_err(|e| PlotError(e.to_string()))
}

/// Writes `stem.svg` and `stem.png`: the panels in a grid of `cols` columns.
pub fn save_panels(stem: &Path, panels: &[Panel], cols: usize) -> PlotResult {
    register_fonts();
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (520 * cols as u32, 360 * rows as u32);
    if let Some(dir) = stem.parent() {
        crate::io::create_dir(dir).map_err(|e| PlotError(format!("{}: {e}", dir.display())))?;
    }
    // Written to temporary names, then renamed: never a half-written figure.
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let io_err =
        |p: &std::path::Path, e: std::io::Error| PlotError(format!("{}: {e}", p.display()));
    let svg_tmp = crate::io::temporary_keeping_extension(&svg).map_err(|e| io_err(&svg, e))?;
    let png_tmp = crate::io::temporary_keeping_extension(&png).map_err(|e| io_err(&png, e))?;
    draw_grid(
        SVGBackend::new(&svg_tmp, size).into_drawing_area(),
        panels,
        cols,
        false,
    )?;
    draw_grid(
        BitMapBackend::new(&png_tmp, size).into_drawing_area(),
        panels,
        cols,
        true,
    )?;
    crate::io::commit_temporary(&svg_tmp, &svg).map_err(|e| io_err(&svg, e))?;
    crate::io::commit_temporary(&png_tmp, &png).map_err(|e| io_err(&png, e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows and columns (top, bottom, left, right) where the SVG draws
    /// the first line's polyline, in pixels.
    fn svg_extent(svg: &str) -> (f64, f64, f64, f64) {
        let colour = {
            let RGBColor(r, g, b) = palette(0);
            format!("#{r:02X}{g:02X}{b:02X}")
        };
        let mut e = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for poly in svg.split("<polyline").skip(1) {
            let tag = &poly[..poly.find("/>").unwrap()];
            if !tag.to_uppercase().contains(&colour) {
                continue;
            }
            let points = tag
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            for p in points.split_whitespace() {
                let (x, y) = p.split_once(',').unwrap();
                let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                e = (e.0.min(y), e.1.max(y), e.2.min(x), e.3.max(x));
            }
        }
        e
    }

    #[test]
    fn the_png_draws_the_lines_only_where_the_svg_does() {
        // A zigzag with sharp turns: plotters' bitmap backend strokes wide
        // polylines with spikes there (plotters issue 549).
        let points: Vec<(f64, f64)> = (0..600)
            .map(|i| {
                (
                    i as f64 * 0.026,
                    (i as f64 * 2.7).sin() * (1.0 + (i % 7) as f64),
                )
            })
            .collect();
        let panel = Panel::lines(
            "zigzag",
            "x",
            "y",
            vec![Line {
                label: "data".into(),
                points,
            }],
        );
        let dir = std::env::temp_dir().join(format!("gaitlab-plot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        save_panels(&dir.join("fig"), &[panel], 1).unwrap();
        let svg = std::fs::read_to_string(dir.join("fig.svg")).unwrap();
        let (top, bottom, left, right) = svg_extent(&svg);
        assert!(top < bottom && left < right, "no polyline found");
        let png = image::open(dir.join("fig.png")).unwrap().to_rgb8();
        let RGBColor(r, g, b) = palette(0);
        // The legend's sample sits in a strip below the chart.
        let legend_top = png.height() - 24;
        let mut outside = Vec::new();
        for (x, y, p) in png.enumerate_pixels() {
            if p.0 == [r, g, b] && y < legend_top {
                let (x, y) = (x as f64, y as f64);
                // Half the stroke width and a pixel of rounding.
                if y < top - 2.0 || y > bottom + 2.0 || x < left - 2.0 || x > right + 2.0 {
                    outside.push((x, y));
                }
            }
        }
        assert!(
            outside.is_empty(),
            "{} pixels of the line drawn outside its extent {top}..{bottom} x {left}..{right}, e.g. {:?}",
            outside.len(),
            &outside[..outside.len().min(5)]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_title_and_band_note_wider_than_their_panel_are_drawn_smaller_and_whole() {
        let long = "a title much longer than the panel it sits over, which a fixed size \
                    would centre past both of the panel's edges";
        let mut panel = Panel::lines(
            long,
            "x",
            "y",
            vec![Line {
                label: "data".into(),
                points: vec![(0.0, 0.0), (1.0, 1.0)],
            }],
        );
        panel.bands = vec![Some(Band {
            points: vec![(0.0, -0.5, 0.5), (1.0, 0.5, 1.5)],
        })];
        panel.band_note = Some(long.into());
        let dir = std::env::temp_dir().join(format!("gaitlab-plot-title-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        save_panels(&dir.join("fig"), &[panel], 1).unwrap();
        let png = image::open(dir.join("fig.png")).unwrap().to_rgb8();
        let (w, h) = png.dimensions();
        // Text is the only black drawn in the title's rows and in the
        // legend's last row (the band note's).
        let inked = |rows: std::ops::Range<u32>| -> Vec<u32> {
            (0..w)
                .filter(|&x| {
                    rows.clone()
                        .any(|y| png.get_pixel(x, y).0.iter().all(|&c| c < 90))
                })
                .collect()
        };
        for (what, rows) in [("title", 0..30), ("band note", h - 20..h)] {
            let columns = inked(rows);
            assert!(!columns.is_empty(), "no {what} drawn");
            let (left, right) = (columns[0], *columns.last().unwrap());
            assert!(
                left >= 4 && right + 4 < w,
                "the {what} reaches the panel's edge: columns {left}..{right} of {w}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn ticks_print_the_digits_they_need() {
        assert_eq!(tick(2500.0), "2500");
        assert_eq!(tick(300_000.0), "300k");
        assert_eq!(tick(1_500_000.0), "1.5M");
        assert_eq!(tick(-2.220446049250313e-16), "0", "rounding noise is zero");
        assert_eq!(tick(0.125), "0.125");
        assert!(tick(1.2e-5).contains("e-5"), "{}", tick(1.2e-5));
    }
}
