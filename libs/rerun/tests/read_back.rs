//! The committed sample session logged to an .rrd and read back with rerun's own decoder:
//! every entity the crate documents is there, with one time-series row per recorded message,
//! two sessions of one participant apart, and the blueprint store comes with it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use zcoach_core::analysis::spectrum::amplitude_spectrum;
use zcoach_core::corners::{CornerMap, FinderParams, LapTrace};
use zcoach_core::geom::Vec2;
use zcoach_core::track::Track;
use zcoach_recording::Recording;
use zcoach_recording::trials::TrialLog;
use zcoach_rerun::{
    DistanceCharts, Scenery, SessionExtras, SessionLaps, SpectrumPlot, log_session, send_blueprint,
};

/// Each trial's lap by distance: (trial, first tick, lap), as `zcoach rerun` logs them.
fn trial_laps(recording: &Recording, lap_length: f64) -> Vec<(u32, u64, LapTrace)> {
    zcoach_recording::laps::trial_laps(recording, 0.05, lap_length)
        .into_iter()
        .map(|l| (l.trial, l.first_tick, l.trace))
        .collect()
}

#[test]
fn the_sample_session_reads_back_with_every_entity() {
    let sample =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recordings/sample/P-05-sample.mcap");
    let recording = Recording::read(&sample).unwrap();
    let rrd = std::env::temp_dir().join(format!("zcoach-rerun-{}.rrd", std::process::id()));
    {
        let rec = rerun::RecordingStreamBuilder::new("zcoach")
            .save(&rrd)
            .unwrap();
        send_blueprint(&rec).unwrap();
        let track = Track::default_circuit();
        let line: Vec<Vec2> = recording
            .states
            .iter()
            .map(|s| Vec2::new(s.x, s.y))
            .collect();
        let scenery = Scenery::new(&track, &line);
        scenery.log(&rec).unwrap();
        let plot = SpectrumPlot::for_spectra([&amplitude_spectrum(&[0.0, 1.0, 0.0, -1.0], 0.05)]);
        plot.log_axes(&rec).unwrap();
        let steer: Vec<f64> = recording.applied.iter().map(|a| a.steer).collect();
        // Two segments over the first 200 m, steering then braking; the rest has none.
        let skills = zcoach_core::protocol::SkillsFile::parse(
            "skills",
            r#"{"format": "zcoach-skills/1", "segments": [
                {"start_s": 0, "end_s": 100, "p_steer": 0.8, "p_throttle": 0.1, "p_brake": 0.1, "expert": [[0, 0], [1, 0]]},
                {"start_s": 100, "end_s": 200, "p_steer": 0.1, "p_throttle": 0.1, "p_brake": 0.8, "expert": [[0, 0], [1, 0]]}
            ]}"#,
        )
        .unwrap();
        zcoach_rerun::log_expert_skills(&rec, &skills).unwrap();
        // Each trial by distance; the first trial stands in for the expert's lap.
        let laps = trial_laps(&recording, track.length());
        let corners = CornerMap::find(track.centre(), None, &FinderParams::default());
        let charts = DistanceCharts {
            corners: &corners,
            expert: &laps[0].2,
        };
        charts.log_static(&rec).unwrap();
        let extras = SessionExtras {
            period: 0.05,
            spectra: vec![(0, amplitude_spectrum(&steer, 0.05))],
            skills: Some(&skills),
            bounds: scenery.bounds(),
            laps: Some(SessionLaps {
                charts: &charts,
                trials: laps.clone(),
            }),
        };
        log_session(&rec, &recording, &extras, Some(plot)).unwrap();
        // The same participant's second session stays apart from the first.
        let mut second = Recording::read(&sample).unwrap();
        second
            .metadata
            .get_mut("session")
            .unwrap()
            .insert("session".into(), "again".into());
        log_session(&rec, &second, &extras, Some(plot)).unwrap();
        rec.flush_blocking().unwrap();
    }
    let file = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut rows: BTreeMap<String, usize> = BTreeMap::new();
    let mut stores = BTreeSet::new();
    for msg in rerun::external::re_log_encoding::Decoder::<rerun::log::LogMsg>::decode_lazy(file) {
        if let rerun::log::LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
            stores.insert(format!("{:?}", store.kind()));
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).unwrap();
            *rows.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows();
        }
    }
    std::fs::remove_file(&rrd).unwrap();
    assert!(
        stores.contains("Recording") && stores.contains("Blueprint"),
        "{stores:?}"
    );
    let n = |e: &str| rows.get(e).copied().unwrap_or(0);
    for e in [
        "/distance/frame",
        "/distance/ticks",
        "/distance/corners",
        "/distance/corners/names",
        "/distance/expert/speed",
        "/distance/expert/brake",
        "/map",
        "/map/track/edges",
        "/map/track/expert_line",
        "/map/track/expert_skills",
        "/spectra",
        "/spectra/axes",
        "/spectra/P-05/sample/trial_01",
    ] {
        assert_eq!(n(e), 1, "{e}");
    }
    let trials = TrialLog::of(
        &recording.commands,
        &recording.coach_events,
        &recording.sim_events,
    );
    for key in ["P-05/sample", "P-05/again"] {
        let mut ts: Vec<u32> = recording.states.iter().map(|s| s.trial + 1).collect();
        ts.dedup();
        for t in ts {
            for what in [
                "path",
                "label",
                "end",
                "lane_invasions",
                "off_track",
                "feedback",
                "skill_segments",
            ] {
                assert_eq!(
                    n(&format!("/map/sessions/{key}/trial_{t:02}/{what}")),
                    1,
                    "{key} {t} {what}"
                );
            }
        }
        // A time series holds one row per message, plus its static style (SeriesLines).
        for (c, ch) in ["steer", "throttle", "brake"].iter().enumerate() {
            let group = if c == 0 { "steer" } else { "pedals" };
            let base = format!("/series/{group}/{key}/{ch}");
            assert_eq!(n(&format!("{base}/student")), recording.students.len() + 1);
            assert_eq!(n(&format!("{base}/agent")), recording.agents.len() + 1);
            assert_eq!(n(&format!("{base}/applied")), recording.applied.len() + 1);
            assert_eq!(
                n(&format!("/series/alpha/{key}/{ch}")),
                recording.applied.len() + 1
            );
        }
        // The zpd bars (one row of three boxes) when the coach ranked the skills, the labels
        // either way (the scores, or why there are none).
        assert_eq!(
            n(&format!("/zpd/{key}/bars")),
            usize::from(trials.zpd.is_some())
        );
        assert_eq!(n(&format!("/zpd/{key}/labels")), 1);
        // A row per trial of each by-distance line, logged at the trial's first tick.
        let n_trials = trials.trials.len();
        for what in ["speed", "throttle", "brake", "steer", "delta", "delta_span"] {
            assert_eq!(
                n(&format!("/distance/sessions/{key}/lap/{what}")),
                n_trials,
                "{what}"
            );
        }
        assert_eq!(
            n(&format!("/series/speed/{key}")),
            recording.states.len() + 1
        );
        assert_eq!(
            n(&format!("/map/sessions/{key}/car")),
            recording.states.len()
        );
        assert_eq!(
            n(&format!("/map/sessions/{key}/car_dot")),
            recording.states.len()
        );
        assert_eq!(
            n(&format!("/events/{key}")),
            zcoach_rerun::events::lines(&recording, &trials).len()
        );
    }
    assert!(
        trials.zpd.is_some(),
        "the sample's coach computed zpd scores"
    );
    // Every coach utterance is in the event log.
    let lines = zcoach_rerun::events::lines(&recording, &trials);
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.text.starts_with("coach says"))
            .count(),
        recording.feedback.len()
    );
    assert!(!recording.feedback.is_empty());
    assert!(n("/viewport") >= 1, "blueprint viewport: {rows:?}");
}
