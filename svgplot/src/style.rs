//! How a series is drawn.

/// Distinct colours for series drawn side by side, in order of use (the "category10" set).
pub const PALETTE: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// The look of a series: colour, line width and dash, marker size and fill, and the name shown in
/// the legend. Build it with [`Style::new`] or [`Style::palette`] and the chained setters.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Any CSS colour (`"#1f77b4"`, `"grey"`, `"rgb(0,0,0)"`), for strokes, markers and bars.
    pub color: String,
    /// Line width, in px. Default 1.5.
    pub stroke_width: f64,
    /// An SVG `stroke-dasharray` (`"5 3"`), or `None` for a solid line.
    pub dash: Option<String>,
    /// Scatter marker radius, in px. Default 3.
    pub marker_radius: f64,
    /// Scatter markers drawn as open circles instead of filled discs. Default false.
    pub hollow: bool,
    /// Name in the legend; series without a name are left out of it.
    pub name: Option<String>,
}

impl Default for Style {
    fn default() -> Self {
        Self::new(PALETTE[0])
    }
}

impl Style {
    /// A solid style of colour `color`, 1.5 px wide, 3 px markers, no name.
    pub fn new(color: impl Into<String>) -> Self {
        Self { color: color.into(), stroke_width: 1.5, dash: None, marker_radius: 3.0, hollow: false, name: None }
    }

    /// [`Style::new`] with the `i`-th colour of [`PALETTE`] (cycling).
    pub fn palette(i: usize) -> Self {
        Self::new(PALETTE[i % PALETTE.len()])
    }

    /// The same style with lines `px` wide.
    pub fn width(mut self, px: f64) -> Self {
        self.stroke_width = px;
        self
    }

    /// The same style with dashed lines, `pattern` an SVG `stroke-dasharray` such as `"5 3"`.
    pub fn dashed(mut self, pattern: impl Into<String>) -> Self {
        self.dash = Some(pattern.into());
        self
    }

    /// The same style with markers of radius `px`.
    pub fn radius(mut self, px: f64) -> Self {
        self.marker_radius = px;
        self
    }

    /// The same style with open (`true`) or filled (`false`) markers.
    pub fn hollow(mut self, hollow: bool) -> Self {
        self.hollow = hollow;
        self
    }

    /// The same style, shown in the legend as `name`.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// The line width to draw: `stroke_width` when finite and not negative, else the default.
    pub(crate) fn line_px(&self) -> f64 {
        if self.stroke_width.is_finite() && self.stroke_width >= 0.0 { self.stroke_width } else { 1.5 }
    }

    /// The marker radius to draw: `marker_radius` when finite and not negative, else the default.
    pub(crate) fn marker_px(&self) -> f64 {
        if self.marker_radius.is_finite() && self.marker_radius >= 0.0 { self.marker_radius } else { 3.0 }
    }

    /// The legend name, when there is a non-empty one.
    pub(crate) fn legend_name(&self) -> Option<&str> {
        self.name.as_deref().filter(|n| !n.is_empty())
    }
}
