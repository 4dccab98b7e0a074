//! # zcoach-rerun
//!
//! Session recordings and their analyses logged to a rerun recording stream, laid out by a
//! blueprint, for `zcoach rerun`. Entities (one subtree per participant `P`, trials numbered
//! as the coach numbers them):
//!
//! | entity | archetype | what |
//! |---|---|---|
//! | `track/edges` | LineStrips2D (static) | the driving lane's two edges |
//! | `track/expert_line` | LineStrips2D (static) | the first expert demonstration |
//! | `track/expert_skills` | LineStrips2D (static) | the skills file's expert lap, one strip per segment coloured and labelled by its skill (with a skills file) |
//! | `sessions/P/trial_NN/path` | LineStrips2D (static) | the car's path, one segment per tick coloured by speed |
//! | `sessions/P/trial_NN/skill_segments` | LineStrips2D (static) | the path coloured by the skill segment it is in (with a skills file) |
//! | `sessions/P/trial_NN/lane_invasions` | Points2D (static) | where a wheel crossed the lane edge |
//! | `sessions/P/car` | Points2D | the car, on the `sim_time` timeline |
//! | `controls/P/{steer,throttle,brake}/{student,agent,applied}` | Scalars | the three commands of each channel |
//! | `controls/P/alpha/{steer,throttle,brake}` | Scalars | the blend's alpha per channel |
//! | `controls/P/speed` | Scalars | m/s |
//! | `events/P` | TextLog | trial starts and ends, lane invasions, skill choices |
//! | `zpd/P` | BarChart (static) | the coach's last zpd scores (steer, throttle, brake) |
//! | `spectra/P/trial_NN`, `spectra/expert` | LineStrips2D (static) | steering amplitude spectrum (x: Hz, y: amplitude) |
//!
//! Time series are on `sim_time` (the session clock, seconds).

use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial2DView, Tabs,
    TextLogView, TimeSeriesView, Vertical,
};
use zcoach_core::analysis::spectrum::Spectrum;
use zcoach_core::geom::Vec2;
use zcoach_core::protocol::SkillsFile;
use zcoach_core::track::Track;
use zcoach_recording::Recording;
use zcoach_schemas::codes::CoachEventKind;

/// The timeline of the time series.
pub const SIM_TIME: &str = "sim_time";

/// What does not change between sessions: the track and the expert.
pub struct Scenery {
    pub left_edge: Vec<[f32; 2]>,
    pub right_edge: Vec<[f32; 2]>,
    pub expert_line: Vec<[f32; 2]>,
    pub expert_spectrum: Option<Spectrum>,
}

fn xy(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

impl Scenery {
    /// The track's edges every 2 m, and the expert's line.
    pub fn new(track: &Track, expert_line: &[Vec2], expert_spectrum: Option<Spectrum>) -> Self {
        let steps = (track.length() / 2.0).ceil() as usize;
        let (mut left_edge, mut right_edge) = (Vec::new(), Vec::new());
        for i in 0..=steps {
            let (l, r) = track.edges_at(track.length() * i as f64 / steps as f64);
            left_edge.push(xy(l));
            right_edge.push(xy(r));
        }
        Scenery {
            left_edge,
            right_edge,
            expert_line: expert_line.iter().map(|p| xy(*p)).collect(),
            expert_spectrum,
        }
    }

    pub fn log(&self, rec: &RecordingStream) -> Result<()> {
        rec.log_static(
            "track/edges",
            &rerun::LineStrips2D::new([self.left_edge.clone(), self.right_edge.clone()])
                .with_colors([rerun::Color::from_rgb(200, 200, 200)])
                .with_radii([0.4]),
        )?;
        rec.log_static(
            "track/expert_line",
            &rerun::LineStrips2D::new([self.expert_line.clone()])
                .with_colors([rerun::Color::from_rgb(60, 200, 90)])
                .with_radii([0.3]),
        )?;
        if let Some(s) = &self.expert_spectrum {
            log_spectrum(
                rec,
                "spectra/expert",
                s,
                rerun::Color::from_rgb(60, 200, 90),
            )?;
        }
        Ok(())
    }
}

/// A colour per latent skill (cycled).
const LATENT_COLOURS: [(u8, u8, u8); 8] = [
    (230, 25, 75),
    (60, 180, 75),
    (255, 225, 25),
    (0, 130, 200),
    (245, 130, 48),
    (145, 30, 180),
    (70, 240, 240),
    (240, 50, 230),
];

/// The skills file's expert lap, each segment a strip coloured by its skill (segments of the
/// same skill share a colour) and labelled with the skill's name.
pub fn log_expert_skills(rec: &RecordingStream, skills: &SkillsFile) -> Result<()> {
    let mut names: Vec<&str> = Vec::new();
    let mut strips = Vec::new();
    let mut colours = Vec::new();
    let mut labels = Vec::new();
    for s in &skills.segments {
        let name = s.skill.as_deref().unwrap_or("segment");
        let k = match names.iter().position(|n| *n == name) {
            Some(k) => k,
            None => {
                names.push(name);
                names.len() - 1
            }
        };
        let (r, g, b) = LATENT_COLOURS[k % LATENT_COLOURS.len()];
        strips.push(
            s.expert
                .iter()
                .map(|p| [p[0] as f32, p[1] as f32])
                .collect::<Vec<_>>(),
        );
        colours.push(rerun::Color::from_rgb(r, g, b));
        labels.push(name.to_string());
    }
    rec.log_static(
        "track/expert_skills",
        &rerun::LineStrips2D::new(strips)
            .with_colors(colours)
            .with_labels(labels)
            .with_radii([0.8]),
    )?;
    Ok(())
}

/// One session's extra inputs: its steering spectra per trial, and the skills file.
pub struct SessionExtras<'a> {
    /// Seconds per tick.
    pub period: f64,
    pub spectra: Vec<(u32, Spectrum)>,
    pub skills: Option<&'a SkillsFile>,
}

/// Colour ramp from slow (blue) to fast (red).
fn speed_colour(speed: f64, top: f64) -> rerun::Color {
    let f = (speed / top.max(1.0)).clamp(0.0, 1.0);
    rerun::Color::from_rgb(
        (255.0 * f) as u8,
        (80.0 + 80.0 * (1.0 - f)) as u8,
        (255.0 * (1.0 - f)) as u8,
    )
}

/// Colours of the skills: steer, throttle, brake.
const SKILL_COLOURS: [(u8, u8, u8); 3] = [(80, 140, 255), (60, 200, 90), (240, 80, 60)];

fn log_spectrum(
    rec: &RecordingStream,
    entity: &str,
    s: &Spectrum,
    colour: rerun::Color,
) -> Result<()> {
    let strip: Vec<[f32; 2]> = s
        .frequency
        .iter()
        .zip(&s.amplitude)
        .filter(|(f, _)| **f <= 2.0)
        .map(|(f, a)| [*f as f32, *a as f32])
        .collect();
    rec.log_static(
        entity,
        &rerun::LineStrips2D::new([strip])
            .with_colors([colour])
            .with_radii([0.002]),
    )?;
    Ok(())
}

/// Logs one session recording under its participant's entities.
pub fn log_session(
    rec: &RecordingStream,
    recording: &Recording,
    extras: &SessionExtras,
) -> Result<()> {
    let participant = recording
        .meta("session", "participant")
        .unwrap_or("unknown")
        .to_string();
    let p = participant.as_str();
    let top = recording.states.iter().map(|s| s.speed).fold(0.0, f64::max);

    // Paths per trial: segments coloured by speed, lane invasions, skill segments.
    // A trial's states are contiguous.
    for states in recording.states.chunk_by(|a, b| a.trial == b.trial) {
        let trial = states[0].trial;
        let base = format!("sessions/{p}/trial_{trial:02}");
        let segments: Vec<[[f32; 2]; 2]> = states
            .windows(2)
            .filter(|w| w[1].run == w[0].run)
            .map(|w| {
                [
                    [w[0].x as f32, w[0].y as f32],
                    [w[1].x as f32, w[1].y as f32],
                ]
            })
            .collect();
        let colours: Vec<rerun::Color> = states
            .windows(2)
            .filter(|w| w[1].run == w[0].run)
            .map(|w| speed_colour(w[1].speed, top))
            .collect();
        rec.log_static(
            format!("{base}/path"),
            &rerun::LineStrips2D::new(segments.clone())
                .with_colors(colours)
                .with_radii([0.5]),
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
                        let (r, gr, b) = SKILL_COLOURS[k];
                        rerun::Color::from_rgb(r, gr, b)
                    })
                    .unwrap_or(rerun::Color::from_rgb(128, 128, 128))
            };
            let colours: Vec<rerun::Color> = states
                .windows(2)
                .filter(|w| w[1].run == w[0].run)
                .map(|w| colour_of(w[1].s))
                .collect();
            rec.log_static(
                format!("{base}/skill_segments"),
                &rerun::LineStrips2D::new(segments)
                    .with_colors(colours)
                    .with_radii([0.5]),
            )?;
        }
        let invasions: Vec<[f32; 2]> = states
            .iter()
            .filter(|s| s.lane_invasion == 1)
            .map(|s| [s.x as f32, s.y as f32])
            .collect();
        rec.log_static(
            format!("{base}/lane_invasions"),
            &rerun::Points2D::new(invasions)
                .with_colors([rerun::Color::from_rgb(255, 40, 40)])
                .with_radii([2.0]),
        )?;
    }

    // Time series on the session clock.
    let at = |tick: u64| tick as f64 * extras.period;
    for s in &recording.states {
        rec.set_duration_secs(SIM_TIME, at(s.tick));
        rec.log(
            format!("controls/{p}/speed"),
            &rerun::Scalars::single(s.speed),
        )?;
        rec.log(
            format!("sessions/{p}/car"),
            &rerun::Points2D::new([[s.x as f32, s.y as f32]]).with_radii([2.5]),
        )?;
        if s.lane_invasion == 1 {
            rec.log(
                format!("events/{p}"),
                &rerun::TextLog::new(format!(
                    "lane invasion (trial {}, s = {:.0} m)",
                    s.trial, s.s
                ))
                .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
    }
    let channel = |rec: &RecordingStream, who: &str, tick: u64, v: [f64; 3]| -> Result<()> {
        rec.set_duration_secs(SIM_TIME, at(tick));
        for (name, x) in ["steer", "throttle", "brake"].iter().zip(v) {
            rec.log(
                format!("controls/{p}/{name}/{who}"),
                &rerun::Scalars::single(x),
            )?;
        }
        Ok(())
    };
    for s in &recording.students {
        channel(rec, "student", s.tick, [s.steer, s.throttle, s.brake])?;
    }
    for a in &recording.agents {
        channel(rec, "agent", a.tick, [a.steer, a.throttle, a.brake])?;
    }
    for a in &recording.applied {
        channel(rec, "applied", a.tick, [a.steer, a.throttle, a.brake])?;
        for (name, x) in ["steer", "throttle", "brake"].iter().zip([
            a.alpha_steer,
            a.alpha_throttle,
            a.alpha_brake,
        ]) {
            rec.log(
                format!("controls/{p}/alpha/{name}"),
                &rerun::Scalars::single(x),
            )?;
        }
    }

    // The coach's events, and its last zpd scores.
    let mut zpd = None;
    for e in &recording.coach_events {
        rec.set_duration_secs(SIM_TIME, at(e.tick));
        let text = match CoachEventKind::from_code(e.kind) {
            Some(CoachEventKind::TrialStart) => {
                format!("trial {} starts (stage {})", e.trial, e.stage)
            }
            Some(CoachEventKind::TrialEnd) => format!(
                "trial {} ends: progress {:.0} %, lap time {:.2} s, {} lane invasions",
                e.trial,
                100.0 * e.progress,
                e.lap_time,
                e.lane_invasions
            ),
            Some(CoachEventKind::ZpdScores) => {
                zpd = Some([e.zpd_steer, e.zpd_throttle, e.zpd_brake]);
                format!(
                    "zpd scores: steer {:.3}, throttle {:.3}, brake {:.3}",
                    e.zpd_steer, e.zpd_throttle, e.zpd_brake
                )
            }
            Some(k) => k.name().to_string(),
            None => format!("coach event {}", e.kind),
        };
        rec.log(format!("events/{p}"), &rerun::TextLog::new(text))?;
    }
    if let Some(z) = zpd {
        rec.log_static(format!("zpd/{p}"), &rerun::BarChart::new(z.to_vec()))?;
    }
    for (trial, s) in &extras.spectra {
        log_spectrum(
            rec,
            &format!("spectra/{p}/trial_{trial:02}"),
            s,
            rerun::Color::from_rgb(80, 140, 255),
        )?;
    }
    Ok(())
}

/// The layout: the track with every path on the left; the controls on the right; zpd bars,
/// spectra and the event log in tabs below them.
pub fn blueprint() -> Blueprint {
    let series = |name: &str, contents: &str| -> ContainerLike {
        TimeSeriesView::new(name)
            .with_origin("/")
            .with_contents([contents])
            .into()
    };
    let right = Vertical::new([
        series("Steering", "+ /controls/**/steer/**"),
        series(
            "Throttle and brake",
            "+ /controls/**/throttle/**\n+ /controls/**/brake/**",
        ),
        series("Alpha", "+ /controls/**/alpha/**"),
        series("Speed", "+ /controls/**/speed"),
        Tabs::new([
            BarChartView::new("zpd scores").with_origin("/zpd").into(),
            Spatial2DView::new("Steering spectra")
                .with_origin("/spectra")
                .into(),
            TextLogView::new("Events").with_origin("/events").into(),
        ])
        .into(),
    ]);
    let track = Spatial2DView::new("Track")
        .with_origin("/")
        .with_contents(["+ /track/**", "+ /sessions/**"]);
    Blueprint::new(Horizontal::new([track.into(), right.into()]).with_column_shares([0.55, 0.45]))
        .with_auto_views(false)
}

/// Sends the blueprint, made active.
pub fn send_blueprint(rec: &RecordingStream) -> Result<()> {
    blueprint().send(
        rec,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}
