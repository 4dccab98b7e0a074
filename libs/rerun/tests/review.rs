//! The blinded review view of the sample session, read back with rerun's own decoder: only
//! what a coach sees on a screen (the car, its path, its speed, the driver's commands, the
//! trial numbers), stages 1-3 only, and nothing that names the participant, the condition or
//! a chooser.

use std::collections::BTreeSet;
use std::path::Path;
use zcoach_core::track::Track;
use zcoach_recording::Recording;
use zcoach_rerun::Scenery;

#[test]
fn the_review_view_shows_stages_1_to_3_and_names_nobody() {
    let sample =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recordings/sample/P-05-sample.mcap");
    let recording = Recording::read(&sample).unwrap();
    let rrd = std::env::temp_dir().join(format!("zcoach-review-{}.rrd", std::process::id()));
    {
        let rec = rerun::RecordingStreamBuilder::new("zcoach")
            .recording_id("R07")
            .save(&rrd)
            .unwrap();
        let scenery = Scenery::new(&Track::default_circuit(), &[]);
        zcoach_rerun::review::log_review(&rec, &recording, &scenery, 0.05, "R07").unwrap();
        rec.flush_blocking().unwrap();
    }
    let file = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut entities = BTreeSet::new();
    let mut everything = String::new();
    let mut speeds = 0;
    let mut trials = 0;
    for msg in rerun::external::re_log_encoding::Decoder::<rerun::log::LogMsg>::decode_lazy(file) {
        if let rerun::log::LogMsg::ArrowMsg(_, arrow) = msg.unwrap() {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).unwrap();
            let path = chunk.entity_path().to_string();
            if path == "/driver/speed" {
                speeds += chunk.num_rows();
            }
            if path == "/trial" {
                trials += chunk.num_rows();
            }
            // Every value of the message (arrow's Debug prints a short array whole: the texts).
            for column in arrow.batch.columns() {
                everything += &format!("{column:?}");
            }
            entities.insert(path);
        }
    }
    std::fs::remove_file(&rrd).unwrap();
    let shown: BTreeSet<String> = [
        "/about",
        "/trial",
        "/map",
        "/map/track/edges",
        "/map/car",
        "/map/path",
        "/driver/speed",
        "/driver/steer",
        "/driver/throttle",
        "/driver/brake",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    assert_eq!(entities, shown);
    // Stages 1-3 only: a speed per state of those stages (the static style row besides).
    let reviewed = recording.states.iter().filter(|s| s.stage <= 3).count();
    assert_eq!(speeds, reviewed + 1);
    assert!(reviewed < recording.states.len(), "stages 4 and 5 left out");
    assert!(trials >= 3, "a title per trial: {trials}");
    assert!(
        everything.contains("R07 · trial 1"),
        "the trials are numbered"
    );
    for secret in [
        "P-05", "strong", "weak", "skill-sa", "alpha", "sample", "coach", "practice",
    ] {
        assert!(
            !everything.to_lowercase().contains(&secret.to_lowercase()),
            "{secret:?} is in the blinded view"
        );
    }
}
