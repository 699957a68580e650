//! Figures: (q, β) heat maps with boundary curves, as PNG and SVG (plotters).
//!
//! Text in PNG files is rendered with the bundled DejaVu Sans (no system fonts needed); SVG files
//! carry text as text. A logarithmic β axis is drawn in log₁₀ coordinates with the labels shown
//! as β values.

use crate::error::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use prv_analysis::Map2D;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn ensure_font() {
    FONT.call_once(|| {
        // The bundled font is valid; a failure here would only leave PNG text unrendered.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

/// A curve drawn over the map.
#[derive(Clone)]
pub struct Curve {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (q, β), in data coordinates; breaks where the curve does not exist are separate curves.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

/// How map values become cell colours.
#[derive(Clone)]
pub enum CellColours {
    /// A continuous colour scale from `min` to `max`; values at or above `max` are drawn in the
    /// scale's top colour (saturated, as the paper's Fig 3), with a colour bar labelled `label`.
    Continuous {
        /// Colour-bar label.
        label: String,
        /// Lower end of the scale.
        min: f64,
        /// Upper end (saturation).
        max: f64,
        /// Legend label and colour of NaN cells (e.g. failed points); `None`: NaN is white.
        missing: Option<(String, RGBColor)>,
    },
    /// Discrete classes: the value is the class index into the list (negative or out of range:
    /// grey, e.g. a failed point).
    Classes(Vec<(String, RGBColor)>),
    /// Two classes by sign: positive and negative values (grey where a value is missing).
    Sign {
        /// Legend label and colour of positive values.
        positive: (String, RGBColor),
        /// Legend label and colour of negative values.
        negative: (String, RGBColor),
    },
}

/// The cells of a heat map: the axes and a value per cell.
pub trait Cells {
    /// x values (q), index `i`.
    fn q(&self) -> &[f64];
    /// β values, index `j`.
    fn beta(&self) -> &[f64];
    /// The value of cell `(i, j)`.
    fn at(&self, i: usize, j: usize) -> f64;
}

impl Cells for Map2D {
    fn q(&self) -> &[f64] {
        &self.q
    }
    fn beta(&self) -> &[f64] {
        &self.beta
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        Map2D::at(self, i, j)
    }
}

/// A heat map over (q, β) with curves and an optional marked point.
pub struct Heatmap<'a> {
    /// Caption.
    pub title: String,
    /// The data.
    pub map: &'a dyn Cells,
    /// Logarithmic β axis.
    pub log_beta: bool,
    /// Colouring.
    pub colours: CellColours,
    /// Curves over the map.
    pub curves: Vec<Curve>,
    /// A marked point (q, β, label), e.g. the valve's operating point.
    pub marker: Option<(f64, f64, String)>,
    /// Label of the x axis (`None`: the flow rate q); the map's `q` field holds the x values.
    pub x_label: Option<String>,
}

/// Viridis colour map at t ∈ [0, 1] (piecewise linear through nine anchors).
pub fn viridis(t: f64) -> RGBColor {
    const A: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * 8.0;
    let i = (t.floor() as usize).min(7);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    RGBColor(
        mix(A[i].0, A[i + 1].0),
        mix(A[i].1, A[i + 1].1),
        mix(A[i].2, A[i + 1].2),
    )
}

impl Heatmap<'_> {
    fn y(&self, beta: f64) -> f64 {
        if self.log_beta {
            beta.log10()
        } else {
            beta
        }
    }

    fn colour(&self, v: f64) -> RGBColor {
        match &self.colours {
            CellColours::Continuous {
                min, max, missing, ..
            } => {
                if let (true, Some((_, c))) = (v.is_nan(), missing) {
                    *c
                } else if v.is_nan() {
                    WHITE
                } else if v >= *max {
                    viridis(1.0)
                } else {
                    viridis((v - min) / (max - min))
                }
            }
            CellColours::Classes(list) => {
                if v.is_finite() && v >= 0.0 && (v as usize) < list.len() {
                    list[v as usize].1
                } else {
                    RGBColor(160, 160, 160)
                }
            }
            CellColours::Sign { positive, negative } => {
                if !v.is_finite() {
                    RGBColor(200, 200, 200)
                } else if v > 0.0 {
                    positive.1
                } else {
                    negative.1
                }
            }
        }
    }

    /// Cell edges: midpoints between grid values, extended by half a cell at the ends.
    fn edges(values: &[f64]) -> Vec<f64> {
        let n = values.len();
        let mut e = Vec::with_capacity(n + 1);
        e.push(values[0] - 0.5 * (values[1] - values[0]));
        for w in values.windows(2) {
            e.push(0.5 * (w[0] + w[1]));
        }
        e.push(values[n - 1] + 0.5 * (values[n - 1] - values[n - 2]));
        e
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let (w, _) = root.dim_in_pixel();
        let (main, side) = root.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
        let entries = self.legend_entries();
        let (legend_area, bar) = side.split_vertically(legend_height(entries.len()));
        let qs = self.map.q();
        let ys: Vec<f64> = self.map.beta().iter().map(|b| self.y(*b)).collect();
        let xe = Self::edges(qs);
        let ye = Self::edges(&ys);
        let (x0, x1) = (qs[0], *qs.last().unwrap_or(&1.0));
        let (y0, y1) = (ys[0], *ys.last().unwrap_or(&1.0));
        let log = self.log_beta;
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let fmt_y = move |y: &f64| {
            let v = if log { 10f64.powf(*y) } else { *y };
            crate::output::sig4(v)
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(
                self.x_label
                    .as_deref()
                    .unwrap_or("dimensionless flow rate q [-]"),
            )
            .y_desc(if log {
                "dimensionless stiffness β [-] (log scale)"
            } else {
                "dimensionless stiffness β [-]"
            })
            .y_label_formatter(&fmt_y)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        // row by row, each run of equal colours as one rectangle (the same picture, and an SVG
        // of as many rectangles as runs, not cells)
        let nq = qs.len();
        for j in 0..ys.len() {
            let mut runs = Vec::new();
            let mut start = 0;
            let mut c = self.colour(self.map.at(0, j));
            for i in 1..=nq {
                let next = (i < nq).then(|| self.colour(self.map.at(i, j)));
                if next != Some(c) {
                    runs.push(Rectangle::new(
                        [
                            (xe[start].max(x0), ye[j].max(y0)),
                            (xe[i].min(x1), ye[j + 1].min(y1)),
                        ],
                        c.filled(),
                    ));
                    if let Some(n) = next {
                        (start, c) = (i, n);
                    }
                }
            }
            chart.draw_series(runs).map_err(err)?;
        }
        for curve in &self.curves {
            let c = curve.color;
            let pts: Vec<(f64, f64)> = curve
                .points
                .iter()
                .map(|&(q, b)| (q, self.y(b)))
                .filter(|p| p.1 >= y0 && p.1 <= y1)
                .collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(3)))
                .map_err(err)?;
        }
        if let Some((q, b, _)) = &self.marker {
            let p = (*q, self.y(*b));
            chart
                .draw_series(std::iter::once(Circle::new(p, 7, BLACK.stroke_width(3))))
                .map_err(err)?;
        }
        draw_legend(&legend_area, &entries)?;
        self.draw_colour_bar(&bar)?;
        Ok(())
    }

    /// The legend: the classes (or signs, or the missing-value colour), the labelled curves and
    /// the marker, in that order.
    fn legend_entries(&self) -> Vec<(String, Swatch)> {
        let cells: Vec<(String, RGBColor)> = match &self.colours {
            CellColours::Sign { positive, negative } => vec![positive.clone(), negative.clone()],
            CellColours::Classes(list) => list.clone(),
            CellColours::Continuous { missing, .. } => missing.iter().cloned().collect(),
        };
        let mut entries: Vec<(String, Swatch)> = cells
            .into_iter()
            .map(|(label, c)| (label, Swatch::Fill(c)))
            .collect();
        entries.extend(
            self.curves
                .iter()
                .filter(|c| !c.label.is_empty())
                .map(|c| (c.label.clone(), Swatch::Line(c.color))),
        );
        if let Some((_, _, label)) = &self.marker {
            entries.push((label.clone(), Swatch::Circle(BLACK)));
        }
        entries
    }

    /// The colour bar of a continuous map (viridis from `min` to `max`) in the area `bar`;
    /// nothing for maps of signs or classes.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        if let CellColours::Continuous {
            label, min, max, ..
        } = &self.colours
        {
            let mut cb = ChartBuilder::on(bar)
                .margin_top(20)
                .margin_bottom(60)
                .margin_left(60)
                .margin_right(110)
                .y_label_area_size(0)
                .right_y_label_area_size(60)
                .build_cartesian_2d(0.0..1.0, *min..*max)
                .map_err(err)?;
            cb.configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_desc(label.as_str())
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 15))
                .draw()
                .map_err(err)?;
            let n = 200;
            cb.draw_series((0..n).map(|k| {
                let a = min + (max - min) * k as f64 / n as f64;
                let b = min + (max - min) * (k + 1) as f64 / n as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    viridis((a - min) / (max - min)).filled(),
                )
            }))
            .map_err(err)?;
        }
        Ok(())
    }

    /// Writes the figure as PNG and SVG.
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), CliError> {
        save_png_svg(self, (1000 + LEGEND_WIDTH, 720), png, svg)
    }
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Filled dots (the paper's minima).
    Dots,
    /// Hollow circles (the paper's maxima).
    Circles,
    /// Large crosses (special points: Hopf, grazing).
    Crosses,
}

/// A data series of a [`Diagram`].
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Style.
    pub style: Style,
}

/// One point of a limit-cycle branch as drawn: parameter, lift minimum and maximum, stability.
#[derive(Debug, Clone, Copy)]
pub struct BranchPoint {
    /// The continuation parameter (x axis).
    pub x: f64,
    /// Minimum of the lift over the cycle.
    pub y1_min: f64,
    /// Maximum of the lift over the cycle.
    pub y1_max: f64,
    /// Whether the cycle is stable.
    pub stable: bool,
}

/// The series of a cycle branch: lift minimum and maximum, split into runs of equal stability
/// (stable solid, unstable dashed, each run joined to the next one's first point so the curve
/// has no gap and no jump across a gap), one legend entry `"{label} (stable|unstable)"` per
/// stability; `colours` are (stable, unstable).
pub fn branch_series(
    points: &[BranchPoint],
    label: &str,
    colours: (RGBColor, RGBColor),
) -> Vec<Series> {
    let mut series = Vec::new();
    let mut labelled = [false, false];
    let mut k = 0;
    while k < points.len() {
        let st = points[k].stable;
        let mut j = k;
        while j + 1 < points.len() && points[j + 1].stable == st {
            j += 1;
        }
        let hi = (j + 1).min(points.len() - 1);
        for pick_max in [false, true] {
            let idx = usize::from(!st);
            let label = if !pick_max && !labelled[idx] {
                labelled[idx] = true;
                format!("{label} ({})", if st { "stable" } else { "unstable" })
            } else {
                String::new()
            };
            series.push(Series {
                label,
                points: points[k..=hi]
                    .iter()
                    .map(|p| (p.x, if pick_max { p.y1_max } else { p.y1_min }))
                    .collect(),
                color: if st { colours.0 } else { colours.1 },
                style: if st { Style::Line } else { Style::Dashed },
            });
        }
        k = j + 1;
    }
    series
}

/// The colours of a cycle branch drawn on its own: stable blue, unstable red.
pub const BRANCH_COLOURS: (RGBColor, RGBColor) = (RGBColor(0, 90, 200), RGBColor(200, 40, 40));

/// A line/scatter plot (bifurcation diagrams, time series) with shaded x bands.
pub struct Diagram {
    /// Caption.
    pub title: String,
    /// x axis label.
    pub x_desc: String,
    /// y axis label.
    pub y_desc: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Shaded x ranges `(x0, x1, colour, label)`.
    pub bands: Vec<(f64, f64, RGBColor, String)>,
    /// The y range drawn (`None`: that of all series); parts of series outside it are clipped.
    pub y_range: Option<(f64, f64)>,
}

impl Diagram {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            for &(x, y) in &s.points {
                if x.is_finite() && y.is_finite() {
                    xr = (xr.0.min(x), xr.1.max(x));
                    yr = (yr.0.min(y), yr.1.max(y));
                }
            }
        }
        // one value, or none (an empty diagram: the window around 0, never an infinite one,
        // on which plotters' key points never end)
        let single = |r: (f64, f64)| if r.0.is_finite() { r.0 } else { 0.0 };
        if xr.0.partial_cmp(&xr.1) != Some(std::cmp::Ordering::Less) {
            let x = single(xr);
            xr = (x.min(0.0), x.max(0.0) + 1.0);
        }
        if yr.0.partial_cmp(&yr.1) != Some(std::cmp::Ordering::Less) {
            let y = single(yr);
            yr = (y.min(0.0) - 1.0, y.max(0.0) + 1.0);
        }
        if let Some(r) = self.y_range.filter(|r| r.0 < r.1) {
            yr = r;
        }
        let pad = 0.04 * (yr.1 - yr.0);
        ((xr.0, xr.1), (yr.0 - pad, yr.1 + pad))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let entries = self.legend_entries();
        let (w, _) = root.dim_in_pixel();
        let (main, legend_area) = root.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_desc(self.x_desc.as_str())
            .y_desc(self.y_desc.as_str())
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        for (a, b, c, _) in &self.bands {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a.max(x0), y0), (b.min(x1), y1)],
                    c.mix(0.35).filled(),
                )))
                .map_err(err)?;
        }
        for s in &self.series {
            let c = s.color;
            let runs = in_range_runs(&s.points, (y0, y1));
            let pts: Vec<(f64, f64)> = runs.iter().flatten().copied().collect();
            match s.style {
                Style::Line => chart
                    .draw_series(
                        runs.into_iter()
                            .map(|r| PathElement::new(r, c.stroke_width(2))),
                    )
                    .map(|_| ()),
                Style::Dashed => runs.into_iter().try_for_each(|r| {
                    chart
                        .draw_series(DashedLineSeries::new(r, 8, 6, c.stroke_width(2)))
                        .map(|_| ())
                }),
                Style::Dots => chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                    .map(|_| ()),
                Style::Circles => chart
                    .draw_series(
                        pts.into_iter()
                            .map(|p| Circle::new(p, 5, c.stroke_width(1))),
                    )
                    .map(|_| ()),
                Style::Crosses => chart
                    .draw_series(pts.into_iter().map(|p| Cross::new(p, 8, c.stroke_width(3))))
                    .map(|_| ()),
            }
            .map_err(err)?;
        }
        draw_legend(&legend_area, &entries)?;
        Ok(())
    }

    /// The legend: the labelled bands, then the labelled series in order.
    fn legend_entries(&self) -> Vec<(String, Swatch)> {
        let bands = self
            .bands
            .iter()
            .filter(|b| !b.3.is_empty())
            .map(|b| (b.3.clone(), Swatch::Fill(pale(b.2, 0.35))));
        let series = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| (s.label.clone(), Swatch::of(s.style, s.color)));
        bands.chain(series).collect()
    }

    /// Writes the figure as PNG and SVG.
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), CliError> {
        save_png_svg(self, (1000 + LEGEND_WIDTH, 680), png, svg)
    }
}

/// The runs of consecutive finite points inside the y range (a line leaving the range is cut
/// there instead of being joined across).
fn in_range_runs(points: &[(f64, f64)], (y0, y1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for &p in points {
        if p.0.is_finite() && p.1.is_finite() && p.1 >= y0 && p.1 <= y1 {
            if let Some(r) = runs.last_mut() {
                r.push(p);
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Width in pixels of the legend column right of the data.
pub const LEGEND_WIDTH: u32 = 300;

/// Height in pixels of a legend of `n` entries.
fn legend_height(n: usize) -> u32 {
    if n == 0 {
        0
    } else {
        24 + 24 * n as u32
    }
}

/// `c` mixed with white (`alpha` of `c`), as an opaque colour.
fn pale(c: RGBColor, alpha: f64) -> RGBColor {
    let m = |v: u8| (alpha * v as f64 + (1.0 - alpha) * 255.0).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// How a legend entry shows its series.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    /// A filled square (cells, bands).
    Fill(RGBColor),
    /// A solid line.
    Line(RGBColor),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled dot.
    Dot(RGBColor),
    /// A hollow circle.
    Circle(RGBColor),
    /// A cross.
    Cross(RGBColor),
}

impl Swatch {
    /// The swatch of a series drawn in `style`.
    fn of(style: Style, c: RGBColor) -> Self {
        match style {
            Style::Line => Swatch::Line(c),
            Style::Dashed => Swatch::Dashed(c),
            Style::Dots => Swatch::Dot(c),
            Style::Circles => Swatch::Circle(c),
            Style::Crosses => Swatch::Cross(c),
        }
    }
}

/// Draws the legend entries top-down in `area` (outside the data); nothing when there are none.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = ("sans-serif", 14).into_font();
    for (k, (label, swatch)) in entries.iter().enumerate() {
        let y = 30 + 24 * k as i32;
        let (x0, x1) = (8, 30);
        match *swatch {
            Swatch::Fill(c) => area.draw(&Rectangle::new([(x0, y - 7), (x1, y + 7)], c.filled())),
            Swatch::Line(c) => {
                area.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(3)))
            }
            Swatch::Dashed(c) => area
                .draw(&PathElement::new(
                    vec![(x0, y), (x0 + 8, y)],
                    c.stroke_width(2),
                ))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(x0 + 14, y), (x1, y)],
                        c.stroke_width(2),
                    ))
                }),
            Swatch::Dot(c) => area.draw(&Circle::new((19, y), 3, c.filled())),
            Swatch::Circle(c) => area.draw(&Circle::new((19, y), 5, c.stroke_width(2))),
            Swatch::Cross(c) => area.draw(&Cross::new((19, y), 6, c.stroke_width(3))),
        }
        .map_err(err)?;
        area.draw(&Text::new(label.clone(), (x1 + 8, y - 8), font.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// Heat maps in a grid of [`PANEL_COLUMNS`] columns in one figure (the panels of Figs 8 and 9),
/// each with its own legend.
pub struct Panels<'a> {
    /// The panels, left to right, then top to bottom.
    pub panels: Vec<Heatmap<'a>>,
}

/// Columns of a [`Panels`] figure.
pub const PANEL_COLUMNS: usize = 2;

impl Panels<'_> {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        (n.div_ceil(PANEL_COLUMNS), n.min(PANEL_COLUMNS))
    }

    /// Writes the figure as PNG and SVG (each panel 760 pixels wide plus its legend).
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), CliError> {
        let (rows, cols) = self.grid();
        let size = (cols as u32 * (760 + LEGEND_WIDTH), rows as u32 * 600);
        save_png_svg(self, size, png, svg)
    }
}

impl Drawing for Panels<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly(self.grid());
        for (panel, area) in self.panels.iter().zip(&areas) {
            panel.draw(area)?;
        }
        Ok(())
    }
}

/// A curve in a 3-D chart.
pub struct Curve3D {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (x, z, y): the chart's vertical coordinate second.
    pub points: Vec<(f64, f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

/// A surface z(x, y) over a grid in a 3-D chart with horizontal planes (Fig 2a: the Hopf
/// boundary ζ_min(q, β) with the planes ζ = 0.2 and 0.6) and curves on the surface. The vertical
/// axis is z; the surface is coloured by z (viridis from 0 to `z_max`, saturated above).
pub struct Surface {
    /// Caption.
    pub title: String,
    /// The surface's values: `map.q` along x, `map.beta` along y.
    pub map: Map2D,
    /// The top of the z axis (values above are drawn at it).
    pub z_max: f64,
    /// Horizontal planes z = level with their legend labels and colours.
    pub planes: Vec<(f64, String, RGBColor)>,
    /// Curves on the surface.
    pub curves: Vec<Curve3D>,
    /// Axis names: x, y, z (with units).
    pub axes: [String; 3],
}

impl Surface {
    /// Writes the figure as PNG and SVG.
    pub fn save(&self, png: &Path, svg: &Path) -> Result<(), CliError> {
        save_png_svg(self, (900 + LEGEND_WIDTH, 720), png, svg)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let (w, _) = root.dim_in_pixel();
        let (main, legend_area) = root.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
        let (xs, ys) = (&self.map.q, &self.map.beta);
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let (y0, y1) = (ys[0], ys[ys.len() - 1]);
        let zmax = self.z_max;
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 20))
            .margin(16)
            .build_cartesian_3d(x0..x1, 0.0..zmax, y0..y1)
            .map_err(err)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.65;
            p.pitch = 0.35;
            p.scale = 0.85;
            p.into_matrix()
        });
        let [ax, ay, az] = self.axes.clone();
        chart
            .configure_axes()
            .label_style(("sans-serif", 13))
            .x_formatter(&|v| format!("{}", (v * 10.0).round() / 10.0))
            .z_formatter(&|v| format!("{}", (v * 10.0).round() / 10.0))
            .draw()
            .map_err(err)?;
        let z = |i: usize, j: usize| self.map.at(i, j).min(zmax);
        // back to front along y (the far side first), each cell a quadrilateral
        let mut quads = Vec::new();
        for j in (0..ys.len() - 1).rev() {
            for i in 0..xs.len() - 1 {
                let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                let mean = corners.iter().map(|&(a, b)| z(a, b)).sum::<f64>() / 4.0;
                if !mean.is_finite() {
                    continue;
                }
                let pts: Vec<(f64, f64, f64)> = corners
                    .iter()
                    .map(|&(a, b)| (xs[a], z(a, b), ys[b]))
                    .collect();
                quads.push(Polygon::new(pts, viridis(mean / zmax).mix(0.9).filled()));
            }
        }
        chart.draw_series(quads).map_err(err)?;
        for (level, _, c) in &self.planes {
            let plane = vec![
                (x0, *level, y0),
                (x1, *level, y0),
                (x1, *level, y1),
                (x0, *level, y1),
            ];
            chart
                .draw_series(std::iter::once(Polygon::new(plane, c.mix(0.3).filled())))
                .map_err(err)?;
        }
        for c in &self.curves {
            chart
                .draw_series(LineSeries::new(
                    c.points.iter().copied(),
                    c.color.stroke_width(3),
                ))
                .map_err(err)?;
        }
        let mut entries: Vec<(String, Swatch)> = self
            .planes
            .iter()
            .map(|(_, l, c)| (l.clone(), Swatch::Fill(pale(*c, 0.3))))
            .chain(
                self.curves
                    .iter()
                    .filter(|c| !c.label.is_empty())
                    .map(|c| (c.label.clone(), Swatch::Line(c.color))),
            )
            .collect();
        entries.push((format!("x: {ax}"), Swatch::Fill(WHITE)));
        entries.push((format!("up: {ay}"), Swatch::Fill(WHITE)));
        entries.push((format!("depth: {az}"), Swatch::Fill(WHITE)));
        draw_legend(&legend_area, &entries)
    }
}

impl Drawing for Surface {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}

/// A figure that draws itself on any plotters backend.
trait Drawing {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

impl Drawing for Heatmap<'_> {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}

impl Drawing for Diagram {
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}

/// Draws `figure` at `size` pixels into an RGB buffer written as PNG (the `png` crate: a whole
/// image library only to encode one format would double the build) and as SVG.
fn save_png_svg<F: Drawing>(
    figure: &F,
    size: (u32, u32),
    png: &Path,
    svg: &Path,
) -> Result<(), CliError> {
    ensure_font();
    let plot_error = |path: &Path, reason: String| CliError::Plot {
        path: path.display().to_string(),
        reason,
    };
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        figure.render(&root).map_err(|r| plot_error(png, r))?;
        root.present().map_err(|e| plot_error(png, e.to_string()))?;
    }
    write_png(png, size, &rgb).map_err(|r| plot_error(png, r))?;
    let root = SVGBackend::new(svg, size).into_drawing_area();
    figure.render(&root).map_err(|r| plot_error(svg, r))?;
    root.present().map_err(|e| plot_error(svg, e.to_string()))
}

/// Encodes an 8-bit RGB buffer of `size` pixels as a PNG file.
fn write_png(path: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_branch_splits_into_joined_runs_of_equal_stability_with_one_label_each() {
        let st = [true, true, false, false, true];
        let pts: Vec<BranchPoint> = st
            .iter()
            .enumerate()
            .map(|(i, &stable)| BranchPoint {
                x: i as f64,
                y1_min: -(i as f64),
                y1_max: i as f64,
                stable,
            })
            .collect();
        let s = branch_series(&pts, "c", BRANCH_COLOURS);
        // three runs, min and max each
        assert_eq!(s.len(), 6);
        let xs: Vec<Vec<f64>> = s
            .iter()
            .map(|x| x.points.iter().map(|p| p.0).collect())
            .collect();
        // each run ends on the next run's first point; the last run stands alone
        assert_eq!(xs[0], vec![0.0, 1.0, 2.0]);
        assert_eq!(xs[2], vec![2.0, 3.0, 4.0]);
        assert_eq!(xs[4], vec![4.0]);
        assert_eq!(s[1].points[2], (2.0, 2.0));
        let labels: Vec<&str> = s.iter().map(|x| x.label.as_str()).collect();
        assert_eq!(labels, ["c (stable)", "", "c (unstable)", "", "", ""]);
        assert_eq!(s[2].style, Style::Dashed);
        assert_eq!(s[4].style, Style::Line);
    }

    #[test]
    fn an_empty_or_one_point_diagram_has_a_finite_window_and_is_drawn() {
        let diagram = |points: Vec<(f64, f64)>| Diagram {
            title: "t".into(),
            x_desc: "x".into(),
            y_desc: "y".into(),
            series: vec![Series {
                label: "s".into(),
                points,
                color: BRANCH_COLOURS.0,
                style: Style::Dots,
            }],
            bands: Vec::new(),
            y_range: None,
        };
        // no point at all (e.g. `pipe-boundaries` with no boundary in its β window): the x
        // window was [0, ∞), on which plotters' key points never ended
        let ((x0, x1), (y0, y1)) = diagram(Vec::new()).ranges();
        assert!(x0.is_finite() && x1.is_finite() && x0 < x1, "{x0} {x1}");
        assert!(y0.is_finite() && y1.is_finite() && y0 < y1, "{y0} {y1}");
        let ((x0, x1), (y0, y1)) = diagram(vec![(3.0, 7.0)]).ranges();
        assert!(x0 <= 3.0 && 3.0 < x1 && y0 < 7.0 && 7.0 < y1);
        let root = tempfile::tempdir().unwrap();
        let dir = root.path();
        diagram(Vec::new())
            .save(&dir.join("e.png"), &dir.join("e.svg"))
            .unwrap();
        assert!(dir.join("e.svg").exists());
    }
}
