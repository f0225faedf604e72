//! The plot: a builder collecting series in data coordinates, laid out on a [`Frame`] and written
//! as one standalone SVG document by [`Plot::to_svg`].

use std::fmt::{self, Write as _};

use crate::axis::{format_tick, nice_ticks};
use crate::escape::escape;
use crate::style::Style;

/// Font size of tick labels, axis labels, legend and annotations, in px.
const FONT_PX: f64 = 12.0;
/// Font size of the title, in px.
const TITLE_PX: f64 = 15.0;
/// Estimated width of one character at [`FONT_PX`], for the legend box and label placement.
const CHAR_PX: f64 = 0.6 * FONT_PX;
/// Colour of axes, ticks and text.
const INK: &str = "#333333";
/// Colour of the grid lines.
const GRID: &str = "#e6e6e6";
/// Attributes of a label drawn over the data: a white outline under the glyphs keeps it legible
/// where it crosses a line.
const HALO: &str = r#"stroke="white" stroke-width="3" stroke-linejoin="round" paint-order="stroke""#;
/// Height of one legend row, in px.
const LEGEND_ROW: f64 = 18.0;
/// Share of a category's width taken by its group of bars.
const BAR_GROUP: f64 = 0.8;
/// Padding added to each side of an automatic range, as a share of the data's span.
const PAD: f64 = 0.05;
/// Smallest picture drawn, in px: room for the margins and a plot area.
const MIN_SIZE: (u32, u32) = (160, 120);
/// Horizontal and vertical px per tick wanted, for the number of ticks.
const TICK_SPACING_PX: (f64, f64) = (90.0, 55.0);

/// One thing drawn, in the order added.
#[derive(Debug, Clone)]
enum Item {
    Line { points: Vec<(f64, f64)>, style: Style },
    Scatter { points: Vec<(f64, f64)>, style: Style },
    Bars { categories: Vec<String>, values: Vec<f64>, errors: Option<Vec<f64>>, style: Style },
    HLine { y: f64, label: String, style: Style },
    VLine { x: f64, label: String, style: Style },
    Text { x: f64, y: f64, text: String },
}

impl Item {
    /// The style and legend sample of a series that has a legend name.
    fn legend(&self) -> Option<(&str, Sample, &Style)> {
        let (style, sample) = match self {
            Item::Line { style, .. } | Item::HLine { style, .. } | Item::VLine { style, .. } => (style, Sample::Line),
            Item::Scatter { style, .. } => (style, Sample::Marker),
            Item::Bars { style, .. } => (style, Sample::Bar),
            Item::Text { .. } => return None,
        };
        style.legend_name().map(|name| (name, sample, style))
    }
}

/// What a legend row shows next to its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sample {
    Line,
    Marker,
    Bar,
}

/// A 2-D plot under construction: size, labels, ranges and the series, drawn in the order added
/// (later ones on top). Build it with the chained methods and render it with [`Plot::to_svg`].
///
/// When any [`Plot::bars`] series is present the horizontal axis is categorical: the categories
/// of all bar series, in order of first appearance, sit at x = 0, 1, 2, …, and bar series share
/// each category side by side. Lines, points and annotations then use those same x values.
#[derive(Debug, Clone)]
pub struct Plot {
    width_px: u32,
    height_px: u32,
    title: String,
    x_label: String,
    y_label: String,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    equal_aspect: bool,
    items: Vec<Item>,
}

/// Where the plot area lies in the picture and which data ranges it shows, as [`Plot::frame`]
/// lays it out; [`Frame::to_px`] maps data to pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Left edge of the plot area, in px from the left of the picture.
    pub left: f64,
    /// Top edge of the plot area, in px from the top of the picture.
    pub top: f64,
    /// Width of the plot area, in px.
    pub width: f64,
    /// Height of the plot area, in px.
    pub height: f64,
    /// Data range shown horizontally, `(low, high)`, low at the left edge.
    pub x: (f64, f64),
    /// Data range shown vertically, `(low, high)`, low at the bottom edge.
    pub y: (f64, f64),
}

impl Frame {
    /// The pixel (from the top left of the picture, y down) of the data point (x, y).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let (sx, sy) = self.px_per_unit();
        (self.left + (x - self.x.0) * sx, self.top + self.height - (y - self.y.0) * sy)
    }

    /// Pixels per data unit, horizontally and vertically (equal under [`Plot::equal_aspect`]).
    pub fn px_per_unit(&self) -> (f64, f64) {
        (self.width / (self.x.1 - self.x.0), self.height / (self.y.1 - self.y.0))
    }

    /// Whether the pixel is a finite point of the plot area, give or take half a pixel.
    fn contains(&self, (px, py): (f64, f64)) -> bool {
        px.is_finite()
            && py.is_finite()
            && px >= self.left - 0.5
            && px <= self.left + self.width + 0.5
            && py >= self.top - 0.5
            && py <= self.top + self.height + 0.5
    }

    fn right(&self) -> f64 {
        self.left + self.width
    }

    fn bottom(&self) -> f64 {
        self.top + self.height
    }
}

/// The smallest and largest finite values seen; empty (lo > hi) until one is.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: f64,
    hi: f64,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { lo: f64::INFINITY, hi: f64::NEG_INFINITY };

    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    /// The range to show: the bounds widened by [`PAD`] of their span on each side (a single
    /// value by 10% of itself, or by 1 if zero; nothing at all gives 0 to 1). With `anchor_zero`
    /// a bound at zero stays at zero, so that bars start on the axis.
    fn padded(self, anchor_zero: bool) -> (f64, f64) {
        if self.lo > self.hi {
            return (0.0, 1.0);
        }
        let (mut lo, mut hi) = (self.lo, self.hi);
        if hi == lo {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo, hi) = (lo - d, hi + d);
        }
        let pad = PAD * (hi - lo);
        let lo = if anchor_zero && lo == 0.0 { 0.0 } else { lo - pad };
        let hi = if anchor_zero && hi == 0.0 { 0.0 } else { hi + pad };
        (lo, hi)
    }
}

/// A fixed range, ordered, when it is finite and not empty.
fn usable(range: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let (a, b) = range?;
    let (lo, hi) = (a.min(b), a.max(b));
    (lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo).then_some((lo, hi))
}

/// A coordinate written with at most two decimals and no trailing zeros.
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = format!("{:.2}", self.0);
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
        f.write_str(if s == "-0" { "0" } else { s })
    }
}

/// The `stroke`, `stroke-width` and `stroke-dasharray` attributes of a style.
fn stroke(style: &Style) -> String {
    let dash = match style.dash.as_deref() {
        Some(d) if !d.is_empty() => format!(r#" stroke-dasharray="{}""#, escape(d)),
        _ => String::new(),
    };
    format!(r#"stroke="{}" stroke-width="{}"{dash}"#, escape(&style.color), Num(style.line_px()))
}

/// Whether every coordinate is finite, so that an element may be written.
fn finite(coords: &[f64]) -> bool {
    coords.iter().all(|c| c.is_finite())
}

impl Plot {
    /// An empty plot of `width_px` × `height_px` (at least 160 × 120), with no title or labels,
    /// automatic ranges and independent scales.
    pub fn new(width_px: u32, height_px: u32) -> Self {
        Self {
            width_px: width_px.max(MIN_SIZE.0),
            height_px: height_px.max(MIN_SIZE.1),
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_range: None,
            y_range: None,
            equal_aspect: false,
            items: Vec::new(),
        }
    }

    /// The title, centred above the plot area.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// The label under the horizontal axis.
    pub fn x_label(mut self, label: impl Into<String>) -> Self {
        self.x_label = label.into();
        self
    }

    /// The label beside the vertical axis.
    pub fn y_label(mut self, label: impl Into<String>) -> Self {
        self.y_label = label.into();
        self
    }

    /// Shows x from `lo` to `hi` (either order) instead of the automatic range; data outside is
    /// clipped. Ignored when not finite or empty. Under [`Plot::equal_aspect`] the range may be
    /// widened about its centre.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Shows y from `lo` to `hi`, as [`Plot::x_range`] does x.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// With `true`, one data unit takes as many pixels in x as in y, so that slopes and angles
    /// look true: whichever range would be drawn at the larger scale is widened about its centre.
    pub fn equal_aspect(mut self, on: bool) -> Self {
        self.equal_aspect = on;
        self
    }

    /// A polyline through `points` (x, y); a non-finite point breaks the line.
    pub fn line(mut self, points: &[(f64, f64)], style: Style) -> Self {
        self.items.push(Item::Line { points: points.to_vec(), style });
        self
    }

    /// A marker at each of `points` (x, y); non-finite points are skipped.
    pub fn scatter(mut self, points: &[(f64, f64)], style: Style) -> Self {
        self.items.push(Item::Scatter { points: points.to_vec(), style });
        self
    }

    /// A bar from zero to `values[i]` for each of `categories[i]` (extra entries of the longer
    /// slice are ignored), with an error bar of ± `errors[i]` when given and finite. Several bar
    /// series are grouped side by side within each category. Non-finite values are skipped.
    pub fn bars(mut self, categories: &[String], values: &[f64], errors: Option<&[f64]>, style: Style) -> Self {
        let n = categories.len().min(values.len());
        self.items.push(Item::Bars {
            categories: categories[..n].to_vec(),
            values: values[..n].to_vec(),
            errors: errors.map(<[f64]>::to_vec),
            style,
        });
        self
    }

    /// A horizontal line across the plot at height `y`, with `label` (none when empty) at its
    /// right end. Skipped when `y` is not finite.
    pub fn hline(mut self, y: f64, label: impl Into<String>, style: Style) -> Self {
        self.items.push(Item::HLine { y, label: label.into(), style });
        self
    }

    /// A vertical line across the plot at `x`, with `label` (none when empty) near its top;
    /// labels of successive vertical lines are stacked so that close lines stay readable.
    /// Skipped when `x` is not finite.
    pub fn vline(mut self, x: f64, label: impl Into<String>, style: Style) -> Self {
        self.items.push(Item::VLine { x, label: label.into(), style });
        self
    }

    /// `text` centred on the data point (x, y). Not drawn when the point lies outside the plot
    /// area; it does not widen the automatic ranges.
    pub fn text(mut self, x: f64, y: f64, text: impl Into<String>) -> Self {
        self.items.push(Item::Text { x, y, text: text.into() });
        self
    }

    /// The categories of the bar series, in order of first appearance.
    fn categories(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for item in &self.items {
            if let Item::Bars { categories, .. } = item {
                for c in categories {
                    if !out.contains(&c.as_str()) {
                        out.push(c);
                    }
                }
            }
        }
        out
    }

    /// Width of the legend column right of the plot area, in px; zero without named series.
    fn legend_width(&self) -> f64 {
        let longest = self.items.iter().filter_map(Item::legend).map(|(name, ..)| name.chars().count()).max();
        longest.map_or(0.0, |n| 14.0 + 28.0 + n as f64 * CHAR_PX)
    }

    /// The plot area and data ranges [`Plot::to_svg`] draws: margins for the title, labels and
    /// legend, ranges fixed or automatic (the data's bounds and reference lines, padded; bars
    /// include zero; categories span −0.5 to n − 0.5), equalised under [`Plot::equal_aspect`].
    pub fn frame(&self) -> Frame {
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        let top = if self.title.is_empty() { 16.0 } else { 40.0 };
        let bottom = 34.0 + if self.x_label.is_empty() { 0.0 } else { 20.0 };
        let left = 60.0 + if self.y_label.is_empty() { 0.0 } else { 20.0 };
        let right = 16.0 + self.legend_width();
        let (width, height) = ((w - left - right).max(20.0), (h - top - bottom).max(20.0));

        let (mut xb, mut yb) = (Bounds::EMPTY, Bounds::EMPTY);
        let mut has_bars = false;
        for item in &self.items {
            match item {
                Item::Line { points, .. } | Item::Scatter { points, .. } => {
                    for &(x, y) in points.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
                        xb.add(x);
                        yb.add(y);
                    }
                }
                Item::Bars { values, errors, .. } => {
                    has_bars = true;
                    yb.add(0.0);
                    for (i, &v) in values.iter().enumerate().filter(|(_, v)| v.is_finite()) {
                        yb.add(v);
                        if let Some(e) = errors.as_ref().and_then(|e| e.get(i)).filter(|e| e.is_finite()) {
                            yb.add(v - e.abs());
                            yb.add(v + e.abs());
                        }
                    }
                }
                Item::HLine { y, .. } => yb.add(*y),
                Item::VLine { x, .. } => xb.add(*x),
                Item::Text { .. } => {}
            }
        }
        let n_categories = self.categories().len();
        let auto_x = if n_categories > 0 { (-0.5, n_categories as f64 - 0.5) } else { xb.padded(false) };
        let mut x = usable(self.x_range).unwrap_or(auto_x);
        let mut y = usable(self.y_range).unwrap_or_else(|| yb.padded(has_bars));

        if self.equal_aspect {
            let (sx, sy) = (width / (x.1 - x.0), height / (y.1 - y.0));
            let s = sx.min(sy);
            if s.is_finite() && s > 0.0 {
                let widen = |(lo, hi): (f64, f64), px: f64| {
                    let (centre, half) = (0.5 * (lo + hi), 0.5 * px / s);
                    (centre - half, centre + half)
                };
                if sx > s {
                    x = widen(x, width);
                }
                if sy > s {
                    y = widen(y, height);
                }
            }
        }
        Frame { left, top, width, height, x, y }
    }

    /// The complete standalone SVG document: white background, grid and 1-2-5 ticks, the series
    /// clipped to the plot area, reference-line labels, annotations, title, axis labels and the
    /// legend. All text is escaped; nothing non-finite is written.
    pub fn to_svg(&self) -> String {
        let mut out = String::with_capacity(8192);
        // Writing to a String cannot fail.
        let _ = self.render(&mut out);
        out
    }

    fn render(&self, o: &mut String) -> fmt::Result {
        let f = self.frame();
        let (w, h) = (self.width_px, self.height_px);
        writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="{FONT_PX}">"#
        )?;
        writeln!(o, r#"<rect x="0" y="0" width="{w}" height="{h}" fill="white"/>"#)?;
        self.render_axes(o, &f)?;
        self.render_data(o, &f)?;
        writeln!(
            o,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{INK}" stroke-width="1"/>"#,
            Num(f.left),
            Num(f.top),
            Num(f.width),
            Num(f.height)
        )?;
        self.render_labels(o, &f)?;
        self.render_legend(o, &f)?;
        writeln!(o, "</svg>")
    }

    /// Grid lines, tick marks and tick labels on both axes.
    fn render_axes(&self, o: &mut String, f: &Frame) -> fmt::Result {
        let categories = self.categories();
        let x_ticks: Vec<(f64, String)> = if categories.is_empty() {
            let target = (f.width / TICK_SPACING_PX.0).round().max(2.0) as usize;
            let t = nice_ticks(f.x.0, f.x.1, target);
            t.values.iter().map(|&v| (v, format_tick(v, t.step))).collect()
        } else {
            categories.iter().enumerate().map(|(i, c)| (i as f64, (*c).to_owned())).collect()
        };
        for (v, label) in x_ticks {
            let (px, _) = f.to_px(v, f.y.0);
            if !f.contains((px, f.top)) {
                continue;
            }
            if categories.is_empty() {
                writeln!(
                    o,
                    r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="{GRID}" stroke-width="1"/>"#,
                    Num(px),
                    Num(f.top),
                    Num(f.bottom())
                )?;
            }
            writeln!(
                o,
                r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="{INK}" stroke-width="1"/>"#,
                Num(px),
                Num(f.bottom()),
                Num(f.bottom() + 5.0)
            )?;
            writeln!(
                o,
                r#"<text x="{}" y="{}" text-anchor="middle" fill="{INK}">{}</text>"#,
                Num(px),
                Num(f.bottom() + 18.0),
                escape(&label)
            )?;
        }
        let target = (f.height / TICK_SPACING_PX.1).round().max(2.0) as usize;
        let t = nice_ticks(f.y.0, f.y.1, target);
        for &v in &t.values {
            let (_, py) = f.to_px(f.x.0, v);
            if !f.contains((f.left, py)) {
                continue;
            }
            writeln!(
                o,
                r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="{GRID}" stroke-width="1"/>"#,
                Num(py),
                Num(f.left),
                Num(f.right())
            )?;
            writeln!(
                o,
                r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="{INK}" stroke-width="1"/>"#,
                Num(py),
                Num(f.left - 5.0),
                Num(f.left)
            )?;
            writeln!(
                o,
                r#"<text x="{}" y="{}" text-anchor="end" fill="{INK}">{}</text>"#,
                Num(f.left - 8.0),
                Num(py + 4.0),
                escape(&format_tick(v, t.step))
            )?;
        }
        Ok(())
    }

    /// The series and reference lines, in a nested viewport that clips them to the plot area.
    fn render_data(&self, o: &mut String, f: &Frame) -> fmt::Result {
        let (l, t, w, h) = (Num(f.left), Num(f.top), Num(f.width), Num(f.height));
        writeln!(o, r#"<svg x="{l}" y="{t}" width="{w}" height="{h}" viewBox="{l} {t} {w} {h}" overflow="hidden">"#)?;
        let categories = self.categories();
        let bar_series = self.items.iter().filter(|i| matches!(i, Item::Bars { .. })).count();
        let mut bar_index = 0;
        for item in &self.items {
            match item {
                Item::Line { points, style } => {
                    let px: Vec<Option<(f64, f64)>> = points
                        .iter()
                        .map(|&(x, y)| Some(f.to_px(x, y)).filter(|&(a, b)| finite(&[x, y, a, b])))
                        .collect();
                    for run in px.split(Option::is_none).filter(|r| r.len() >= 2) {
                        let coords: Vec<String> =
                            run.iter().flatten().map(|&(a, b)| format!("{},{}", Num(a), Num(b))).collect();
                        writeln!(o, r#"<polyline points="{}" fill="none" {}/>"#, coords.join(" "), stroke(style))?;
                    }
                }
                Item::Scatter { points, style } => {
                    let (color, r) = (escape(&style.color), Num(style.marker_px()));
                    let paint = if style.hollow {
                        format!(r#"fill="none" stroke="{color}" stroke-width="1""#)
                    } else {
                        format!(r#"fill="{color}""#)
                    };
                    for &(x, y) in points {
                        let (a, b) = f.to_px(x, y);
                        if finite(&[x, y, a, b]) {
                            writeln!(o, r#"<circle cx="{}" cy="{}" r="{r}" {paint}/>"#, Num(a), Num(b))?;
                        }
                    }
                }
                Item::Bars { categories: cats, values, errors, style } => {
                    let width = BAR_GROUP / bar_series.max(1) as f64;
                    let offset = -0.5 * BAR_GROUP + (bar_index as f64 + 0.5) * width;
                    bar_index += 1;
                    for (i, (cat, &v)) in cats.iter().zip(values).enumerate() {
                        let Some(k) = categories.iter().position(|c| c == cat) else { continue };
                        let centre = k as f64 + offset;
                        let (x0, y0) = f.to_px(centre - 0.45 * width, 0.0);
                        let (x1, y1) = f.to_px(centre + 0.45 * width, v);
                        if !finite(&[v, x0, y0, x1, y1]) {
                            continue;
                        }
                        writeln!(
                            o,
                            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                            Num(x0.min(x1)),
                            Num(y0.min(y1)),
                            Num((x1 - x0).abs()),
                            Num((y1 - y0).abs()),
                            escape(&style.color)
                        )?;
                        let Some(e) = errors.as_ref().and_then(|e| e.get(i)).map(|e| e.abs()) else { continue };
                        let (cx, lo) = f.to_px(centre, v - e);
                        let (_, hi) = f.to_px(centre, v + e);
                        let cap = 0.25 * (x1 - x0).abs();
                        if finite(&[cx, lo, hi, cap]) {
                            let (cx, lo, hi) = (Num(cx), Num(lo), Num(hi));
                            let (c0, c1) = (Num(cx.0 - cap), Num(cx.0 + cap));
                            writeln!(
                                o,
                                r#"<path d="M{cx} {lo}V{hi}M{c0} {lo}H{c1}M{c0} {hi}H{c1}" fill="none" stroke="{INK}" stroke-width="1.2"/>"#
                            )?;
                        }
                    }
                }
                Item::HLine { y, style, .. } => {
                    let (_, py) = f.to_px(f.x.0, *y);
                    if finite(&[*y, py]) {
                        writeln!(
                            o,
                            r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" {3}/>"#,
                            Num(py),
                            Num(f.left),
                            Num(f.right()),
                            stroke(style)
                        )?;
                    }
                }
                Item::VLine { x, style, .. } => {
                    let (px, _) = f.to_px(*x, f.y.0);
                    if finite(&[*x, px]) {
                        writeln!(
                            o,
                            r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" {3}/>"#,
                            Num(px),
                            Num(f.top),
                            Num(f.bottom()),
                            stroke(style)
                        )?;
                    }
                }
                Item::Text { .. } => {}
            }
        }
        writeln!(o, "</svg>")
    }

    /// Reference-line labels, annotations, title and axis labels.
    fn render_labels(&self, o: &mut String, f: &Frame) -> fmt::Result {
        let mut vlines = 0;
        for item in &self.items {
            match item {
                Item::HLine { y, label, style } if !label.is_empty() => {
                    let (_, py) = f.to_px(f.x.0, *y);
                    if f.contains((f.left, py)) {
                        writeln!(
                            o,
                            r#"<text x="{}" y="{}" text-anchor="end" fill="{}" {HALO}>{}</text>"#,
                            Num(f.right() - 4.0),
                            Num(py - 4.0),
                            escape(&style.color),
                            escape(label)
                        )?;
                    }
                }
                Item::VLine { x, label, style } if !label.is_empty() => {
                    let (px, _) = f.to_px(*x, f.y.0);
                    let py = f.top + 14.0 * (1.0 + (vlines % 8) as f64);
                    vlines += 1;
                    if f.contains((px, f.top)) {
                        // Right of the line, or left of it where the label would leave the area.
                        let fits_right = px + 4.0 + CHAR_PX * label.chars().count() as f64 <= f.right();
                        let (x, anchor) = if fits_right { (px + 4.0, "start") } else { (px - 4.0, "end") };
                        writeln!(
                            o,
                            r#"<text x="{}" y="{}" text-anchor="{anchor}" fill="{}" {HALO}>{}</text>"#,
                            Num(x),
                            Num(py),
                            escape(&style.color),
                            escape(label)
                        )?;
                    }
                }
                Item::Text { x, y, text } => {
                    let (px, py) = f.to_px(*x, *y);
                    if finite(&[*x, *y]) && f.contains((px, py)) {
                        writeln!(
                            o,
                            r#"<text x="{}" y="{}" text-anchor="middle" fill="{INK}" {HALO}>{}</text>"#,
                            Num(px),
                            Num(py + 4.0),
                            escape(text)
                        )?;
                    }
                }
                _ => {}
            }
        }
        if !self.title.is_empty() {
            writeln!(
                o,
                r#"<text x="{}" y="24" text-anchor="middle" font-size="{TITLE_PX}" font-weight="bold" fill="{INK}">{}</text>"#,
                Num(0.5 * f64::from(self.width_px)),
                escape(&self.title)
            )?;
        }
        if !self.x_label.is_empty() {
            writeln!(
                o,
                r#"<text x="{}" y="{}" text-anchor="middle" fill="{INK}">{}</text>"#,
                Num(f.left + 0.5 * f.width),
                Num(f.bottom() + 40.0),
                escape(&self.x_label)
            )?;
        }
        if !self.y_label.is_empty() {
            writeln!(
                o,
                r#"<text transform="translate(18 {}) rotate(-90)" text-anchor="middle" fill="{INK}">{}</text>"#,
                Num(f.top + 0.5 * f.height),
                escape(&self.y_label)
            )?;
        }
        Ok(())
    }

    /// One row per named series, right of the plot area: a sample of the line, marker or bar and
    /// the name.
    fn render_legend(&self, o: &mut String, f: &Frame) -> fmt::Result {
        let x = f.right() + 14.0;
        for (row, (name, sample, style)) in self.items.iter().filter_map(Item::legend).enumerate() {
            let y = f.top + 4.0 + LEGEND_ROW * (row as f64 + 0.5);
            match sample {
                Sample::Line => writeln!(
                    o,
                    r#"<line x1="{}" y1="{2}" x2="{}" y2="{2}" {3}/>"#,
                    Num(x),
                    Num(x + 20.0),
                    Num(y),
                    stroke(style)
                )?,
                Sample::Marker => {
                    let color = escape(&style.color);
                    let paint = if style.hollow {
                        format!(r#"fill="none" stroke="{color}" stroke-width="1""#)
                    } else {
                        format!(r#"fill="{color}""#)
                    };
                    writeln!(
                        o,
                        r#"<circle cx="{}" cy="{}" r="{}" {paint}/>"#,
                        Num(x + 10.0),
                        Num(y),
                        Num(style.marker_px())
                    )?
                }
                Sample::Bar => writeln!(
                    o,
                    r#"<rect x="{}" y="{}" width="12" height="12" fill="{}"/>"#,
                    Num(x + 4.0),
                    Num(y - 6.0),
                    escape(&style.color)
                )?,
            }
            writeln!(o, r#"<text x="{}" y="{}" fill="{INK}">{}</text>"#, Num(x + 28.0), Num(y + 4.0), escape(name))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks that `svg` is well-formed XML as far as this writer can get it wrong: one root,
    /// every tag closed in order, attribute quotes paired, every `&` an entity, and no markup
    /// characters outside tags.
    fn assert_well_formed(svg: &str) {
        let mut stack: Vec<&str> = Vec::new();
        let mut rest = svg.trim();
        let mut roots = 0;
        while let Some(start) = rest.find('<') {
            let text = &rest[..start];
            assert!(!text.contains('>'), "stray '>' in text {text:?}");
            assert!(!stack.is_empty() || text.trim().is_empty(), "text outside the root: {text:?}");
            let end = start + rest[start..].find('>').expect("unclosed tag");
            let tag = &rest[start + 1..end];
            assert!(!tag.contains('<'), "'<' inside tag {tag:?}");
            assert_eq!(tag.matches('"').count() % 2, 0, "unpaired quote in {tag:?}");
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop(), Some(name.trim()), "mismatched </{name}>");
            } else {
                if stack.is_empty() {
                    roots += 1;
                }
                if !tag.ends_with('/') {
                    stack.push(tag.split_whitespace().next().expect("empty tag"));
                }
            }
            rest = &rest[end + 1..];
        }
        assert!(rest.is_empty(), "trailing text {rest:?}");
        assert!(stack.is_empty(), "unclosed {stack:?}");
        assert_eq!(roots, 1);
        for (i, _) in svg.match_indices('&') {
            let after = &svg[i..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&#39;"].iter().any(|e| after.starts_with(e)),
                "bare & at {i}: {:?}",
                &after[..after.len().min(12)]
            );
        }
    }

    /// The document frame: starts with `<svg`, ends with `</svg>`, has no NaN or infinity.
    fn assert_document(svg: &str) {
        assert!(svg.starts_with("<svg"), "{svg}");
        assert!(svg.trim_end().ends_with("</svg>"), "{svg}");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        assert_well_formed(svg);
    }

    fn everything() -> Plot {
        let cats: Vec<String> = ["a", "b", "c"].map(String::from).into();
        Plot::new(640, 400)
            .title("all")
            .x_label("x")
            .y_label("y")
            .bars(&cats, &[1.0, -2.0, 3.0], Some(&[0.5, 0.2, f64::NAN]), Style::palette(0).named("first"))
            .bars(&cats, &[2.0, 1.0, 0.5], None, Style::palette(1).named("second"))
            .line(&[(0.0, 1.0), (1.0, 2.0), (2.0, 0.0)], Style::palette(2).dashed("4 2").named("line"))
            .scatter(&[(0.0, 3.0), (2.0, 2.5)], Style::palette(3).hollow(true).named("points"))
            .hline(2.2, "limit", Style::new("grey").dashed("5 3"))
            .vline(1.0, "here", Style::palette(4))
            .text(1.0, 3.0, "note")
    }

    #[test]
    fn document_with_every_kind_of_series_is_well_formed_xml() {
        let svg = everything().to_svg();
        assert_document(&svg);
        for s in ["<polyline", "<circle", "<rect", "<path", ">limit<", ">here<", ">note<", ">first<", ">second<"] {
            assert!(svg.contains(s), "missing {s}: {svg}");
        }
        assert!(svg.contains(r#"xmlns="http://www.w3.org/2000/svg""#) && svg.contains(r#"viewBox="0 0 640 400""#));
        assert!(svg.contains(r#"fill="white""#));
    }

    #[test]
    fn empty_plot_still_renders_axes_with_ticks() {
        let svg = Plot::new(400, 300).to_svg();
        assert_document(&svg);
        // The default range 0 to 1 with its ticks and grid lines.
        assert!(svg.contains(">0<") && svg.contains(">0.2<") && svg.contains(">1.0<"), "{svg}");
        assert!(svg.matches(GRID).count() >= 6, "{svg}");
        assert!(svg.contains(r##"fill="none" stroke="#333333""##), "frame missing: {svg}");
    }

    #[test]
    fn non_finite_points_are_skipped_never_written() {
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        let plot = Plot::new(400, 300)
            .line(&[(0.0, 0.0), (1.0, nan), (2.0, 2.0), (3.0, 3.0), (inf, 1.0)], Style::default())
            .scatter(&[(nan, 1.0), (1.0, 1.0), (1.0, -inf)], Style::default())
            .bars(&["a".to_string()], &[nan], Some(&[inf]), Style::default())
            .hline(nan, "nan line", Style::default())
            .vline(inf, "inf line", Style::default())
            .text(nan, 0.0, "lost")
            .x_range(nan, 1.0);
        let svg = plot.to_svg();
        assert_document(&svg);
        // The broken line is drawn as the one run of two finite points; the first point alone
        // makes no line.
        assert_eq!(svg.matches("<polyline").count(), 1, "{svg}");
        assert_eq!(svg.matches("<circle").count(), 1, "{svg}");
        assert!(!svg.contains("lost") && !svg.contains("line<"), "{svg}");
    }

    #[test]
    fn text_is_escaped_everywhere() {
        let evil = r#"<b>&"q"</b>"#;
        let safe = "&lt;b&gt;&amp;&quot;q&quot;&lt;/b&gt;";
        let svg = Plot::new(500, 300)
            .title(evil)
            .x_label(evil)
            .y_label(evil)
            .bars(&[evil.to_string()], &[1.0], None, Style::new(r#"red" onload="x"#).named(evil))
            .hline(0.5, evil, Style::default())
            .vline(0.0, evil, Style::default())
            .text(0.0, 0.5, evil)
            .to_svg();
        assert_document(&svg);
        assert!(!svg.contains("<b>"), "{svg}");
        // Title, both axis labels, the category, the legend, two line labels and the annotation.
        assert_eq!(svg.matches(safe).count(), 8, "{svg}");
        assert!(svg.contains(r#"fill="red&quot; onload=&quot;x""#), "{svg}");
    }

    #[test]
    fn a_point_maps_to_the_expected_pixel() {
        let plot =
            Plot::new(600, 400).x_range(0.0, 10.0).y_range(-50.0, 50.0).scatter(&[(2.5, 25.0)], Style::default());
        let f = plot.frame();
        assert_eq!((f.x, f.y), ((0.0, 10.0), (-50.0, 50.0)));
        let (px, py) = f.to_px(2.5, 25.0);
        assert!((px - (f.left + 0.25 * f.width)).abs() < 1e-9, "{px} {f:?}");
        assert!((py - (f.top + 0.25 * f.height)).abs() < 1e-9, "{py} {f:?}");
        assert_eq!(f.to_px(0.0, -50.0), (f.left, f.top + f.height));
        let svg = plot.to_svg();
        assert!(svg.contains(&format!(r#"<circle cx="{}" cy="{}""#, Num(px), Num(py))), "{svg}");
    }

    #[test]
    fn equal_aspect_gives_the_same_px_per_unit_on_both_axes() {
        // Data 100 wide and 10 high on a squarish area: y must be widened.
        let points = [(0.0, 0.0), (100.0, 10.0)];
        let f = Plot::new(500, 500).equal_aspect(true).line(&points, Style::default()).frame();
        let (sx, sy) = f.px_per_unit();
        assert!((sx / sy - 1.0).abs() < 1e-12, "{sx} vs {sy}");
        assert!(f.x.0 <= 0.0 && f.x.1 >= 100.0 && f.y.0 <= 0.0 && f.y.1 >= 10.0, "{f:?}");
        // A 45° line then rises as many px as it runs.
        let (a, b) = (f.to_px(10.0, 0.0), f.to_px(20.0, 10.0));
        assert!(((b.0 - a.0) - (a.1 - b.1)).abs() < 1e-9);
        // Tall data on a wide area: x is widened, fixed ranges included.
        let f = Plot::new(800, 300).equal_aspect(true).x_range(0.0, 1.0).y_range(0.0, 5.0).frame();
        let (sx, sy) = f.px_per_unit();
        assert!((sx / sy - 1.0).abs() < 1e-12, "{sx} vs {sy}");
        assert_eq!(f.y, (0.0, 5.0));
        assert!((0.5 * (f.x.0 + f.x.1) - 0.5).abs() < 1e-12 && f.x.1 - f.x.0 > 1.0, "{f:?}");
        // Without it the scales differ.
        let f = Plot::new(800, 300).x_range(0.0, 1.0).y_range(0.0, 5.0).frame();
        assert_eq!((f.x, f.y), ((0.0, 1.0), (0.0, 5.0)));
    }

    #[test]
    fn automatic_ranges_pad_the_data_and_bars_start_at_zero() {
        let f = Plot::new(400, 300).line(&[(10.0, 5.0), (20.0, 7.0)], Style::default()).frame();
        assert!((f.x.0 - 9.5).abs() < 1e-12 && (f.x.1 - 20.5).abs() < 1e-12, "{f:?}");
        assert!((f.y.0 - 4.9).abs() < 1e-12 && (f.y.1 - 7.1).abs() < 1e-12, "{f:?}");
        let cats: Vec<String> = vec!["p".into(), "q".into()];
        let f = Plot::new(400, 300).bars(&cats, &[2.0, 4.0], Some(&[1.0, 1.0]), Style::default()).frame();
        assert_eq!(f.x, (-0.5, 1.5));
        assert_eq!(f.y.0, 0.0);
        assert!((f.y.1 - 5.25).abs() < 1e-12, "{f:?}");
    }

    #[test]
    fn grouped_bars_share_each_category_side_by_side() {
        let cats: Vec<String> = vec!["p".into(), "q".into()];
        let plot = Plot::new(400, 300).bars(&cats, &[2.0, 4.0], Some(&[1.0, 0.5]), Style::new("#aa0000")).bars(
            &cats,
            &[3.0, 1.0],
            None,
            Style::new("#00aa00"),
        );
        let svg = plot.to_svg();
        assert_eq!(svg.matches(r##"fill="#aa0000""##).count(), 2, "{svg}");
        assert_eq!(svg.matches(r##"fill="#00aa00""##).count(), 2, "{svg}");
        assert_eq!(svg.matches("<path").count(), 2, "one error bar per bar of the first series: {svg}");
        // Category labels replace numeric x ticks.
        assert!(svg.contains(">p<") && svg.contains(">q<"), "{svg}");
        // The first series' bar in category q lies left of the second's.
        let f = plot.frame();
        let x_of = |color: &str, nth: usize| -> f64 {
            let at = svg.match_indices(&format!(r#"fill="{color}""#)).nth(nth).map(|(i, _)| i).unwrap_or(0);
            let rect = &svg[svg[..at].rfind("<rect").unwrap_or(0)..at];
            let x = rect.split("x=\"").nth(1).and_then(|s| s.split('"').next()).unwrap_or("nan");
            x.parse().unwrap_or(f64::NAN)
        };
        let (first_q, second_q) = (x_of("#aa0000", 1), x_of("#00aa00", 1));
        assert!(first_q < second_q && first_q > f.to_px(0.5, 0.0).0, "{first_q} {second_q}");
    }

    #[test]
    fn legend_lists_named_series_only() {
        let named = Plot::new(500, 300)
            .line(&[(0.0, 0.0), (1.0, 1.0)], Style::default().named("model"))
            .scatter(&[(0.5, 0.5)], Style::palette(1))
            .hline(0.2, "", Style::palette(2).named("floor"));
        let svg = named.to_svg();
        assert!(svg.contains(">model<") && svg.contains(">floor<"), "{svg}");
        // Legend names are the only texts without an anchor: two rows, none for the scatter.
        assert_eq!(svg.lines().filter(|l| l.starts_with("<text") && !l.contains("text-anchor")).count(), 2, "{svg}");
        // Without names there is no legend column, and the plot area is wider.
        let bare = Plot::new(500, 300).line(&[(0.0, 0.0), (1.0, 1.0)], Style::default());
        assert!(bare.frame().width > named.frame().width + 50.0);
        assert!(!bare.to_svg().lines().any(|l| l.starts_with("<text") && !l.contains("text-anchor")));
    }
}
