//! Corrupt, truncated and foreign recordings against every command that reads one (issue 12,
//! items 1, 6, 7 and 11): each ends in a clear error (or, for `mcap info` and `mcap recover`,
//! a report) within a bounded time: no hang, no panic, no abort; and `mcap recover` never
//! harms its input and keeps every whole chunk.
//!
//! The bad files are made here from a fresh recording of the process set: truncations at many
//! offsets, every byte of a chunk header flipped in turn, a flipped data byte, random bytes,
//! and another tool's MCAP.

use mcap::records::Record;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use zcoach_recording::scan::{Scanned, Scanner};
use zcoach_system_tests::*;

/// A fresh recording of a short session, made once for the whole file.
fn fresh() -> &'static (PathBuf, Vec<u8>) {
    static FRESH: OnceLock<(PathBuf, Vec<u8>)> = OnceLock::new();
    FRESH.get_or_init(|| {
        let dir = scratch("corrupt-src");
        let study = short_study(&dir, 25.0, 15.0, "self-practice");
        let mut up = Up::start(
            &dir,
            &unique_session("corrupt-src"),
            "P-09",
            &["--study", study.to_str().unwrap()],
        )
        .unwrap();
        let status = up.wait(Duration::from_secs(300)).unwrap();
        assert!(status.success(), "{}", up.lines().join("\n"));
        let bytes = std::fs::read(up.recording()).unwrap();
        (dir, bytes)
    })
}

/// Offsets of the file's chunks of at least 2 kB (the logger also cuts small ones when it
/// is idle), so that an offset 200 bytes in lands in compressed data.
fn chunks(bytes: &[u8]) -> Vec<u64> {
    let mut v: Vec<u64> = Scanner::new(bytes)
        .unwrap()
        .filter_map(|r| r.ok()?.chunk)
        .collect();
    v.dedup();
    v.retain(|&at| {
        let at = at as usize;
        u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) >= 2048
    });
    v
}

fn sim_states(bytes: &[u8]) -> usize {
    sim_states_where(bytes, |_| true)
}

/// The `sim/state` messages inside the chunk that starts at byte `at`.
fn sim_states_in_chunk(bytes: &[u8], at: u64) -> usize {
    sim_states_where(bytes, |chunk| chunk == Some(at))
}

/// The `sim/state` messages whose chunk offset passes `keep`.
fn sim_states_where(bytes: &[u8], keep: impl Fn(Option<u64>) -> bool) -> usize {
    let mut channel = None;
    let mut n = 0;
    for s in Scanner::new(bytes).unwrap().flatten() {
        match s {
            Scanned {
                record: Record::Channel(c),
                ..
            } if c.topic == "sim/state" => channel = Some(c.id),
            Scanned {
                record: Record::Message { header, .. },
                chunk,
                ..
            } if Some(header.channel_id) == channel && keep(chunk) => n += 1,
            _ => {}
        }
    }
    n
}

/// Runs `zcoach ARGS`, killed (and the test failed) if it takes longer than a minute. Its
/// output is read as it comes (a full pipe would stall it).
fn bounded(args: &[&str]) -> Output {
    let mut child = Command::new(bin("zcoach"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("zcoach runs");
    let read = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = pipe.read_to_end(&mut buf);
            buf
        })
    };
    let stdout = read(Box::new(child.stdout.take().unwrap()));
    let stderr = read(Box::new(child.stderr.take().unwrap()));
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("zcoach {} hangs", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: stdout.join().unwrap(),
        stderr: stderr.join().unwrap(),
    }
}

/// Every reading command on `file`; outputs go to fresh names under `out`.
fn every_reader(file: &Path, out: &Path, tag: &str) -> Vec<(String, Output)> {
    let f = file.to_str().unwrap();
    let o = |name: &str| out.join(format!("{tag}-{name}")).display().to_string();
    let commands: Vec<Vec<String>> = vec![
        vec!["metrics".into(), f.into()],
        vec!["fft".into(), f.into()],
        vec!["mcap".into(), "info".into(), f.into()],
        vec!["mcap".into(), "cat".into(), f.into()],
        vec!["mcap".into(), "tables".into(), f.into()],
        vec![
            "mcap".into(),
            "recover".into(),
            f.into(),
            "-o".into(),
            o("recovered.mcap"),
        ],
        vec![
            "export".into(),
            "parquet".into(),
            f.into(),
            "--out".into(),
            o("parquet"),
        ],
        vec!["rerun".into(), f.into(), "--save".into(), o("view.rrd")],
    ];
    commands
        .into_iter()
        .map(|c| {
            let args: Vec<&str> = c.iter().map(String::as_str).collect();
            (c.join(" "), bounded(&args))
        })
        .collect()
}

/// No panic, no abort (a signal), and an error that says what and where when it fails.
fn assert_clean(cmd: &str, o: &Output, file: &Path) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code().is_some(),
        "{cmd}: killed by a signal ({:?}): {err}",
        o.status
    );
    assert_ne!(o.status.code(), Some(101), "{cmd} panicked: {err}");
    assert!(!err.contains("panicked"), "{cmd} panicked: {err}");
    assert!(
        !err.contains('━') && !err.contains("╺"),
        "{cmd}: parser backtrace: {err}"
    );
    if !o.status.success() {
        let name = file.file_name().unwrap().to_string_lossy();
        assert!(
            err.contains("error") && err.contains(&*name),
            "{cmd}: {err}"
        );
    }
}

fn must_fail(cmd: &str) -> bool {
    !cmd.starts_with("mcap info") && !cmd.starts_with("mcap recover")
}

#[test]
fn one_too_large_uncompressed_size_is_an_error_in_every_command_not_a_hang() {
    let (dir, good) = fresh();
    let at = chunks(good)[1] as usize;
    let mut bad = good.clone();
    let size_at = at + 9 + 16;
    let size = u64::from_le_bytes(bad[size_at..size_at + 8].try_into().unwrap());
    bad[size_at..size_at + 8].copy_from_slice(&(size + 1).to_le_bytes());
    let file = dir.join("size-plus-one.mcap");
    std::fs::write(&file, &bad).unwrap();
    for (cmd, o) in every_reader(&file, dir, "size") {
        assert_clean(&cmd, &o, &file);
        if must_fail(&cmd) {
            assert!(!o.status.success(), "{cmd} accepted a corrupt chunk");
        }
        if cmd.starts_with("mcap info") {
            // A finalised file with one bad chunk is called that, not "NOT finalised".
            let out = String::from_utf8_lossy(&o.stdout);
            assert!(
                out.contains("state:     finalised, 1 unreadable record"),
                "{out}"
            );
        }
    }
    // Nothing half-written is left by the commands that failed.
    assert!(!dir.join("size-parquet").join("sim_state").exists());
    assert!(!dir.join("size-view.rrd").exists());
}

#[test]
fn truncations_foreign_files_and_random_bytes_end_in_clear_errors() {
    let (dir, good) = fresh();
    let mut cases: Vec<(String, Vec<u8>)> = Vec::new();
    for k in 1..=6 {
        let cut = good.len() * k / 7;
        cases.push((format!("cut-{k}.mcap"), good[..cut].to_vec()));
    }
    // Issue 21, item 9: cut where a record ends (`mcap cat` printed what was there and
    // exited 0), and the magic alone.
    cases.push((
        "cut-at-a-chunk.mcap".into(),
        good[..chunks(good)[2] as usize].to_vec(),
    ));
    cases.push(("magic-only.mcap".into(), mcap::MAGIC.to_vec()));
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut random = |n: usize| -> Vec<u8> {
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect()
    };
    cases.push(("random.mcap".into(), random(50_000)));
    let mut magic_then_random = mcap::MAGIC.to_vec();
    magic_then_random.extend(random(50_000));
    cases.push(("magic-random.mcap".into(), magic_then_random));
    // A data byte flipped in the second chunk's compressed data.
    let at = chunks(good)[1] as usize;
    let mut flipped = good.clone();
    flipped[at + 200] ^= 0x10;
    cases.push(("data-flip.mcap".into(), flipped));
    // Another tool's recording: JSON messages, no sim/state.
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
    let s = w.add_schema("Pose", "jsonschema", b"{}").unwrap();
    let c = w
        .add_channel(s, "/pose", "json", &Default::default())
        .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: c,
        sequence: 0,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, b"{\"x\":1}").unwrap();
    w.finish().unwrap();
    cases.push(("foreign.mcap".into(), w.into_inner().into_inner()));
    for (name, bytes) in cases {
        let file = dir.join(&name);
        std::fs::write(&file, &bytes).unwrap();
        for (cmd, o) in every_reader(&file, dir, &name) {
            assert_clean(&cmd, &o, &file);
            if must_fail(&cmd) {
                assert!(!o.status.success(), "{cmd} accepted {name}");
            }
        }
    }
}

#[test]
fn every_byte_of_a_chunk_header_flipped_ends_in_an_error_or_a_clean_read() {
    let (dir, good) = fresh();
    let at = chunks(good)[2] as usize;
    // opcode, length, start and end time, sizes, CRC, "zstd", compressed size: 57 bytes.
    for i in 0..57 {
        let mut bad = good.clone();
        bad[at + i] ^= 0x01;
        let file = dir.join(format!("header-{i}.mcap"));
        std::fs::write(&file, &bad).unwrap();
        for args in [
            vec!["mcap", "cat", file.to_str().unwrap()],
            vec!["metrics", file.to_str().unwrap()],
        ] {
            let o = bounded(&args);
            assert_clean(&args.join(" "), &o, &file);
        }
        std::fs::remove_file(&file).unwrap();
    }
}

#[test]
fn recover_never_writes_over_its_input_and_keeps_every_whole_chunk() {
    let (dir, good) = fresh();
    let all = sim_states(good);
    let chunk_list = chunks(good);
    assert!(chunk_list.len() >= 4, "{} chunks", chunk_list.len());
    // A session cut short with chunk 2 bad: the default output of X.mcap.partial is X.mcap.
    let cut = &good[..good.len() * 4 / 5];
    let mut damaged = cut.to_vec();
    damaged[chunk_list[1] as usize + 200] ^= 0x10;
    for (name, bytes) in [
        ("small.mcap.partial", good[..1000].to_vec()),
        (
            "middle.mcap.partial",
            good[..100_000.min(good.len() / 2)].to_vec(),
        ),
        ("damaged.mcap.partial", damaged.clone()),
    ] {
        let input = dir.join(name);
        std::fs::write(&input, &bytes).unwrap();
        let o = bounded(&["mcap", "recover", input.to_str().unwrap()]);
        assert_clean("mcap recover", &o, &input);
        assert_eq!(
            std::fs::read(&input).unwrap(),
            bytes,
            "recover changed its input {name}"
        );
        let leftovers: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".recovering"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        let output = dir.join(name.trim_end_matches(".partial"));
        if name == "damaged.mcap.partial" {
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let out = String::from_utf8_lossy(&o.stdout);
            assert!(out.contains("chunk") && out.contains("skipped"), "{out}");
            let recovered = std::fs::read(&output).unwrap();
            let kept = sim_states(&recovered);
            let in_cut = sim_states(cut);
            // Exactly the damaged chunk's ticks lost, every other kept. (A chunk is cut by
            // size, so how many states it holds depends on the interleaving: count them.)
            let lost = sim_states_in_chunk(good, chunk_list[1]);
            assert!(lost > 0, "the damaged chunk holds no sim/state");
            assert_eq!(kept, in_cut - lost, "kept {kept} of {in_cut} ({all})");
            Recording::from_bytes(&recovered).expect("a finalised, readable recording");
        }
        if !o.status.success() {
            assert!(
                !output.exists(),
                "a failed recovery left {}",
                output.display()
            );
        }
    }
    // -o onto a file that exists is refused, and the file is untouched.
    let input = dir.join("damaged.mcap.partial");
    let taken = dir.join("taken.mcap");
    std::fs::write(&taken, b"mine").unwrap();
    let o = bounded(&[
        "mcap",
        "recover",
        input.to_str().unwrap(),
        "-o",
        taken.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&taken).unwrap(), b"mine");
    // -o whose recovery fails leaves nothing at all.
    let nothing = dir.join("nothing.mcap.partial");
    std::fs::write(&nothing, mcap::MAGIC).unwrap();
    let out = dir.join("never.mcap");
    let o = bounded(&[
        "mcap",
        "recover",
        nothing.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("never.mcap"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Issue 21, item 9: a chunk the file holds twice made `export parquet` fail with "File
/// exists" about its own temporary file; it names what comes twice, and leaves nothing.
#[test]
fn a_duplicated_chunk_is_named_by_export_parquet_and_nothing_is_left() {
    let (dir, good) = fresh();
    let all = chunks(good);
    let (at, next) = (all[1] as usize, all[2] as usize);
    let mut twice = good[..next].to_vec();
    twice.extend_from_slice(&good[at..next]);
    twice.extend_from_slice(&good[next..]);
    let file = dir.join("chunk-twice.mcap");
    std::fs::write(&file, &twice).unwrap();
    let out = dir.join("twice-parquet");
    let o = bounded(&[
        "export",
        "parquet",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean("export parquet", &o, &file);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("comes twice") && !err.contains("File exists"),
        "{err}"
    );
    assert!(!out.join("sim_state").exists(), "a partition was left");
}
