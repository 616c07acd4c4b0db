//! A small SVG chart: linear or logarithmic axes with ticks and labelled units, line and
//! marker series, an optional right-hand axis, marker lines, a legend, and points coloured by
//! a value (with a colour bar). Every point carries its data (`data-x`, `data-y`, and the
//! point's own attributes), a `<title>` for hovering and, if given, a link.

use std::fmt::Write;

/// Width of the plot area and height of a figure (px of the SVG view box); the figure is as
/// wide as its legend needs.
const AREA_WIDTH: f64 = 560.0;
const HEIGHT: f64 = 430.0;
/// Plot area margins (px): left, top, bottom (the right one holds the legend).
const MARGIN: [f64; 3] = [78.0, 36.0, 54.0];
/// The most points a figure draws: past it every k-th point of each series is drawn (and
/// the figure says so), which bounds a figure's SVG near 10 MB (a marker with its data is
/// a few hundred bytes) and its drawing time whatever the data.
const MAX_DRAWN_POINTS: usize = 20_000;
/// Series colours (Okabe–Ito, readable by colour-blind viewers).
const PALETTE: [&str; 7] = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];

/// How an axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// One axis: its label (with the unit, e.g. "G′, G″ (Pa)") and scale.
#[derive(Clone, Debug)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
}

impl Axis {
    pub fn linear(label: &str) -> Axis {
        Axis { label: label.into(), scale: Scale::Linear }
    }
    pub fn log(label: &str) -> Axis {
        Axis { label: label.into(), scale: Scale::Log }
    }
}

/// One point: where it is, its hover text, an optional link and data attributes.
#[derive(Clone, Debug, Default)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    /// Hover text.
    pub label: Option<String>,
    pub href: Option<String>,
    /// Extra `data-*` attributes (name without the `data-` prefix, value).
    pub data: Vec<(String, String)>,
    /// A value mapped to the figure's colour ramp.
    pub value: Option<f64>,
}

impl Point {
    pub fn at(x: f64, y: f64) -> Point {
        Point { x, y, ..Point::default() }
    }

    /// A point of run `run` at (x, y) with its hover `label`, linking to the run's page and
    /// marked with its id (`data-run`).
    pub fn of_run(run: i64, x: f64, y: f64, label: String) -> Point {
        Point {
            label: Some(label),
            href: Some(format!("/run.html?id={run}")),
            data: vec![("run".into(), run.to_string())],
            ..Point::at(x, y)
        }
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    Markers,
    LineAndMarkers,
}

/// A named series of points.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<Point>,
    pub style: Style,
    /// Drawn against the right-hand axis.
    pub right: bool,
}

impl Series {
    pub fn new(name: &str, style: Style, points: Vec<Point>) -> Series {
        Series { name: name.into(), points, style, right: false }
    }

    /// A series of plain (x, y) points.
    pub fn xy(name: &str, style: Style, xy: impl IntoIterator<Item = (f64, f64)>) -> Series {
        Series::new(name, style, xy.into_iter().map(|(x, y)| Point::at(x, y)).collect())
    }
}

/// A vertical or horizontal reference line with a label.
#[derive(Clone, Debug)]
pub enum Mark {
    X(f64, String),
    Y(f64, String),
}

/// A chart.
#[derive(Clone, Debug)]
pub struct Figure {
    /// What the figure shows, also its `data-plot` attribute.
    pub kind: String,
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub y2: Option<Axis>,
    pub series: Vec<Series>,
    pub marks: Vec<Mark>,
    /// Label (with unit) of the colour bar of the points' values.
    pub colour_bar: Option<String>,
    /// Shown in the middle when there is nothing to draw.
    pub empty_note: String,
}

impl Figure {
    pub fn new(kind: &str, title: &str, x: Axis, y: Axis) -> Figure {
        Figure {
            kind: kind.into(),
            title: title.into(),
            x,
            y,
            y2: None,
            series: Vec::new(),
            marks: Vec::new(),
            colour_bar: None,
            empty_note: "no data".into(),
        }
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let longest = self
            .series
            .iter()
            .map(|s| s.name.chars().count())
            .chain(self.colour_bar.iter().map(|c| c.chars().count()))
            .max()
            .unwrap_or(0);
        let axis2 = if self.y2.is_some() { 66.0 } else { 12.0 };
        let width = MARGIN[0] + AREA_WIDTH + axis2 + 36.0 + 6.6 * longest as f64;
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" class="plot" data-plot="{}" viewBox="0 0 {width:.0} {HEIGHT}" width="{width:.0}" height="{HEIGHT}" font-family="sans-serif" font-size="12"><title>{}</title><rect width="100%" height="100%" fill="white"/>"#,
            escape(&self.kind),
            escape(&self.title)
        );
        let _ = write!(
            out,
            r#"<text x="{}" y="22" font-size="14" font-weight="bold">{}</text>"#,
            MARGIN[0],
            escape(&self.title)
        );
        match Plot::new(self, axis2) {
            Some(plot) => {
                plot.frame(&mut out);
                plot.marks(&mut out);
                plot.hidden_note(&mut out);
                plot.series(&mut out);
                let bottom = plot.legend(&mut out);
                plot.colour_bar(&mut out, bottom);
            }
            None => {
                let _ = write!(
                    out,
                    r##"<text class="empty" x="{}" y="{}" text-anchor="middle" fill="#666">{}</text>"##,
                    width / 2.0,
                    HEIGHT / 2.0,
                    escape(&self.empty_note)
                );
            }
        }
        out.push_str("</svg>");
        out
    }
}

/// A figure laid out on its plot area: the pixel bounds of the area and the maps of its axes.
struct Plot<'a> {
    figure: &'a Figure,
    /// Plot area bounds (px): left, right, top, bottom.
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    xmap: Map,
    ymap: Map,
    y2map: Option<Map>,
    /// Range of the points' colour values, if any point has one.
    values: Option<(f64, f64)>,
    /// Left edge of the legend (px).
    legend_x: f64,
    /// Every how many points of a series one is drawn (1 up to [`MAX_DRAWN_POINTS`]).
    stride: usize,
}

impl<'a> Plot<'a> {
    /// The layout of `figure`, or None if it has no point to draw; `axis2` is the room (px)
    /// the right-hand axis takes.
    fn new(figure: &'a Figure, axis2: f64) -> Option<Plot<'a>> {
        let (x0, x1, y0, y1) = (MARGIN[0], MARGIN[0] + AREA_WIDTH, MARGIN[1], HEIGHT - MARGIN[2]);
        let xs = figure.series.iter().flat_map(|s| s.points.iter().map(|p| p.x));
        let mark_x = figure.marks.iter().filter_map(|m| if let Mark::X(x, _) = m { Some(*x) } else { None });
        let mark_y = figure.marks.iter().filter_map(|m| if let Mark::Y(y, _) = m { Some(*y) } else { None });
        let xr = range(xs.chain(mark_x), figure.x.scale)?;
        let side = |right: bool| figure.series.iter().filter(move |s| s.right == right);
        let ys = side(false).flat_map(|s| s.points.iter().map(|p| p.y));
        // With nothing to draw on it, an axis spans 0 to 1 in its units (1 to 10 on a log axis).
        let yr = range(ys.chain(mark_y), figure.y.scale).unwrap_or((0.0, 1.0));
        let y2map = figure.y2.as_ref().map(|axis| {
            let r = range(side(true).flat_map(|s| s.points.iter().map(|p| p.y)), axis.scale).unwrap_or((0.0, 1.0));
            Map { lo: r.0, hi: r.1, scale: axis.scale, a: y1, b: y0 }
        });
        let values = figure
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|p| p.value))
            .filter(|v| v.is_finite())
            .fold(None, |r: Option<(f64, f64)>, v| Some(r.map_or((v, v), |(a, b)| (a.min(v), b.max(v)))));
        Some(Plot {
            figure,
            x0,
            x1,
            y0,
            y1,
            xmap: Map { lo: xr.0, hi: xr.1, scale: figure.x.scale, a: x0, b: x1 },
            ymap: Map { lo: yr.0, hi: yr.1, scale: figure.y.scale, a: y1, b: y0 },
            y2map,
            values,
            legend_x: x1 + axis2,
            stride: figure.series.iter().map(|s| s.points.len()).sum::<usize>().div_ceil(MAX_DRAWN_POINTS).max(1),
        })
    }

    /// The map of a series' y axis.
    fn y_of(&self, right: bool) -> &Map {
        if right {
            self.y2map.as_ref().unwrap_or(&self.ymap)
        } else {
            &self.ymap
        }
    }

    /// Frame, grid, ticks and axis labels.
    fn frame(&self, out: &mut String) {
        let (x0, x1, y0, y1) = (self.x0, self.x1, self.y0, self.y1);
        let _ = write!(
            out,
            r##"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="none" stroke="#444"/>"##,
            x1 - x0,
            y1 - y0
        );
        let (xt, yt) = (self.xmap.ticks(), self.ymap.ticks());
        for &t in &xt.at {
            let px = self.xmap.px(t);
            let _ = write!(
                out,
                r##"<line x1="{px:.1}" y1="{y0}" x2="{px:.1}" y2="{y1}" stroke="#e4e4e4"/><text class="tick-x" x="{px:.1}" y="{}" text-anchor="middle">{}</text>"##,
                y1 + 16.0,
                number(t)
            );
        }
        for &t in &yt.at {
            let py = self.ymap.px(t);
            let _ = write!(
                out,
                r##"<line x1="{x0}" y1="{py:.1}" x2="{x1}" y2="{py:.1}" stroke="#e4e4e4"/><text class="tick-y" x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
                x0 - 5.0,
                py + 4.0,
                number(t)
            );
        }
        let _ = write!(
            out,
            r#"<text class="label-x" x="{}" y="{}" text-anchor="middle">{}</text>"#,
            (x0 + x1) / 2.0,
            HEIGHT - 14.0,
            escape(&self.figure.x.label)
        );
        let _ = write!(
            out,
            r#"<text class="label-y" transform="translate(18 {}) rotate(-90)" text-anchor="middle">{}</text>"#,
            (y0 + y1) / 2.0,
            escape(&self.figure.y.label)
        );
        let mut sparse: Vec<String> = [("x", xt.every_decades), ("y", yt.every_decades)]
            .into_iter()
            .filter_map(|(axis, every)| every.map(|k| format!("{axis} axis: a tick every {k} decades")))
            .collect();
        if let (Some(axis), Some(map)) = (&self.figure.y2, &self.y2map) {
            let y2t = map.ticks();
            for &t in &y2t.at {
                let py = map.px(t);
                let _ =
                    write!(out, r#"<text class="tick-y2" x="{}" y="{:.1}">{}</text>"#, x1 + 5.0, py + 4.0, number(t));
            }
            let _ = write!(
                out,
                r#"<text class="label-y2" transform="translate({} {}) rotate(90)" text-anchor="middle">{}</text>"#,
                x1 + 52.0,
                (y0 + y1) / 2.0,
                escape(&axis.label)
            );
            sparse.extend(y2t.every_decades.map(|k| format!("right axis: a tick every {k} decades")));
        }
        if !sparse.is_empty() {
            let _ = write!(
                out,
                r##"<text class="tick-note" x="{x0}" y="{}" fill="#9a4d00">{}</text>"##,
                HEIGHT - 2.0,
                escape(&sparse.join("; "))
            );
        }
    }

    /// The dashed reference lines with their labels.
    fn marks(&self, out: &mut String) {
        let (x0, x1, y0, y1) = (self.x0, self.x1, self.y0, self.y1);
        for m in &self.figure.marks {
            let (line, text, label) = match m {
                Mark::X(x, label) if x.is_finite() => {
                    let px = self.xmap.px(*x);
                    (
                        format!(r#"x1="{px:.1}" y1="{y0}" x2="{px:.1}" y2="{y1}""#),
                        format!(r#"x="{:.1}" y="{}""#, px + 3.0, y0 + 14.0),
                        label,
                    )
                }
                Mark::Y(y, label) if y.is_finite() => {
                    let py = self.ymap.px(*y);
                    (
                        format!(r#"x1="{x0}" y1="{py:.1}" x2="{x1}" y2="{py:.1}""#),
                        format!(r#"x="{}" y="{:.1}""#, x0 + 4.0, py - 4.0),
                        label,
                    )
                }
                _ => continue,
            };
            let _ = write!(
                out,
                r##"<g class="mark"><line {line} stroke="#777" stroke-dasharray="5 4"/><text {text} fill="#333">{}</text></g>"##,
                escape(label)
            );
        }
    }

    /// A note of how many finite points a log axis cannot show, and of the points left out
    /// past [`MAX_DRAWN_POINTS`].
    fn hidden_note(&self, out: &mut String) {
        if self.stride > 1 {
            let _ = write!(
                out,
                r##"<text class="thinned-note" x="{}" y="{}" fill="#9a4d00">every {}th point drawn (over {MAX_DRAWN_POINTS} points)</text>"##,
                self.x0,
                self.y0 - 4.0,
                self.stride
            );
        }
        let hidden = self
            .figure
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(move |p| (s.right, p)))
            .filter(|(right, p)| {
                p.x.is_finite() && p.y.is_finite() && !(self.xmap.shows(p.x) && self.y_of(*right).shows(p.y))
            })
            .count();
        if hidden > 0 {
            let _ = write!(
                out,
                r##"<text class="hidden-note" x="{}" y="{}" text-anchor="end" fill="#9a4d00">{hidden} point(s) ≤ 0 not shown on the log axes</text>"##,
                self.x1,
                self.y0 - 4.0
            );
        }
    }

    /// The series, clipped to the plot area: lines as paths, markers as circles carrying their
    /// data, hover text and link.
    fn series(&self, out: &mut String) {
        let _ = write!(
            out,
            r#"<clipPath id="area"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#area)">"#,
            self.x0,
            self.y0,
            self.x1 - self.x0,
            self.y1 - self.y0
        );
        for (k, s) in self.figure.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let (xmap, map) = (&self.xmap, self.y_of(s.right));
            let inside = |p: &&Point| p.x.is_finite() && p.y.is_finite() && xmap.shows(p.x) && map.shows(p.y);
            let _ = write!(out, r#"<g class="series" data-name="{}">"#, escape(&s.name));
            if matches!(s.style, Style::Line | Style::Dashed | Style::LineAndMarkers) {
                let mut d = String::new();
                for (j, p) in s.points.iter().step_by(self.stride).filter(inside).enumerate() {
                    let _ = write!(d, "{}{:.1},{:.1}", if j == 0 { "M" } else { " L" }, xmap.px(p.x), map.px(p.y));
                }
                let dash = if s.style == Style::Dashed { r#" stroke-dasharray="7 4""# } else { "" };
                let _ = write!(out, r#"<path d="{d}" fill="none" stroke="{colour}" stroke-width="1.8"{dash}/>"#);
            }
            if matches!(s.style, Style::Markers | Style::LineAndMarkers) {
                let radius = if s.points.len() > 400 { 1.6 } else { 4.5 };
                for p in s.points.iter().step_by(self.stride).filter(inside) {
                    let circle = self.marker(p, (xmap.px(p.x), map.px(p.y)), radius, colour);
                    match &p.href {
                        Some(href) => {
                            let _ = write!(out, r#"<a href="{}">{circle}</a>"#, escape(href));
                        }
                        None => out.push_str(&circle),
                    }
                }
            }
            out.push_str("</g>");
        }
        out.push_str("</g>");
    }

    /// One marker at pixel `at`, `radius` px, filled by its value on the ramp or else `colour`.
    fn marker(&self, p: &Point, at: (f64, f64), radius: f64, colour: &str) -> String {
        let fill = match (p.value, self.values) {
            (Some(v), Some((lo, hi))) if v.is_finite() => {
                ramp(if hi > lo { (v / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0) } else { 0.5 })
            }
            _ => colour.to_string(),
        };
        let mut attrs = format!(r#"data-x="{}" data-y="{}""#, p.x, p.y);
        for (name, value) in &p.data {
            let _ = write!(attrs, r#" data-{}="{}""#, escape(name), escape(value));
        }
        let title = p.label.as_ref().map(|l| format!("<title>{}</title>", escape(l))).unwrap_or_default();
        format!(
            r#"<circle class="point" cx="{:.1}" cy="{:.1}" r="{radius}" fill="{fill}" {attrs}>{title}</circle>"#,
            at.0, at.1
        )
    }

    /// The legend right of the plot area; returns the y (px) below its last entry.
    fn legend(&self, out: &mut String) -> f64 {
        let (mut ly, lx) = (self.y0 + 10.0, self.legend_x);
        for (k, s) in self.figure.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let swatch = match s.style {
                Style::Markers => format!(r#"<circle cx="{}" cy="{ly}" r="4.5" fill="{colour}"/>"#, lx + 9.0),
                Style::Dashed => format!(
                    r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="2" stroke-dasharray="5 3"/>"#,
                    lx + 18.0
                ),
                _ => format!(
                    r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="2"/>"#,
                    lx + 18.0
                ),
            };
            let _ = write!(
                out,
                r#"<g class="legend-item">{swatch}<text x="{}" y="{}">{}</text></g>"#,
                lx + 24.0,
                ly + 4.0,
                escape(&s.name)
            );
            ly += 18.0;
        }
        ly
    }

    /// The colour bar of the points' values, below the legend (from y = `below` px).
    fn colour_bar(&self, out: &mut String, below: f64) {
        let (Some(label), Some((lo, hi))) = (&self.figure.colour_bar, self.values) else { return };
        let (lx, top, h) = (self.legend_x, below + 12.0, 120.0);
        for j in 0..24 {
            let f = 1.0 - j as f64 / 23.0;
            let _ = write!(
                out,
                r#"<rect x="{lx}" y="{:.1}" width="14" height="{:.1}" fill="{}"/>"#,
                top + j as f64 * h / 24.0,
                h / 24.0 + 0.5,
                ramp(f)
            );
        }
        let _ = write!(
            out,
            r#"<g class="colour-bar"><text x="{}" y="{}">{}</text><text x="{}" y="{}">{}</text><text x="{lx}" y="{}">{}</text></g>"#,
            lx + 18.0,
            top + 8.0,
            number(hi),
            lx + 18.0,
            top + h,
            number(lo),
            top + h + 18.0,
            escape(label)
        );
    }
}

/// The most ticks an axis draws. An axis over more decades than this ticks every k-th
/// decade (and the figure says so); a linear axis is laid out to need at most about 8.
const MAX_TICKS: i64 = 12;

/// The least half-span of a linear axis, relative to the magnitude of its middle: below it
/// the span is no longer resolved by f64 (2.2e-16 relative) well enough to place ticks, so
/// an axis over one value, or over values equal to nine digits, is widened to this.
const MIN_RELATIVE_HALF_SPAN: f64 = 1e-9;

/// The least half-span of a linear axis (data units): a normal f64 (subnormals carry fewer
/// digits), so that an axis over subnormal values or around zero still has a span to divide.
const MIN_HALF_SPAN: f64 = 1e-300;

/// Pixels beyond the plot area past which a coordinate is clamped: the clip path hides it
/// anyway, and a coordinate of 1e300 px would print 300 digits.
const PX_CLAMP: f64 = 1e5;

/// A data-to-pixel map of one axis. `lo` and `hi` are in axis units: the value on a linear
/// axis, its log10 on a log axis; both finite with `lo < hi`.
struct Map {
    lo: f64,
    hi: f64,
    scale: Scale,
    a: f64,
    b: f64,
}

impl Map {
    fn t(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        }
    }
    fn px(&self, v: f64) -> f64 {
        // Halves, so that a span from -f64::MAX to f64::MAX does not overflow.
        let f = (self.t(v) / 2.0 - self.lo / 2.0) / (self.hi / 2.0 - self.lo / 2.0);
        (self.a + f * (self.b - self.a)).clamp(-PX_CLAMP, PX_CLAMP)
    }
    fn shows(&self, v: f64) -> bool {
        self.scale == Scale::Linear || v > 0.0
    }
    fn ticks(&self) -> Ticks {
        ticks(self.lo, self.hi, self.scale)
    }
}

/// The range, in axis units (see [`Map`]), of the finite (and, on a log axis, positive)
/// values, widened a little and never empty; None if there is no such value.
fn range(values: impl Iterator<Item = f64>, scale: Scale) -> Option<(f64, f64)> {
    let ok = |v: &f64| v.is_finite() && (scale == Scale::Linear || *v > 0.0);
    let (lo, hi) = values.filter(ok).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return None;
    }
    Some(match scale {
        Scale::Linear => {
            let (mid, half) = (lo / 2.0 + hi / 2.0, hi / 2.0 - lo / 2.0);
            let half = if half > 0.0 { 1.05 * half } else { 0.1 * mid.abs() };
            let half = half.max(MIN_RELATIVE_HALF_SPAN * mid.abs()).max(MIN_HALF_SPAN);
            ((mid - half).max(-f64::MAX), (mid + half).min(f64::MAX))
        }
        Scale::Log => {
            // log10 of a positive finite f64 lies in [-323.3, 308.3]: finite.
            let (a, b) = (lo.log10(), hi.log10());
            let pad = if b > a { 0.05 * (b - a) } else { 0.5 };
            (a - pad, b + pad)
        }
    })
}

/// An axis's ticks: their values, and the decades between two of them when a log axis spans
/// too many decades to tick each.
struct Ticks {
    at: Vec<f64>,
    every_decades: Option<i64>,
}

/// Ticks over `lo..hi` (axis units, finite, `lo < hi`): 1-2-5 steps on a linear axis,
/// decades (every k-th past [`MAX_TICKS`] of them, or 1-2-5 within a narrow decade span) on a
/// log axis. At most [`MAX_TICKS`] (27 within one or two decades) whatever the range.
fn ticks(lo: f64, hi: f64, scale: Scale) -> Ticks {
    match scale {
        Scale::Linear => {
            // A sixth of the span, in halves so that it cannot overflow; range() keeps it a
            // normal number and at least 3e-10 of the middle, so lo/step and hi/step are
            // below about 1e10 and their difference about 7.
            let raw = (hi / 2.0 - lo / 2.0) / 3.0;
            let mag = 10f64.powf(raw.log10().floor());
            let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
            let (first, last) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
            let stride = (last.saturating_sub(first) / MAX_TICKS).saturating_add(1);
            let at = (0..=MAX_TICKS)
                .map(|j| first.saturating_add(j * stride))
                .take_while(|k| *k <= last)
                .map(|k| if k == 0 { 0.0 } else { k as f64 * step })
                .collect();
            Ticks { at, every_decades: None }
        }
        Scale::Log => {
            let (a, b) = (lo.ceil() as i64, hi.floor() as i64);
            let decades = b - a + 1;
            if decades >= 2 {
                let stride = (decades + MAX_TICKS - 1) / MAX_TICKS;
                let at = (0..MAX_TICKS)
                    .map(|j| a + j * stride)
                    .take_while(|e| *e <= b)
                    .map(|e| 10f64.powi(e as i32))
                    .filter(|t| *t > 0.0 && t.is_finite())
                    .collect();
                return Ticks { at, every_decades: (stride > 1).then_some(stride) };
            }
            let (e0, e1) = (lo.floor() as i32, hi.ceil() as i32);
            let (vlo, vhi) = (10f64.powf(lo), 10f64.powf(hi));
            let within = |mantissas: &[f64]| -> Vec<f64> {
                (e0..=e1)
                    .flat_map(|e| mantissas.iter().map(move |m| m * 10f64.powi(e)))
                    .filter(|t| *t >= vlo && *t <= vhi && *t > 0.0 && t.is_finite())
                    .collect()
            };
            let coarse = within(&[1.0, 2.0, 5.0]);
            let at = if coarse.len() >= 3 { coarse } else { within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]) };
            Ticks { at, every_decades: None }
        }
    }
}

/// A tick or legend number, short: 0.25, 120, 1e-3, 2.5e4.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.2e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
    }
}

/// A colour of a blue–yellow ramp (viridis endpoints and middle) at f in [0, 1].
fn ramp(f: f64) -> String {
    let stops = [(68.0, 1.0, 84.0), (33.0, 145.0, 140.0), (253.0, 231.0, 37.0)];
    let f = f.clamp(0.0, 1.0) * 2.0;
    let (i, t) = if f >= 1.0 { (1, f - 1.0) } else { (0, f) };
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: f64, q: f64| (p + t * (q - p)).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Escapes text for XML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_carries_its_points_and_links() {
        let mut f = Figure::new("demo", "G′ & G″", Axis::log("γ0 (–)"), Axis::log("G (Pa)"));
        let mut p = Point::at(0.1, 2.0);
        p.href = Some("/run.html?id=3".into());
        p.data.push(("run".into(), "3".into()));
        f.series.push(Series::new("G′", Style::LineAndMarkers, vec![p, Point::at(1.0, 3.0)]));
        f.marks.push(Mark::X(0.5, "linear limit".into()));
        let svg = f.to_svg();
        assert!(svg.contains(r#"data-plot="demo""#) && svg.contains("G′ &amp; G″"));
        assert_eq!(svg.matches("<circle class=\"point\"").count(), 2);
        assert!(svg.contains(r#"<a href="/run.html?id=3">"#) && svg.contains(r#"data-run="3""#));
        assert!(svg.contains("linear limit"));
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let labels: Vec<String> = ticks(0.0, 1.0, Scale::Linear).at.into_iter().map(number).collect();
        assert_eq!(labels, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
        assert_eq!(ticks(0.05f64.log10(), 20f64.log10(), Scale::Log).at, vec![0.1, 1.0, 10.0]);
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(1.5e-5), "1.5e-5");
    }

    #[test]
    fn an_empty_figure_says_so() {
        let f = Figure::new("none", "nothing", Axis::linear("x (m)"), Axis::linear("y (m)"));
        assert!(f.to_svg().contains("no data"));
    }

    /// Every range of values a spec or dataset can carry, f64's extremes included: each gives
    /// a finite, capped set of finite ticks inside its axis.
    #[test]
    fn ticks_over_any_range_are_few_finite_and_inside() {
        let tiny = f64::from_bits(1); // 5e-324, the least subnormal
        let cases: [&[f64]; 9] = [
            &[0.0, tiny],
            &[tiny],
            &[tiny, 2.0 * tiny],
            &[1e-300, 1e300],
            &[-f64::MAX, f64::MAX],
            &[f64::MAX],
            &[1e5, 1e5 + 1e-10],
            &[0.0],
            &[-3.0, -3.0],
        ];
        for values in cases {
            for scale in [Scale::Linear, Scale::Log] {
                let Some((lo, hi)) = range(values.iter().copied(), scale) else {
                    assert!(scale == Scale::Log && values.iter().all(|v| *v <= 0.0), "{values:?}");
                    continue;
                };
                assert!(lo.is_finite() && hi.is_finite() && lo < hi, "{values:?} {scale:?}: {lo} {hi}");
                let t = ticks(lo, hi, scale);
                assert!(t.at.len() as i64 <= 27, "{values:?} {scale:?}: {} ticks", t.at.len());
                let map = Map { lo, hi, scale, a: 0.0, b: 100.0 };
                for &v in &t.at {
                    let px = map.px(v);
                    // A tick lies on its axis: inside the area, to round-off.
                    assert!(v.is_finite() && (-1e-6..=100.0 + 1e-6).contains(&px), "{values:?} {scale:?}: {v} at {px}");
                }
            }
        }
        let wide = ticks(-330.0, 330.0, Scale::Log);
        // 661 decades in ticks of ⌈661/12⌉ = 56.
        assert_eq!(wide.every_decades, Some(56));
        assert!(wide.at.len() as i64 <= MAX_TICKS);
    }

    #[test]
    fn a_figure_over_600_decades_draws_few_ticks_and_says_so() {
        let mut f = Figure::new("wide", "wide", Axis::log("ω (rad/s)"), Axis::log("G (Pa)"));
        f.series.push(Series::xy("G′", Style::Markers, [(1e-300, 1.0), (1e300, 2.0)]));
        let svg = f.to_svg();
        assert!(svg.matches("class=\"tick-x\"").count() as i64 <= MAX_TICKS, "{svg}");
        assert!(svg.contains("x axis: a tick every"), "{svg}");
    }

    #[test]
    fn a_figure_of_a_million_points_draws_at_most_its_budget() {
        let mut f = Figure::new("many", "many", Axis::linear("t (s)"), Axis::linear("τ (Pa)"));
        f.series.push(Series::xy("τ", Style::Markers, (0..1_000_000).map(|k| (k as f64, (k % 7) as f64))));
        let svg = f.to_svg();
        assert!(svg.matches("<circle class=\"point\"").count() <= MAX_DRAWN_POINTS, "drew too many");
        assert!(svg.contains("every 50th point drawn"));
    }
}
