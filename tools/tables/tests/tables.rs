//! The Arrow tables and Parquet datasets of the committed sample session, checked against
//! the typed reader (zcoach-recording), and bad files refused without leaving output.

use arrow::array::{AsArray, RecordBatch};
use arrow::datatypes::{Float64Type, UInt32Type, UInt64Type};
use std::path::{Path, PathBuf};
use zcoach_recording::Recording;
use zcoach_tables::parquet_export::{TICKS, export};
use zcoach_tables::session::rows_of_trial;
use zcoach_tables::{TableReader, Tables};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recordings/sample/P-05-sample.mcap")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zcoach-tables-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn f64s(b: &RecordBatch, c: &str) -> Vec<f64> {
    b.column_by_name(c)
        .unwrap()
        .as_primitive::<Float64Type>()
        .values()
        .to_vec()
}

fn u64s(b: &RecordBatch, c: &str) -> Vec<u64> {
    b.column_by_name(c)
        .unwrap()
        .as_primitive::<UInt64Type>()
        .values()
        .to_vec()
}

#[test]
fn tables_hold_every_message_with_the_typed_readers_values() {
    let rec = Recording::read(&sample()).unwrap();
    let t = Tables::read(&sample()).unwrap();
    let state = t.get("sim/state").unwrap();
    assert_eq!(state.num_rows(), rec.states.len());
    assert_eq!(
        u64s(state, "tick"),
        rec.states.iter().map(|s| s.tick).collect::<Vec<_>>()
    );
    assert_eq!(
        f64s(state, "x"),
        rec.states.iter().map(|s| s.x).collect::<Vec<_>>()
    );
    assert_eq!(t.get("sa/applied").unwrap().num_rows(), rec.applied.len());
    assert_eq!(
        t.get("coach/event").unwrap().num_rows(),
        rec.coach_events.len()
    );
    assert_eq!(t.participant(), Some("P-05"));
    // Coded fields get their labels from the schema comments.
    let applied = t.get("sa/applied").unwrap();
    let modes = applied
        .column_by_name("mode")
        .unwrap()
        .as_primitive::<arrow::datatypes::UInt8Type>();
    let names = applied
        .column_by_name("mode_name")
        .unwrap()
        .as_string::<i32>();
    for i in 0..applied.num_rows() {
        let expected = [
            "baseline",
            "strong-sa",
            "weak-sa",
            "skill-sa",
            "self-practice",
            "custom",
        ];
        assert_eq!(names.value(i), expected[modes.value(i) as usize]);
    }
    let command = t.get("coach/command").unwrap();
    assert_eq!(
        command
            .column_by_name("participant")
            .unwrap()
            .as_string::<i32>()
            .value(0),
        "P-05"
    );
    assert!(command.column_by_name("reserved").is_none());
    // Padding is left out whatever its type (sa/agent's is a uint32).
    for (topic, table) in &t.tables {
        assert!(
            table.column_by_name("reserved").is_none(),
            "{topic} has reserved"
        );
    }
    // Log time is the session time of the tick.
    let lt = u64s(state, "log_time_ns");
    assert!(lt.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn streaming_cuts_small_batches_within_trials_with_the_same_rows() {
    let whole = Tables::read(&sample()).unwrap();
    let mut rows = 0;
    let mut xs = Vec::new();
    for b in TableReader::open(&sample()).unwrap().with_batch_rows(100) {
        let b = b.unwrap();
        assert!(b.batch.num_rows() <= 100);
        if let Some(trial) = b.trial {
            let trials = b
                .batch
                .column_by_name("trial")
                .unwrap()
                .as_primitive::<UInt32Type>();
            assert!(
                trials.values().iter().all(|&t| t == trial),
                "{} spans trials",
                b.topic
            );
        }
        if b.topic == "sim/state" {
            rows += b.batch.num_rows();
            xs.extend(f64s(&b.batch, "x"));
        }
    }
    assert_eq!(rows, whole.get("sim/state").unwrap().num_rows());
    assert_eq!(xs, f64s(whole.get("sim/state").unwrap(), "x"));
}

#[test]
fn per_tick_topics_join_on_tick_and_trials_split_by_coach_events() {
    let rec = Recording::read(&sample()).unwrap();
    let t = Tables::read(&sample()).unwrap();
    let ticks = t.ticks().unwrap();
    assert_eq!(ticks.num_rows(), rec.states.len());
    let by_tick: std::collections::HashMap<u64, f64> =
        rec.applied.iter().map(|a| (a.tick, a.steer)).collect();
    let applied = ticks
        .column_by_name("applied_steer")
        .unwrap()
        .as_primitive::<Float64Type>();
    for (i, tick) in u64s(&ticks, "tick").into_iter().enumerate() {
        assert_eq!(Some(applied.value(i)), by_tick.get(&tick).copied());
    }
    assert!(ticks.column_by_name("student_throttle").is_some());
    assert!(ticks.column_by_name("agent_distance_to_expert").is_some());
    let spans = t.trials().unwrap();
    let mut trials: Vec<u32> = rec.states.iter().map(|s| s.trial).collect();
    trials.dedup();
    assert_eq!(spans.iter().map(|s| s.trial).collect::<Vec<_>>(), trials);
    for span in &spans {
        let rows = rows_of_trial(&ticks, span).unwrap();
        let expected = rec.states.iter().filter(|s| s.trial == span.trial).count();
        assert_eq!(rows.num_rows(), expected, "trial {}", span.trial);
    }
}

#[test]
fn parquet_datasets_are_partitioned_and_read_back() {
    let out = scratch("export");
    let done = export(&sample(), &out).unwrap();
    let rec = Recording::read(&sample()).unwrap();
    assert!(done.bytes_read > 0);
    let read = |dataset: &str| -> (usize, Vec<PathBuf>) {
        let mut files: Vec<PathBuf> = done
            .files
            .iter()
            .filter(|f| f.starts_with(out.join(dataset)))
            .cloned()
            .collect();
        files.sort();
        let rows = files
            .iter()
            .map(|f| {
                let r = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
                    std::fs::File::open(f).unwrap(),
                )
                .unwrap()
                .build()
                .unwrap();
                r.map(|b| {
                    let b = b.unwrap();
                    assert!(
                        b.column_by_name("trial").is_none()
                            || ["system_event", "coach_command"].contains(&dataset)
                    );
                    b.num_rows()
                })
                .sum::<usize>()
            })
            .sum();
        (rows, files)
    };
    let (rows, files) = read("sim_state");
    assert_eq!(rows, rec.states.len());
    let trials: std::collections::BTreeSet<u32> = rec.states.iter().map(|s| s.trial).collect();
    assert_eq!(files.len(), trials.len());
    assert!(
        files[0]
            .to_string_lossy()
            .contains("sim_state/participant=P-05/trial=")
    );
    assert!(
        files[0].ends_with("P-05-sample.parquet")
            || files[0].file_name().unwrap() == "P-05-sample.parquet"
    );
    assert_eq!(read(TICKS).0, rec.states.len());
    assert_eq!(read("coach_event").0, rec.coach_events.len());
    // The commands are one file with their trial column: the end-of-session command (numbered
    // as the trial that never came) makes no partition that looks like one more trial.
    let (rows, files) = read("coach_command");
    assert_eq!(rows, rec.commands.len());
    assert_eq!(files.len(), 1, "{files:?}");
    assert!(!files[0].to_string_lossy().contains("trial="), "{files:?}");
    let (_, files) = read("coach_event");
    let trials: std::collections::BTreeSet<u32> = rec.states.iter().map(|s| s.trial).collect();
    assert!(
        files.iter().all(|f| {
            let path = f.to_string_lossy();
            trials.iter().any(|t| path.contains(&format!("trial={t}/")))
        }),
        "{files:?}"
    );
    // Exporting again over the same files is refused, and leaves the first export intact.
    let again = export(&sample(), &out).unwrap_err();
    assert!(format!("{again:#}").contains("exists already"), "{again:#}");
    assert_eq!(read("sim_state").0, rec.states.len());
    let partial = walk(&out)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "partial"));
    assert_eq!(partial.count(), 0);
}

fn walk(d: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn a_truncated_or_corrupt_file_is_an_error_and_leaves_no_dataset() {
    let bytes = std::fs::read(sample()).unwrap();
    let dir = scratch("bad");
    let truncated = dir.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let mut corrupt_bytes = bytes.clone();
    // One flipped byte every 10 kB in the middle of the file: inside compressed chunks.
    for i in (bytes.len() / 5..bytes.len() * 4 / 5).step_by(10_000) {
        corrupt_bytes[i] ^= 0x5A;
    }
    let corrupt = dir.join("corrupt.mcap");
    std::fs::write(&corrupt, &corrupt_bytes).unwrap();
    for (file, what) in [(&truncated, "truncated"), (&corrupt, "corrupt")] {
        let out = dir.join(format!("out-{what}"));
        let e = export(file, &out).unwrap_err();
        let msg = format!("{e:#}");
        assert!(msg.contains(&file.display().to_string()), "{msg}");
        assert!(
            msg.contains("corrupt MCAP") || msg.contains("truncated MCAP"),
            "{msg}"
        );
        let left = if out.exists() { walk(&out) } else { Vec::new() };
        assert!(left.is_empty(), "{what}: {left:?} left behind");
        // Not even the empty partition folders it made.
        assert!(!out.exists(), "{what}: {} left behind", out.display());
    }
}

#[test]
fn a_file_without_sim_state_or_with_a_foreign_schema_is_refused() {
    use mcap::records::MessageHeader;
    let dir = scratch("foreign");
    let write = |name: &str, topic: &str, schema: &str, encoding: &str, text: &[u8]| {
        let path = dir.join(name);
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&path).unwrap(),
        ))
        .unwrap();
        let s = w.add_schema(schema, encoding, text).unwrap();
        let c = w.add_channel(s, topic, "cdr", &Default::default()).unwrap();
        let mut msg = vec![0, 1, 0, 0];
        msg.extend_from_slice(&7u64.to_le_bytes());
        w.write_to_known_channel(
            &MessageHeader {
                channel_id: c,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            },
            &msg,
        )
        .unwrap();
        w.finish().unwrap();
        path
    };
    let other = write(
        "other.mcap",
        "other/topic",
        "x/msg/T",
        "ros2msg",
        b"uint64 tick",
    );
    let e = Tables::read(&other).err().unwrap();
    assert!(format!("{e:#}").contains("no sim/state channel"), "{e:#}");
    let json = write(
        "json.mcap",
        "sim/state",
        "zcoach_msgs/msg/SimState",
        "jsonschema",
        b"{}",
    );
    let e = Tables::read(&json).err().unwrap();
    assert!(format!("{e:#}").contains("\"jsonschema\""), "{e:#}");
    assert!(format!("{e:#}").contains("json.mcap"), "{e:#}");
    let renamed = write(
        "renamed.mcap",
        "sim/state",
        "acme/msg/State",
        "ros2msg",
        b"uint64 tick",
    );
    let e = Tables::read(&renamed).err().unwrap();
    assert!(
        format!("{e:#}").contains("expected zcoach_msgs/msg/SimState"),
        "{e:#}"
    );
}
