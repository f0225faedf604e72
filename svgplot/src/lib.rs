//! Small, dependency-free SVG plots, so that the trials can leave pictures a person opens in any
//! browser (no ParaView) and the HTML report can inline the same drawings.
//!
//! A [`Plot`] is built from series in data coordinates (lines, scatter, grouped bars with error
//! bars, horizontal and vertical reference lines, text annotations), each drawn with a [`Style`],
//! and rendered by [`Plot::to_svg`] into one complete SVG document: white background, axes with
//! 1-2-5 ticks ([`nice_ticks`]) and compact tick labels ([`format_tick`]), light grey grid lines
//! and a legend of the named series. Every text is XML-escaped ([`escape`]); non-finite data are
//! skipped, never written.
//!
//! ```
//! use svgplot::{Plot, Style};
//!
//! let svg = Plot::new(480, 320)
//!     .title("y = x²")
//!     .x_label("x")
//!     .line(&[(0.0, 0.0), (1.0, 1.0), (2.0, 4.0)], Style::palette(0).named("x²"))
//!     .hline(2.0, "two", Style::new("grey").dashed("4 3"))
//!     .to_svg();
//! assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
//! ```

mod axis;
mod escape;
mod plot;
mod style;

pub use axis::{Ticks, format_tick, nice_step, nice_ticks};
pub use escape::escape;
pub use plot::{Frame, Plot};
pub use style::{PALETTE, Style};
