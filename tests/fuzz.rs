//! Bounded fuzzing of the two parsers that take files from outside (issue 12): the MCAP
//! reading path (the checked scanner, the typed recording reader, the streaming Arrow
//! reader, and the salvage `zcoach mcap recover` is built on) and the OpenDRIVE loader (the
//! XML parser and the whole track build).
//!
//! Mutation fuzzing from seeded generators, so a run is reproducible: each input is a seed
//! file with a few mutations (bit flips, bytes set, lengths and sizes overwritten with the
//! values that break readers, ranges cut, repeated or moved; for XML also numbers replaced
//! by extreme ones). Every input must end in `Ok` or `Err`: a panic fails the test, an abort
//! kills it, and an input that takes longer than [`PER_INPUT`] fails it too (a watchdog
//! thread); the failing input is written to the target directory for reproduction.
//!
//! 100,000 MCAP inputs, 100,000 XML parses and 100,000 whole track builds by default;
//! `ZCOACH_FUZZ_SCALE=10` runs ten times as many.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Cursor;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zcoach_core::track::Track;
use zcoach_system_tests::bin_dir;

/// The longest any one input may take (the slowest legitimate one takes milliseconds).
const PER_INPUT: Duration = Duration::from_secs(10);

fn scale() -> usize {
    std::env::var("ZCOACH_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// Runs `inputs` generated inputs through `target` under a watchdog.
fn fuzz(
    name: &str,
    inputs: usize,
    seed: u64,
    generate: impl Fn(&mut ChaCha8Rng) -> Vec<u8>,
    target: impl Fn(&[u8]),
) {
    let started = Arc::new(AtomicU64::new(0));
    let current: Arc<Mutex<Vec<u8>>> = Arc::default();
    let done = Arc::new(AtomicU64::new(0));
    let origin = Instant::now();
    let watchdog = {
        let (started, current, done) = (started.clone(), current.clone(), done.clone());
        let name = name.to_string();
        std::thread::spawn(move || {
            while done.load(Ordering::Relaxed) == 0 {
                std::thread::sleep(Duration::from_millis(100));
                let since = started.load(Ordering::Relaxed);
                let now = origin.elapsed().as_millis() as u64;
                if since > 0 && now.saturating_sub(since) > PER_INPUT.as_millis() as u64 {
                    let path = bin_dir().join(format!("fuzz-{name}-hang.bin"));
                    let _ = std::fs::write(&path, &*current.lock().unwrap());
                    eprintln!(
                        "{name}: an input runs longer than {PER_INPUT:?}: {}",
                        path.display()
                    );
                    std::process::abort();
                }
            }
        })
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..inputs {
        let input = generate(&mut rng);
        *current.lock().unwrap() = input.clone();
        started.store(origin.elapsed().as_millis() as u64 + 1, Ordering::Relaxed);
        let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| target(&input)));
        started.store(0, Ordering::Relaxed);
        if outcome.is_err() {
            let path = bin_dir().join(format!("fuzz-{name}-panic.bin"));
            std::fs::write(&path, &input).unwrap();
            panic!("{name}: input {i} panics; written to {}", path.display());
        }
    }
    done.store(1, Ordering::Relaxed);
    watchdog.join().unwrap();
    eprintln!(
        "{name}: {inputs} inputs in {:.1} s",
        origin.elapsed().as_secs_f64()
    );
}

/// Overwrites 8 bytes at `at` with one of the lengths that break readers.
fn evil_u64(rng: &mut ChaCha8Rng, len: usize) -> u64 {
    let evil = [
        0,
        1,
        7,
        8,
        9,
        len as u64,
        len as u64 + 1,
        (len as u64).wrapping_sub(1),
        1 << 31,
        1 << 32,
        1 << 62,
        u64::MAX,
        u64::MAX - 8,
    ];
    let v = evil[rng.random_range(0..evil.len())];
    if rng.random_bool(0.3) {
        v.wrapping_add(rng.random_range(0..3))
    } else {
        v
    }
}

/// A few byte-level mutations of `seed`.
fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        if b.is_empty() {
            break;
        }
        let at = rng.random_range(0..b.len());
        match rng.random_range(0..7) {
            0 => b[at] ^= 1 << rng.random_range(0..8),
            1 => b[at] = rng.random(),
            2 if at + 8 <= b.len() => {
                let v = evil_u64(rng, b.len());
                b[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
            3 if at + 4 <= b.len() => {
                let v = evil_u64(rng, b.len()) as u32;
                b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            }
            4 => b.truncate(at),
            5 => {
                let end = (at + rng.random_range(1..64)).min(b.len());
                let piece = b[at..end].to_vec();
                let to = rng.random_range(0..=b.len());
                b.splice(to..to, piece);
            }
            _ => {
                let end = (at + rng.random_range(1..64)).min(b.len());
                b.drain(at..end);
            }
        }
    }
    b
}

/// A small Z-COACH recording: the sample's schemas, channels, metadata and attachment and its
/// first 400 messages, in chunks of about 1 kB (so that a mutation often lands in a chunk
/// header).
fn small_recording() -> Vec<u8> {
    let sample = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../recordings/sample/P-05-sample.mcap"
    );
    let bytes = std::fs::read(sample).unwrap();
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(1024))
        .profile("ros2")
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let mut messages = 0;
    for item in zcoach_recording::scan::Scanner::new(&bytes).unwrap() {
        let record = item.unwrap().record;
        if let mcap::records::Record::Message { .. } = record {
            messages += 1;
            if messages > 400 {
                continue;
            }
        }
        zcoach_recording::copy::copy_record(&mut w, record).unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

#[test]
fn the_mcap_reading_path_survives_100000_mutated_recordings() {
    let seed = small_recording();
    assert!(seed.len() > 5_000, "{} bytes", seed.len());
    let chunks = zcoach_recording::scan::Scanner::new(&seed)
        .unwrap()
        .filter_map(|r| r.ok()?.chunk)
        .collect::<std::collections::BTreeSet<_>>();
    assert!(chunks.len() >= 4, "{} chunks", chunks.len());
    let ok = AtomicU64::new(0);
    let tables = AtomicU64::new(0);
    fuzz(
        "mcap",
        100_000 * scale(),
        12,
        |rng| mutate(rng, &seed),
        |input| {
            if zcoach_recording::Recording::from_bytes(input).is_ok() {
                ok.fetch_add(1, Ordering::Relaxed);
            }
            let _ = zcoach_recording::scan::salvage(input, |_| {});
            let reader = zcoach_tables::TableReader::new(input, input.len() as u64, "fuzz");
            for batch in reader {
                match batch {
                    Ok(_) => {
                        tables.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(_) => break,
                }
            }
        },
    );
    // The mutations are gentle enough that some inputs stay readable: the reader is
    // exercised past the first record, not only refused at the door.
    assert!(
        ok.load(Ordering::Relaxed) > 100,
        "{} readable",
        ok.load(Ordering::Relaxed)
    );
}

/// A small valid circuit: a circle of two roads (so links, chaining and joins run too).
fn small_track() -> String {
    let length = 40.0;
    let k = std::f64::consts::TAU / (2.0 * length);
    let half = std::f64::consts::PI;
    let r = 1.0 / k;
    format!(
        r#"<?xml version="1.0"?>
<OpenDRIVE>
  <header name="Fuzz"/>
  <road id="a" length="{length}" junction="-1">
    <link><predecessor elementType="road" elementId="b" contactPoint="end"/><successor elementType="road" elementId="b" contactPoint="start"/></link>
    <planView><geometry s="0" x="0" y="0" hdg="0" length="{length}"><arc curvature="{k}"/></geometry></planView>
    <elevationProfile><elevation s="0" a="0" b="0.01" c="0" d="0"/></elevationProfile>
    <lanes><laneOffset s="0" a="0" b="0" c="0" d="0"/><laneSection s="0"><center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane><lane id="-2" type="shoulder"><width sOffset="0" a="1" b="0" c="0" d="0"/></lane></right></laneSection></lanes>
  </road>
  <road id="b" length="{length}" junction="-1">
    <link><predecessor elementType="road" elementId="a" contactPoint="end"/><successor elementType="road" elementId="a" contactPoint="start"/></link>
    <planView><geometry s="0" x="0" y="{y}" hdg="{half}" length="{length}"><spiral curvStart="{k}" curvEnd="{k}"/></geometry></planView>
    <lanes><laneSection s="0"><center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes>
  </road>
</OpenDRIVE>
"#,
        y = 2.0 * r
    )
}

/// XML-aware mutations: numbers replaced by extreme values, attributes and elements cut or
/// repeated, plus the byte-level ones.
fn mutate_xml(rng: &mut ChaCha8Rng, seed: &str) -> Vec<u8> {
    let mut text = seed.to_string();
    for _ in 0..rng.random_range(1..=3) {
        let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
        match rng.random_range(0..4) {
            0 | 1 if quotes.len() >= 2 => {
                let q = rng.random_range(0..quotes.len() / 2) * 2;
                let (a, b) = (quotes[q] + 1, quotes[q + 1]);
                let evil = [
                    "0", "-1", "1e12", "-1e12", "1e308", "NaN", "inf", "1e-300", "0.3", "", "a",
                    "-0", "99", "end", "start", "3",
                ];
                text.replace_range(a..b, evil[rng.random_range(0..evil.len())]);
            }
            2 => {
                let tags: Vec<usize> = text.match_indices('<').map(|(i, _)| i).collect();
                let t = tags[rng.random_range(0..tags.len())];
                let end = text[t..].find('>').map_or(text.len(), |e| t + e + 1);
                if rng.random_bool(0.5) {
                    text.replace_range(t..end, "");
                } else {
                    let piece = text[t..end].to_string();
                    text.insert_str(end, &piece);
                }
            }
            _ => return mutate(rng, text.as_bytes()),
        }
    }
    text.into_bytes()
}

#[test]
fn the_opendrive_loader_survives_mutated_tracks() {
    let small = small_track();
    Track::from_xodr("fuzz.xodr", &small).expect("the seed track is valid");
    let builds = AtomicU64::new(0);
    fuzz(
        "xodr-build",
        100_000 * scale(),
        7,
        |rng| mutate_xml(rng, &small),
        |input| {
            if let Ok(text) = std::str::from_utf8(input)
                && Track::from_xodr("fuzz.xodr", text).is_ok()
            {
                builds.fetch_add(1, Ordering::Relaxed);
            }
        },
    );
    assert!(builds.load(Ordering::Relaxed) > 100, "{builds:?} built");
    let zpark = zcoach_core::track::DEFAULT_TRACK_XODR;
    fuzz(
        "xodr-parse",
        100_000 * scale(),
        8,
        |rng| mutate_xml(rng, zpark),
        |input| {
            if let Ok(text) = std::str::from_utf8(input) {
                let _ = zcoach_core::track::opendrive::parse::parse("fuzz.xodr", text);
            }
        },
    );
}
