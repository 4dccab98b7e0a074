//! Steering amplitude spectra as a plot in a 2-D view: x in Hz (0 to 2 Hz, where steering
//! lives), y the amplitude, with axes, tick labels and one colour per trial. A 2-D view has
//! no axes of its own and a time-series view plots against time only, so the axes are drawn
//! here. The amplitude is scaled so that the plot is half as tall as it is wide; the tick
//! labels give the true values. Under `spectra/`, mirrored to y up like the map.

use crate::plot::{Frame, nice_ceiling};
use crate::style;
use anyhow::Result;
use rerun::external::re_sdk_types::blueprint::archetypes::VisualBounds2D;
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

    /// The frame: ticks every 0.5 Hz and every fifth of the amplitude range, the legend's
    /// room on the right (a trial's name is up to about 26 characters).
    pub fn frame(&self) -> Frame {
        let w = TOP_HZ as f32;
        let h = (self.top * self.y_scale()) as f32;
        Frame {
            width: w,
            height: h,
            x_ticks: (0..=4)
                .map(|i| (w * i as f32 / 4.0, format!("{}", TOP_HZ * i as f64 / 4.0)))
                .collect(),
            y_ticks: (1..=5)
                .map(|i| {
                    let label = format!("{:.3}", self.top * i as f64 / 5.0);
                    (h * i as f32 / 5.0, label)
                })
                .collect(),
            x_title: "frequency (Hz)".into(),
            y_title: "steering amplitude".into(),
            legend_room: 1.15 * w,
        }
    }

    /// What the spectra's view shows: the plot, its labels and the legend (the view's own fit
    /// took the points and cut the legend off: issue 21, item 14). The y axis is always half
    /// the x axis, so the bounds do not depend on the spectra.
    pub fn bounds() -> VisualBounds2D {
        SpectrumPlot { top: 1.0 }.frame().bounds()
    }

    /// The axes, under `spectra/`.
    pub fn log_axes(&self, rec: &RecordingStream) -> Result<()> {
        self.frame().log(rec, "spectra")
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
        let s = Spectrum {
            frequency: vec![0.0, 0.5, 1.0, 3.0],
            amplitude: vec![9.0, 0.01, 0.03, 7.0],
        };
        assert_eq!(SpectrumPlot::for_spectra([&s]).top, 0.05);
    }
}
