//! SVG figures from plain data, in one style, for every figure cascade-fmu draws: the paper's
//! Figs. 5–8 (`simulate`, `demo`), the root loci and their zooms (Figs. 2 and 3) and the
//! trade-off charts of `stability`, the summary of a `sweep`, and the scaling chart of
//! `bench`.
//!
//! The figures take numbers and names only (no simulation or analysis types): whoever owns
//! the results turns them into [`Panel`]s, [`Series`], [`LocusStep`]s. Three kinds:
//! * [`panels_svg`]: panels stacked against one x axis (time, or a delivered load),
//! * [`lines_svg`]: one chart of lines with dots at the points, each axis linear or log, with
//!   dashed [`Guide`]s,
//! * [`root_locus_svg`]: eigenvalues in the complex plane along a sweep.
//!
//! One palette and one ramp for sweeps (`style`), one range rule (`axes`), one axis, series
//! and legend code (`chart`) serve all three.

#![forbid(unsafe_code)]

mod axes;
mod chart;
mod figures;
mod style;

use std::fmt;
use std::path::Path;

pub use axes::short_number;
pub use figures::{
    lines_svg, panels_svg, root_locus_svg, Guide, LineChart, LocusStep, PanelLegend, Panels,
    RootLocus, View,
};

/// A named series of `(x, y)` points.
pub type Series = (String, Vec<(f64, f64)>);

/// One panel of a panel figure: caption, y label and its series.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// How an axis maps values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    #[default]
    Linear,
    /// Logarithmic; values `<= 0` cannot be shown and are left out.
    Log,
}

/// Where a legend sits inside a chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    UpperLeft,
    UpperRight,
    MiddleRight,
}

/// A figure that could not be drawn or written: the file and the cause.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error(pub String);

impl Error {
    fn at(path: &Path, cause: String) -> Error {
        Error(format!("plot {}: {cause}", path.display()))
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

impl From<Error> for String {
    fn from(e: Error) -> String {
        e.0
    }
}
