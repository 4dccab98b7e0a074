//! Steering amplitude spectra as a plot in a 2-D view: x in Hz (0 to 2 Hz, where steering
//! lives), y the amplitude, with axes, tick labels and one colour per trial. A 2-D view has
//! no axes of its own and a time-series view plots against time only, so the axes are drawn
//! here. The amplitude is scaled so that the plot is half as tall as it is wide; the tick
//! labels give the true values. Under `spectra/`, mirrored to y up like the map.

use crate::scenery::log_y_up;
use crate::style;
use anyhow::Result;
use rerun::{Color, RecordingStream};
use zcoach_core::analysis::spectrum::Spectrum;

/// The highest frequency shown (Hz).
pub const TOP_HZ: f64 = 2.0;

/// The plot's scale, fixed by the first spectra logged (the expert's and the first
/// session's) so that every spectrum of the view is drawn to the same scale; a later
/// session's higher peak reaches above the axis.
#[derive(Debug, Clone, Copy)]
pub struct SpectrumPlot {
    /// The amplitude at the top of the y axis.
    pub top: f64,
}

/// A "nice" number at or above `x`: 1, 2 or 5 times a power of ten.
fn nice_ceiling(x: f64) -> f64 {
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

fn shown(s: &Spectrum) -> impl Iterator<Item = (f64, f64)> + '_ {
    s.frequency
        .iter()
        .zip(&s.amplitude)
        .filter(|(f, _)| **f > 0.0 && **f <= TOP_HZ)
        .map(|(f, a)| (*f, *a))
}

impl SpectrumPlot {
    /// A plot whose y axis reaches above the highest amplitude of `spectra` (the DC term
    /// left out: it is the mean steering, not an oscillation).
    pub fn for_spectra<'a>(spectra: impl IntoIterator<Item = &'a Spectrum>) -> Self {
        let peak = spectra
            .into_iter()
            .flat_map(|s| shown(s).map(|(_, a)| a))
            .fold(0.0, f64::max);
        SpectrumPlot {
            top: nice_ceiling(peak * 1.1),
        }
    }

    /// Plot units per amplitude unit: the y axis is half as long as the x axis (the view
    /// is wider than tall).
    fn y_scale(&self) -> f64 {
        0.5 * TOP_HZ / self.top
    }

    /// The axes with ticks every 0.5 Hz and every fifth of the amplitude range.
    pub fn log_axes(&self, rec: &RecordingStream) -> Result<()> {
        log_y_up(rec, "spectra")?;
        let h = (self.top * self.y_scale()) as f32;
        let w = TOP_HZ as f32;
        let tick = 0.03 * w;
        let mut strips = vec![vec![[0.0, 0.0], [w, 0.0]], vec![[0.0, 0.0], [0.0, h]]];
        let (mut at, mut labels) = (Vec::new(), Vec::new());
        for i in 0..=4 {
            let x = w * i as f32 / 4.0;
            strips.push(vec![[x, 0.0], [x, -tick]]);
            at.push([x, -2.5 * tick]);
            labels.push(format!("{:.1} Hz", TOP_HZ * i as f64 / 4.0));
        }
        for i in 1..=5 {
            let y = h * i as f32 / 5.0;
            strips.push(vec![[0.0, y], [-tick, y]]);
            at.push([-4.0 * tick, y]);
            labels.push(format!("{:.3}", self.top * i as f64 / 5.0));
        }
        at.push([w * 0.5, -5.0 * tick]);
        labels.push("frequency".into());
        // Clear of the top tick's label (at 1.08 it was drawn over it: issue 21, item 14).
        at.push([-4.0 * tick, h * 1.2]);
        labels.push("steering amplitude".into());
        let grey = Color::from_rgb(170, 170, 170);
        rec.log_static(
            "spectra/axes",
            &rerun::LineStrips2D::new(strips)
                .with_colors([grey])
                .with_radii([style::ui_width(0.5)]),
        )?;
        rec.log_static(
            "spectra/axes/labels",
            &rerun::Points2D::new(at)
                .with_labels(labels)
                .with_colors([grey])
                .with_radii([style::ui_width(0.1)])
                .with_show_labels(true),
        )?;
        Ok(())
    }

    /// A legend right of the plot: a coloured, labelled point per curve, `row` from the top.
    pub fn log_legend_entry(
        &self,
        rec: &RecordingStream,
        entity: &str,
        row: usize,
        colour: Color,
        label: &str,
    ) -> Result<()> {
        let h = self.top * self.y_scale();
        let at = [
            (TOP_HZ * 1.06) as f32,
            (h * (1.0 - 0.1 * row as f64)) as f32,
        ];
        rec.log_static(
            entity,
            &rerun::Points2D::new([at])
                .with_colors([colour])
                .with_labels([label])
                .with_radii([style::ui_width(3.0)])
                .with_show_labels(true),
        )?;
        Ok(())
    }

    /// One spectrum as a curve (its label shows on hover; the legend names it).
    pub fn log(
        &self,
        rec: &RecordingStream,
        entity: &str,
        s: &Spectrum,
        colour: Color,
        label: &str,
    ) -> Result<()> {
        let k = self.y_scale();
        let strip: Vec<[f32; 2]> = shown(s).map(|(f, a)| [f as f32, (a * k) as f32]).collect();
        rec.log_static(
            entity,
            &rerun::LineStrips2D::new([strip])
                .with_colors([colour])
                .with_radii([style::ui_width(1.0)])
                .with_labels([label])
                .with_show_labels(false),
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_y_axis_tops_a_nice_number_above_the_peak_without_the_dc_term() {
        assert_eq!(nice_ceiling(0.0123), 0.02);
        assert_eq!(nice_ceiling(0.05), 0.05);
        assert_eq!(nice_ceiling(3.1), 5.0);
        let s = Spectrum {
            frequency: vec![0.0, 0.5, 1.0, 3.0],
            amplitude: vec![9.0, 0.01, 0.03, 7.0],
        };
        assert_eq!(SpectrumPlot::for_spectra([&s]).top, 0.05);
    }
}
