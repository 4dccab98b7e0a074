//! The corners live: at the end of each corner the driver's dashboard says what it cost
//! ("T4 +0.3 s", as lap-timing apps do) and the experimenter's Corners panel shows that
//! corner's numbers against the expert, the coach's sentence for it and the time lost per
//! corner so far in this run. Core's `CornerWatch` does the measuring, with the definitions
//! of `zcoach corners`.

use anyhow::Result;
use rerun::RecordingStream;
use zcoach_core::corners::{CornerComparison, CornerWatch, advice};
use zcoach_core::track::Track;
use zcoach_schemas::{AppliedCommand, SimState};

/// The experimenter's panel.
pub const ENTITY: &str = "live/corners";
/// What the panel says before the first corner's end.
pub const NOT_YET: &str =
    "corners: each one's numbers against the expert when the car reaches its end";

/// The corners of the run being driven.
pub struct LiveCorners {
    watch: CornerWatch,
    /// The (trial, run) being watched: a new one restarts the watch.
    run: Option<(u32, u32)>,
    /// The last command seen, for a tick whose command has not come (held, as the sim holds it).
    held: [f64; 3],
    /// The dashboard's line for the last corner finished.
    last: Option<String>,
}

impl LiveCorners {
    /// Names the corners on the live map and says on the panel when numbers will come.
    pub fn start(rec: &RecordingStream, track: &Track, watch: CornerWatch) -> Result<Self> {
        crate::by_distance::log_corners_on_map(rec, "live/map/corners", track, watch.corners())?;
        rec.log(ENTITY, &rerun::TextDocument::from_markdown(NOT_YET))?;
        Ok(Self {
            watch,
            run: None,
            held: [0.0; 3],
            last: None,
        })
    }

    /// The dashboard's line: the last corner and what it cost.
    pub fn dashboard_line(&self) -> Option<&str> {
        self.last.as_deref()
    }

    /// One tick (the caller has set the time): at a corner's end, the panel is written anew.
    pub fn frame(
        &mut self,
        rec: &RecordingStream,
        s: &SimState,
        applied: Option<&AppliedCommand>,
        period: f64,
    ) -> Result<()> {
        if self.run != Some((s.trial, s.run)) {
            self.run = Some((s.trial, s.run));
            self.watch.restart();
            self.last = None;
            let run = if s.run > 0 {
                format!(", run {}", s.run + 1)
            } else {
                String::new()
            };
            rec.log(
                ENTITY,
                &rerun::TextDocument::from_markdown(format!(
                    "trial {}{run}: no corner finished yet",
                    s.trial + 1
                )),
            )?;
        }
        if let Some(a) = applied {
            self.held = [a.steer, a.throttle, a.brake];
        }
        let lap_length = self.watch.corners().lap_length;
        let sample = zcoach_recording::laps::lap_sample(s, self.held, period, lap_length);
        let finished = self.watch.push(sample);
        if let Some(c) = finished.last() {
            self.last = Some(format!("{} {:+.1} s", c.corner.name(), c.time_lost()));
            rec.log(
                ENTITY,
                &rerun::TextDocument::from_markdown(panel(c, self.watch.done())),
            )?;
        }
        Ok(())
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_string(), |v| format!("{v:+.0}"))
}

/// The panel: the last corner in words and numbers, then every corner of the run so far.
pub fn panel(last: &CornerComparison, done: &[CornerComparison]) -> String {
    let kmh = 3.6;
    let (d, e) = (&last.driver, &last.expert);
    let mut out = format!(
        "## {}\n\nbraking point {} m · turn-in {:+.0} km/h · apex {:+.0} km/h · pick-up {} m · \
         exit {:+.0} km/h · line at the apex {:+.1} m (wide +)\n\n\
         | corner | lost (s) | brake (m) | apex (km/h) |\n|---|---:|---:|---:|\n",
        advice::sentence(last),
        opt(last.braking_vs_expert()),
        (d.entry_speed - e.entry_speed) * kmh,
        (d.min_speed - e.min_speed) * kmh,
        opt(last.pickup_vs_expert()),
        (d.exit_speed - e.exit_speed) * kmh,
        last.line_vs_expert()[1],
    );
    for c in done {
        out += &format!(
            "| {} | {:+.2} | {} | {:+.0} |\n",
            c.corner.name(),
            c.time_lost(),
            opt(c.braking_vs_expert()),
            (c.driver.min_speed - c.expert.min_speed) * kmh
        );
    }
    let total: f64 = done.iter().map(|c| c.time_lost()).sum();
    out += &format!("\nin the {} corners so far: {total:+.2} s\n", done.len());
    out
}
