//! One session recording logged under its key `PARTICIPANT/SESSION` (two sessions of one
//! participant stay apart): on the map each trial's path coloured by speed (and by skill
//! segment with a skills file), labelled where it ended with its stage, mode and result;
//! lane invasions, off-track spells and what the coach said where it was said; the car with
//! its heading; a speed scale. Beside it the control time series per channel and role, the
//! alphas, the speed, the zpd bars and the event log, all on the `sim_time` timeline; and each
//! trial against the expert by distance ([`crate::by_distance`]).

use crate::SIM_TIME;
use crate::by_distance::DistanceCharts;
use crate::controls::{ControlSeries, car_arrow};
use crate::events;
use crate::spectra::SpectrumPlot;
use crate::style;
use anyhow::Result;
use rerun::RecordingStream;
use zcoach_core::analysis::spectrum::Spectrum;
use zcoach_core::corners::LapTrace;
use zcoach_core::protocol::SkillsFile;
use zcoach_recording::Recording;
use zcoach_recording::trials::TrialLog;
use zcoach_schemas::SimState;
use zcoach_schemas::codes::SimEventKind;
use zcoach_schemas::text::unpack;

/// One session's extra inputs: its steering spectra per trial, and the skills file.
pub struct SessionExtras<'a> {
    /// Seconds per tick.
    pub period: f64,
    pub spectra: Vec<(u32, Spectrum)>,
    pub skills: Option<&'a SkillsFile>,
    /// The map's extent, `[x_min, y_min, x_max, y_max]` (m): the speed scale goes under it.
    pub bounds: [f64; 4],
    /// Each trial's lap by distance against the expert's (`None`: no reference lap).
    pub laps: Option<SessionLaps<'a>>,
}

/// The trials' laps for the by-distance overlays: (trial, its first tick, its lap).
pub struct SessionLaps<'a> {
    pub charts: &'a DistanceCharts<'a>,
    pub trials: Vec<(u32, u64, LapTrace)>,
}

/// A recording's key: `PARTICIPANT/SESSION` from its metadata (`unknown` where missing).
pub fn session_key(recording: &Recording) -> String {
    let part = |k: &str| {
        recording
            .meta("session", k)
            .unwrap_or("unknown")
            .to_string()
    };
    format!("{}/{}", part("participant"), part("session"))
}

/// The top of the speed scale: the session's top speed rounded up to 5 m/s.
fn speed_top(recording: &Recording) -> f64 {
    let top = recording.states.iter().map(|s| s.speed).fold(0.0, f64::max);
    ((top / 5.0).ceil() * 5.0).max(5.0)
}

fn xy(s: &SimState) -> [f32; 2] {
    [s.x as f32, s.y as f32]
}

/// Where trial `trial`'s label goes: a column right of the map, a row per trial from the top
/// (track coordinates, y up).
fn label_row(bounds: [f64; 4], trial: u32) -> [f32; 2] {
    let [x0, y0, x1, y1] = bounds;
    let (w, h) = ((x1 - x0).max(50.0), (y1 - y0).max(50.0));
    [(x1 + 0.1 * w) as f32, (y1 - 0.1 * h * trial as f64) as f32]
}

/// A trial's result, short: `lap 104.2 s`, `17 %`, `practice`.
fn trial_result(trials: &TrialLog, trial: u32) -> String {
    match trials.trials.get(&trial) {
        Some(t) if t.lap_time.is_some() => format!("lap {:.1} s", t.lap_time.unwrap_or(0.0)),
        Some(t) if t.practice => "practice".to_string(),
        Some(t) => t
            .progress
            .map_or_else(String::new, |p| format!("{:.0} % of the lap", 100.0 * p)),
        None => String::new(),
    }
}

/// The session's map entities.
fn log_map(
    rec: &RecordingStream,
    recording: &Recording,
    trials: &TrialLog,
    extras: &SessionExtras,
    key: &str,
) -> Result<()> {
    let top = speed_top(recording);
    // A trial's states are contiguous; a reset starts a new run (no segment across it).
    for states in recording.states.chunk_by(|a, b| a.trial == b.trial) {
        let trial = states[0].trial;
        let base = format!("map/sessions/{key}/trial_{:02}", trial + 1);
        let pairs: Vec<&[SimState]> = states.windows(2).filter(|w| w[1].run == w[0].run).collect();
        let segments: Vec<[[f32; 2]; 2]> = pairs.iter().map(|w| [xy(&w[0]), xy(&w[1])]).collect();
        let colours: Vec<rerun::Color> = pairs
            .iter()
            .map(|w| style::speed_colour(w[1].speed / top))
            .collect();
        rec.log_static(
            format!("{base}/path"),
            &rerun::LineStrips2D::new(segments.clone())
                .with_colors(colours)
                .with_radii([style::ui_width(1.5)])
                .with_draw_order(30.0),
        )?;
        // Where the trial ended, a dot in its colour; its label in a column right of the
        // map, a row per trial (at the end point, the labels of laps that finished stacked
        // on one another at the line: issue 21, item 14).
        let last = states[states.len() - 1];
        rec.log_static(
            format!("{base}/end"),
            &rerun::Points2D::new([xy(&last)])
                .with_colors([style::palette(trial as usize)])
                .with_radii([style::ui_width(4.0)])
                .with_draw_order(50.0),
        )?;
        rec.log_static(
            format!("{base}/label"),
            &rerun::Points2D::new([label_row(extras.bounds, trial)])
                .with_labels([format!(
                    "{}: {}",
                    trials.short_label(trial),
                    trial_result(trials, trial)
                )])
                .with_colors([style::palette(trial as usize)])
                // The label alone, in the trial's colour (a dot would sit on its text).
                .with_radii([style::ui_width(0.1)])
                .with_show_labels(true)
                .with_draw_order(50.0),
        )?;
        if let Some(skills) = extras.skills {
            let colour_of = |s: f64| {
                skills
                    .segments
                    .iter()
                    .find(|g| s >= g.start_s && s < g.end_s)
                    .map(|g| {
                        let p = [g.p_steer, g.p_throttle, g.p_brake];
                        let k = (0..3).max_by(|a, b| p[*a].total_cmp(&p[*b])).unwrap_or(0);
                        style::channel_colour(k)
                    })
                    .unwrap_or(rerun::Color::from_rgb(128, 128, 128))
            };
            let colours: Vec<rerun::Color> = pairs.iter().map(|w| colour_of(w[1].s)).collect();
            rec.log_static(
                format!("{base}/skill_segments"),
                &rerun::LineStrips2D::new(segments)
                    .with_colors(colours)
                    .with_radii([style::ui_width(1.5)])
                    .with_draw_order(31.0),
            )?;
        }
        let invasions: Vec<[f32; 2]> = states
            .iter()
            .filter(|s| s.lane_invasion == 1)
            .map(xy)
            .collect();
        rec.log_static(
            format!("{base}/lane_invasions"),
            &rerun::Points2D::new(invasions)
                .with_colors([style::INVASION])
                .with_radii([style::ui_width(3.0)])
                .with_draw_order(40.0),
        )?;
        let off_track: Vec<[f32; 2]> = recording
            .sim_events
            .iter()
            .filter(|e| {
                e.trial == trial
                    && SimEventKind::from_code(e.kind) == Some(SimEventKind::OffTrackStart)
            })
            .filter_map(|e| recording.state_at(e.tick).map(xy))
            .collect();
        rec.log_static(
            format!("{base}/off_track"),
            &rerun::Points2D::new(off_track)
                .with_colors([style::OFF_TRACK])
                .with_radii([style::ui_width(4.0)])
                .with_draw_order(41.0),
        )?;
        let said: Vec<_> = recording
            .feedback
            .iter()
            .filter(|f| f.trial == trial)
            .collect();
        rec.log_static(
            format!("{base}/feedback"),
            &rerun::Points2D::new(said.iter().map(|f| [f.x as f32, f.y as f32]))
                .with_labels(said.iter().map(|f| unpack(&f.text)))
                .with_colors([style::FEEDBACK])
                .with_radii([style::ui_width(2.5)])
                // The words show on hover (and in the event log): many at once would hide
                // the paths.
                .with_show_labels(false)
                .with_draw_order(42.0),
        )?;
    }
    // The view fits its points, not their labels: an invisible point right of the label
    // column keeps the labels on screen.
    let [x0, _, x1, y1] = extras.bounds;
    rec.log_static(
        format!("map/sessions/{key}/label_room"),
        &rerun::Points2D::new([[(x1 + 0.3 * (x1 - x0).max(50.0)) as f32, y1 as f32]])
            .with_colors([rerun::Color::from_unmultiplied_rgba(0, 0, 0, 0)])
            .with_radii([style::ui_width(0.1)]),
    )?;
    log_speed_scale(rec, extras.bounds, key, top)
}

/// A colour bar under the track, from 0 to the top speed, labelled in m/s.
fn log_speed_scale(rec: &RecordingStream, bounds: [f64; 4], key: &str, top: f64) -> Result<()> {
    let [x0, y0, x1, y1] = bounds;
    let width = (x1 - x0).max(50.0) * 0.3;
    // Far enough below the lowest point that the bar and its labels (drawn in UI points) clear
    // a main straight along the bottom (at 6 % they lay on it: issue 21, item 14).
    let y = (y0 - 0.15 * (y1 - y0).max(50.0)) as f32;
    let n = 20;
    let at = |i: usize| (x0 + width * i as f64 / n as f64) as f32;
    let segments: Vec<[[f32; 2]; 2]> = (0..n).map(|i| [[at(i), y], [at(i + 1), y]]).collect();
    let colours: Vec<rerun::Color> = (0..n)
        .map(|i| style::speed_colour((i as f64 + 0.5) / n as f64))
        .collect();
    rec.log_static(
        format!("map/sessions/{key}/speed_scale"),
        &rerun::LineStrips2D::new(segments)
            .with_colors(colours)
            .with_radii([style::ui_width(4.0)]),
    )?;
    rec.log_static(
        format!("map/sessions/{key}/speed_scale/labels"),
        &rerun::Points2D::new([[at(0), y], [at(n / 2), y], [at(n), y]])
            .with_labels([
                "0 m/s".to_string(),
                format!("{:.0} m/s", top / 2.0),
                format!("{top:.0} m/s (speed)"),
            ])
            .with_radii([style::ui_width(0.1)])
            .with_show_labels(true),
    )?;
    Ok(())
}

/// The car (an arrow along its heading, 6 m long), the time series and the series' styles.
fn log_series(rec: &RecordingStream, recording: &Recording, period: f64, key: &str) -> Result<()> {
    let controls = ControlSeries::new("series", key);
    controls.log_styles(rec)?;
    rec.log_static(
        format!("series/speed/{key}"),
        &rerun::SeriesLines::new()
            .with_colors([style::CAR])
            .with_names(["speed (m/s)"]),
    )?;
    let at = |tick: u64| tick as f64 * period;
    for s in &recording.states {
        rec.set_duration_secs(SIM_TIME, at(s.tick));
        rec.log(
            format!("series/speed/{key}"),
            &rerun::Scalars::single(s.speed),
        )?;
        rec.log(
            format!("map/sessions/{key}/car"),
            &car_arrow(s.x, s.y, s.yaw),
        )?;
        // The arrow is a car's length, a few pixels on a whole circuit: a dot finds it.
        rec.log(
            format!("map/sessions/{key}/car_dot"),
            &rerun::Points2D::new([xy(s)])
                .with_colors([style::CAR])
                .with_radii([style::ui_width(5.0)])
                .with_draw_order(59.0),
        )?;
    }
    for s in &recording.students {
        rec.set_duration_secs(SIM_TIME, at(s.tick));
        controls.log_command(rec, "student", [s.steer, s.throttle, s.brake])?;
    }
    for a in &recording.agents {
        rec.set_duration_secs(SIM_TIME, at(a.tick));
        controls.log_command(rec, "agent", [a.steer, a.throttle, a.brake])?;
    }
    for a in &recording.applied {
        rec.set_duration_secs(SIM_TIME, at(a.tick));
        controls.log_command(rec, "applied", [a.steer, a.throttle, a.brake])?;
        controls.log_alphas(rec, [a.alpha_steer, a.alpha_throttle, a.alpha_brake])?;
    }
    Ok(())
}

/// Logs one session recording under its key.
pub fn log_session(
    rec: &RecordingStream,
    recording: &Recording,
    extras: &SessionExtras,
    plot: Option<SpectrumPlot>,
) -> Result<()> {
    let key = session_key(recording);
    let trials = TrialLog::of(
        &recording.commands,
        &recording.coach_events,
        &recording.sim_events,
    )
    .with_redone(&recording.redone);
    log_map(rec, recording, &trials, extras, &key)?;
    log_series(rec, recording, extras.period, &key)?;

    for line in events::lines(recording, &trials) {
        rec.set_duration_secs(SIM_TIME, line.tick as f64 * extras.period);
        rec.log(
            format!("events/{key}"),
            &rerun::TextLog::new(line.text).with_level(line.level.name()),
        )?;
    }
    if let Some(laps) = &extras.laps {
        for (trial, tick, lap) in &laps.trials {
            rec.set_duration_secs(SIM_TIME, *tick as f64 * extras.period);
            laps.charts
                .log_lap(rec, &key, lap, style::palette(*trial as usize))?;
        }
    }
    crate::zpd::log(
        rec,
        &format!("zpd/{key}"),
        trials.zpd.map(|z| z.scores),
        crate::zpd::When::Static,
    )?;
    if let Some(plot) = plot {
        for (row, (trial, s)) in extras.spectra.iter().enumerate() {
            let entity = format!("spectra/{key}/trial_{:02}", trial + 1);
            let (colour, label) = (style::palette(*trial as usize), trials.short_label(*trial));
            plot.log(rec, &entity, s, colour, &label)?;
            plot.frame().log_legend_entry(
                rec,
                &format!("{entity}/legend"),
                row + 1,
                colour,
                &label,
            )?;
        }
    }
    Ok(())
}
