//! # zcoach-rerun
//!
//! Session recordings and their analyses logged to a rerun recording stream, laid out by a
//! blueprint, for `zcoach rerun`. Each session is keyed `K = PARTICIPANT/SESSION`; trials
//! are numbered from 1 as people count them. Positions keep the track's own coordinates:
//! `map` and `spectra` carry a mirror transform, so that y points up as in OpenDRIVE.
//!
//! | entity | archetype | what |
//! |---|---|---|
//! | `map/track/edges` | LineStrips2D (static) | the driving lane's two edges |
//! | `map/track/expert_line` | LineStrips2D (static) | the first expert demonstration |
//! | `map/track/expert_skills` | LineStrips2D (static) | the skills file's expert lap, a strip per segment coloured and labelled by its skill |
//! | `map/sessions/K/trial_NN/path` | LineStrips2D (static) | the car's path, a segment per tick coloured by speed |
//! | `map/sessions/K/trial_NN/end` | Points2D (static) | where the trial ended, in its colour |
//! | `map/sessions/K/trial_NN/label` | Points2D (static) | the trial's stage, mode and result, in a column right of the map, a row per trial |
//! | `map/sessions/K/trial_NN/skill_segments` | LineStrips2D (static) | the path coloured by skill segment (with a skills file) |
//! | `map/sessions/K/trial_NN/{lane_invasions,off_track,feedback}` | Points2D (static) | where a wheel crossed the lane edge, where the car left the track, what the coach said (labels) |
//! | `map/sessions/K/speed_scale` | LineStrips2D + labelled Points2D (static) | the speed colours in m/s |
//! | `map/sessions/K/car`, `map/sessions/K/car_dot` | Arrows2D, Points2D | the car along its heading, and a dot that finds it on the whole circuit, on `sim_time` |
//! | `series/steer/K/steer/{student,agent,applied}` | Scalars | the steering commands |
//! | `series/pedals/K/{throttle,brake}/{student,agent,applied}` | Scalars | the pedal commands |
//! | `series/alpha/K/{steer,throttle,brake}` | Scalars | the blend's alpha per channel |
//! | `series/speed/K` | Scalars | m/s |
//! | `events/K` | TextLog | trials with mode, result and reason; zpd; the skill chosen; what the coach said; lane invasions, off track, resets, laps; process events; each with its level |
//! | `zpd/K/{bars,labels,zero}` | Boxes2D, Points2D, LineStrips2D (static) | the coach's last zpd scores, a bar per channel named on it (`zpd`), or why there are none |
//! | `spectra/axes`, `spectra/expert`, `spectra/K/trial_NN` | LineStrips2D (static) | steering amplitude spectra, 0-2 Hz, with axes |
//! | `map/corners` | Points2D (static) | the corners named at their apexes |
//! | `distance/{frame,ticks,corners}`, `distance/expert/{speed,throttle,brake,steer}` | LineStrips2D, Points2D (static) | the by-distance panels, the metres, the corners' stretches and names, the expert's lap |
//! | `distance/sessions/K/lap/{speed,throttle,brake,steer,delta,delta_span}` | LineStrips2D, Points2D | each trial's lap by distance and its running delta to the expert, at the trial's first tick |
//!
//! The live viewer process (`zcoach up --view`, `--experimenter-view`) logs [`live`], with a
//! layout per viewer ([`live::Layout`]):
//!
//! | entity | archetype | what |
//! |---|---|---|
//! | `live/map/track/edges` | LineStrips2D (static) | the lane's edges, from above |
//! | `live/map/track/expert_line`, `live/world/expert_line` | LineStrips2D / LineStrips3D, or Clear | the expert's line, set at every trial's start: drawn in assisted trials, cleared in the others |
//! | `live/map/car`, `live/map/car_dot` | Arrows2D, Points2D | the car from above |
//! | `live/map/path` | LineStrips2D, Clear | the trial's path so far |
//! | `live/world/road/{lane,verges}`, `live/world/ground` | Mesh3D (static) | the road surface at the track's elevation, the grass |
//! | `live/world/road/edges` | LineStrips3D (static) | the lane's edges in 3-D |
//! | `live/world/car` | Boxes3D (static), Transform3D | the car and its pose per tick |
//! | `live/world/car/eye` | Transform3D, Pinhole (static) | the camera behind the car that the driver's 3-D view tracks |
//! | `live/dashboard` | TextDocument | lap timer, speed, time to the expert, gear, lap fraction, last lap, trial |
//! | `live/coach` | TextLog | trial starts and what the coach said |
//! | `live/trial` | TextDocument | the trial being driven: stage, mode, skill, alphas, limit |
//! | `live/events` | TextLog | the event log with levels |
//! | `live/zpd/{bars,labels,zero}` | Boxes2D, Points2D, LineStrips2D | the coach's zpd scores when it sends them (before: a note saying when they come) |
//! | `live/series/{speed,delta,steer,pedals,alpha}/...` | Scalars | the time series |
//!
//! `zcoach study report --rrd` writes a recording of its own ([`study`]): `learning/{progress,
//! lap_time}/{axes,CONDITION/{points,line,legend}}` (Points2D, LineStrips2D, static: a plot per
//! measure with the stage on x), `agreement/{bars,labels,grid}` (Boxes2D,
//! Points2D, LineStrips2D, static: a bar per chooser, the share of participants whose truth it
//! matched, named under it), `table` (TextDocument).
//!
//! Time series are on `sim_time` (the session clock, seconds); every series has its name
//! and colour (`SeriesLines`).

pub mod blueprint;
pub mod by_distance;
pub mod controls;
pub mod events;
pub mod live;
pub mod plot;
pub mod review;
pub mod scenery;
pub mod session;
pub mod spectra;
pub mod study;
pub mod style;
pub mod zpd;

pub use blueprint::{VIEWS, blueprint, send_blueprint};
pub use by_distance::DistanceCharts;
pub use scenery::{Scenery, log_expert_skills};
pub use session::{SessionExtras, SessionLaps, log_session, session_key};
pub use spectra::SpectrumPlot;
pub use study::{STUDY_VIEWS, StudyReport, log_study_report};

/// The timeline of the time series.
pub const SIM_TIME: &str = "sim_time";
