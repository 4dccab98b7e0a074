//! A plot's frame on a 2-D canvas: two axes with ticks, tick labels and titles, and the
//! bounds a view must show so that none of the labels is cut off.
//!
//! Why: rerun 0.36's time-series view plots against the one timeline of the time panel and
//! titles no axis, and a 2-D view has no axes of its own; the spectra (x in Hz) and the study
//! report's learning curves (x the protocol's stage) are drawn on 2-D canvases with axes from
//! here. Plot units are y up (the plot's root carries a mirror transform, as the map does);
//! the view's fit takes points, not their labels, so the view gets [`Frame::bounds`].

use crate::scenery::log_y_up;
use crate::style;
use anyhow::Result;
use rerun::external::re_sdk_types::blueprint::archetypes::VisualBounds2D;
use rerun::external::re_sdk_types::datatypes::{Range1D, Range2D};
use rerun::{Color, RecordingStream};

/// A plot's frame: the axes run from (0, 0) to (`width`, `height`) in plot units.
#[derive(Debug, Clone)]
pub struct Frame {
    pub width: f32,
    pub height: f32,
    /// (position along x, label).
    pub x_ticks: Vec<(f32, String)>,
    /// (position along y, label).
    pub y_ticks: Vec<(f32, String)>,
    pub x_title: String,
    pub y_title: String,
    /// Room right of the plot (plot units) that the view shows too: a legend's.
    pub legend_room: f32,
}

/// The axes' grey (the reference grey).
const GREY: Color = style::REFERENCE;

impl Frame {
    /// The length of a tick mark: a thirtieth of the plot's width.
    fn tick(&self) -> f32 {
        0.03 * self.width
    }

    /// Logs the frame under `root` (mirrored to y up) at `root/axes`.
    pub fn log(&self, rec: &RecordingStream, root: &str) -> Result<()> {
        log_y_up(rec, root)?;
        let (w, h, tick) = (self.width, self.height, self.tick());
        let mut strips = vec![vec![[0.0, 0.0], [w, 0.0]], vec![[0.0, 0.0], [0.0, h]]];
        let (mut at, mut labels) = (Vec::new(), Vec::new());
        for (x, label) in &self.x_ticks {
            strips.push(vec![[*x, 0.0], [*x, -tick]]);
            at.push([*x, -2.5 * tick]);
            labels.push(label.clone());
        }
        for (y, label) in &self.y_ticks {
            strips.push(vec![[0.0, *y], [-tick, *y]]);
            at.push([-4.0 * tick, *y]);
            labels.push(label.clone());
        }
        // Titles clear of the tick labels (one over the top tick's label: issue 21, item 14); the
        // y title starts about at the axis (centred on it, it reached past the view's edge).
        at.push([w * 0.5, -5.5 * tick]);
        labels.push(self.x_title.clone());
        at.push([0.25 * w, h + 0.14 * h]);
        labels.push(self.y_title.clone());
        rec.log_static(
            format!("{root}/axes"),
            &rerun::LineStrips2D::new(strips)
                .with_colors([GREY])
                .with_radii([style::ui_width(0.5)]),
        )?;
        rec.log_static(
            format!("{root}/axes/labels"),
            &rerun::Points2D::new(at)
                .with_labels(labels)
                .with_colors([GREY])
                .with_radii([style::ui_width(0.1)])
                .with_show_labels(true),
        )?;
        Ok(())
    }

    /// Where the `row`-th legend entry goes (from the top): in the middle of the legend's
    /// room, since rerun centres a label on its point (at the plot's edge, long names reached
    /// back over the curves).
    pub fn legend_at(&self, row: usize) -> [f32; 2] {
        [
            self.width + 0.5 * self.legend_room,
            self.height * (1.0 - 0.2 * row as f32),
        ]
    }

    /// Logs a legend entry at `entity`: a coloured point with its label.
    pub fn log_legend_entry(
        &self,
        rec: &RecordingStream,
        entity: &str,
        row: usize,
        colour: Color,
        label: &str,
    ) -> Result<()> {
        rec.log_static(
            entity,
            &rerun::Points2D::new([self.legend_at(row)])
                .with_colors([colour])
                .with_labels([label])
                .with_radii([style::ui_width(3.0)])
                .with_show_labels(true),
        )?;
        Ok(())
    }

    /// What a view of the plot must show, in the view's (unmirrored) coordinates: the axes'
    /// labels and titles, and the legend's room.
    pub fn bounds(&self) -> VisualBounds2D {
        VisualBounds2D::new(self.range())
    }

    /// The rectangle of [`Frame::bounds`].
    pub fn range(&self) -> Range2D {
        let tick = f64::from(self.tick());
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        Range2D {
            x_range: Range1D([-9.0 * tick, w + f64::from(self.legend_room)]),
            // y up in the plot is y down on screen.
            y_range: Range1D([-(h * 1.3), 8.0 * tick]),
        }
    }
}

/// About `n` ticks from `lo` to `hi` at a "nice" step (1, 2 or 5 times a power of ten).
pub fn nice_step(lo: f64, hi: f64, n: usize) -> f64 {
    nice_ceiling((hi - lo).abs() / n.max(1) as f64)
}

/// A "nice" number at or above `x`: 1, 2 or 5 times a power of ten (1 for no number).
pub fn nice_ceiling(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|v| *v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_numbers_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_ceiling(0.0123), 0.02);
        assert_eq!(nice_ceiling(0.05), 0.05);
        assert_eq!(nice_ceiling(3.1), 5.0);
        assert_eq!(nice_ceiling(f64::NAN), 1.0);
        assert_eq!(nice_step(40.0, 100.0, 5), 20.0);
    }

    #[test]
    fn the_bounds_hold_the_titles_and_the_legend() {
        let f = Frame {
            width: 2.0,
            height: 1.0,
            x_ticks: vec![],
            y_ticks: vec![],
            x_title: "x".into(),
            y_title: "y".into(),
            legend_room: 1.5,
        };
        let b = f.range();
        let [x0, x1] = b.x_range.0;
        let [y0, y1] = b.y_range.0;
        // The y title (at 1.14 h, mirrored) and the x title (at -5.5 ticks) are inside.
        assert!(y0 < -1.14 && y1 > 5.5 * 0.06, "{y0} {y1}");
        assert!(x0 < -4.0 * 0.06 && x1 >= 3.5, "{x0} {x1}");
    }
}
