//! The committed sample session logged to an .rrd and read back with rerun's own decoder:
//! every entity the crate documents is there, with one time-series row per recorded message,
//! and the blueprint store comes with it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use zcoach_core::analysis::spectrum::amplitude_spectrum;
use zcoach_core::geom::Vec2;
use zcoach_core::track::Track;
use zcoach_recording::Recording;
use zcoach_rerun::{Scenery, SessionExtras, log_session, send_blueprint};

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
        Scenery::new(
            &track,
            &line,
            Some(amplitude_spectrum(&[0.0, 1.0, 0.0, -1.0], 0.05)),
        )
        .log(&rec)
        .unwrap();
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
        let extras = SessionExtras {
            period: 0.05,
            spectra: vec![(0, amplitude_spectrum(&steer, 0.05))],
            skills: Some(&skills),
        };
        log_session(&rec, &recording, &extras).unwrap();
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
        "/track/edges",
        "/track/expert_line",
        "/track/expert_skills",
        "/spectra/expert",
        "/zpd/P-05",
        "/spectra/P-05/trial_00",
    ] {
        assert_eq!(n(e), 1, "{e}");
    }
    let mut trials: Vec<u32> = recording.states.iter().map(|s| s.trial).collect();
    trials.dedup();
    for t in trials {
        assert_eq!(n(&format!("/sessions/P-05/trial_{t:02}/path")), 1);
        assert_eq!(n(&format!("/sessions/P-05/trial_{t:02}/lane_invasions")), 1);
        assert_eq!(n(&format!("/sessions/P-05/trial_{t:02}/skill_segments")), 1);
    }
    for ch in ["steer", "throttle", "brake"] {
        assert_eq!(
            n(&format!("/controls/P-05/{ch}/student")),
            recording.students.len()
        );
        assert_eq!(
            n(&format!("/controls/P-05/{ch}/agent")),
            recording.agents.len()
        );
        assert_eq!(
            n(&format!("/controls/P-05/{ch}/applied")),
            recording.applied.len()
        );
        assert_eq!(
            n(&format!("/controls/P-05/alpha/{ch}")),
            recording.applied.len()
        );
    }
    assert_eq!(n("/controls/P-05/speed"), recording.states.len());
    let invasions = recording
        .states
        .iter()
        .filter(|s| s.lane_invasion == 1)
        .count();
    assert_eq!(n("/events/P-05"), recording.coach_events.len() + invasions);
    assert!(n("/viewport") >= 1, "blueprint viewport: {rows:?}");
}
