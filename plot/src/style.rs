//! The one look of every figure: the palette, the colour ramp of a sweep, fonts, strokes,
//! markers and the sizes of the canvases.

use plotters::style::RGBColor;

/// The font family of every text.
pub(crate) const FONT: &str = "sans-serif";
/// Font sizes, px: a figure's title, a panel's caption, a legend entry.
pub(crate) const TITLE_PX: u32 = 20;
pub(crate) const CAPTION_PX: u32 = 15;
pub(crate) const LEGEND_PX: u32 = 13;
/// Stroke width of a data line and of a guide, px.
pub(crate) const LINE_PX: u32 = 2;
pub(crate) const GUIDE_PX: u32 = 1;
/// Radius of a circle marker and half-size of a cross, px.
pub(crate) const DOT_PX: u32 = 3;
pub(crate) const CROSS_PX: u32 = 5;
/// Opacity of a guide (a dashed reference line drawn in its line's colour).
pub(crate) const GUIDE_ALPHA: f64 = 0.4;
/// Opacity of a legend's background.
pub(crate) const LEGEND_ALPHA: f64 = 0.85;

/// Canvas of a single chart (line charts), px.
pub(crate) const CHART_SIZE: (u32, u32) = (900, 600);
/// Canvas of a root locus, px.
pub(crate) const LOCUS_SIZE: (u32, u32) = (900, 640);
/// Width of a panel figure, height of its title band and of each panel, width of a legend
/// beside the panels, px.
pub(crate) const PANEL_WIDTH: u32 = 900;
pub(crate) const TITLE_BAND: u32 = 40;
pub(crate) const PANEL_HEIGHT: u32 = 260;
pub(crate) const SIDE_LEGEND_WIDTH: u32 = 300;

/// The colours of series in order (the first ten are the usual categorical palette).
pub(crate) const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(0, 128, 128),
];

/// The colour of series `k`.
pub(crate) fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// A sweep's colour: blue at its first value (`t = 0`) to red at its last (`t = 1`).
pub(crate) fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(20.0, 220.0), lerp(80.0, 30.0), lerp(230.0, 40.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_runs_blue_to_red_and_clamps() {
        assert_eq!(ramp(0.0), RGBColor(20, 80, 230));
        assert_eq!(ramp(1.0), RGBColor(220, 30, 40));
        assert_eq!(ramp(-1.0), ramp(0.0));
        assert_eq!(ramp(2.0), ramp(1.0));
    }

    #[test]
    fn colours_cycle() {
        assert_eq!(colour(0), colour(PALETTE.len()));
    }
}
