//! `zcoach mcap recover`: copies every record that can still be read (schemas, channels,
//! messages of every whole chunk, metadata, attachments) into a new, finalised file. Bad chunks
//! are skipped and named; after a broken record the copy picks up at the next whole chunk.
//!
//! The input is only ever read. The output is written under a temporary name of its own
//! (created new, never over anything) and linked to its final name, which must not exist,
//! only when complete; on any failure the temporary file is removed and nothing else is
//! touched.

use anyhow::{Context, Result, bail};
use mcap::records::Record;
use mcap::{Compression, WriteOptions};
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use zcoach_recording::copy::copy_record;
use zcoach_recording::scan::{ScanError, salvage};
use zcoach_runtime::publish::publish;

fn default_output(file: &Path) -> PathBuf {
    let name = file.to_string_lossy();
    match name.strip_suffix(".partial") {
        Some(stem) if !Path::new(stem).exists() => PathBuf::from(stem),
        _ => {
            let stem = file
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("recording");
            let stem = stem.trim_end_matches(".mcap");
            file.with_file_name(format!("{stem}.recovered.mcap"))
        }
    }
}

/// What the copy kept and what it could not.
#[derive(Default)]
struct Report {
    per_topic: BTreeMap<String, u64>,
    /// Messages whose channel record was in an unreadable part, by channel id.
    orphans: BTreeMap<u16, u64>,
    errors: Vec<ScanError>,
}

pub fn run(file: &Path, output: Option<PathBuf>) -> Result<()> {
    let bytes = super::read(file)?;
    let output = output.unwrap_or_else(|| default_output(file));
    if output.exists() {
        bail!(
            "{} exists already: choose another --output",
            output.display()
        );
    }
    let mut temp = output.as_os_str().to_owned();
    temp.push(format!(".recovering-{}", std::process::id()));
    let temp = PathBuf::from(temp);
    let out = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .with_context(|| format!("cannot create {}", temp.display()))?;
    let copied = copy_readable(&bytes, out).with_context(|| file.display().to_string());
    let published = copied.and_then(|report| {
        // Fails if the name was taken meanwhile: nothing is overwritten.
        publish(&temp, &output).with_context(|| format!("cannot create {}", output.display()))?;
        Ok(report)
    });
    if published.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    let report = published?;
    print_report(&report, &output);
    Ok(())
}

fn copy_readable(bytes: &[u8], out: std::fs::File) -> Result<Report> {
    // First every schema and channel definition that can be read anywhere (a finalised file
    // repeats them in its summary), so that messages after a lost chunk keep their channel.
    let mut profile = None;
    let mut definitions = Vec::new();
    salvage(bytes, |s| match s.record {
        Record::Header(h) if profile.is_none() => profile = Some(h.profile),
        r @ (Record::Schema { .. } | Record::Channel(_)) => definitions.push(r),
        _ => {}
    })?;
    let Some(profile) = profile else {
        bail!("no readable header record: nothing to recover");
    };
    // Never dropped: mcap's writer finishes itself on drop and, after a failed write (a full
    // disk), panics there ("self.writer should never be None"). On an error the writer is
    // left as it is and the caller removes its file; on success it is taken apart below.
    let mut w = std::mem::ManuallyDrop::new(
        WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile(profile)
            .library(concat!("zcoach mcap recover ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(out))?,
    );
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    // Schemas before channels: a channel names its schema.
    definitions.sort_by_key(|r| matches!(r, Record::Channel(_)));
    for r in definitions {
        match &r {
            Record::Channel(c) => {
                if copy_record(&mut w, Record::Channel(c.clone())).is_ok() {
                    topics.insert(c.id, c.topic.clone());
                }
            }
            _ => {
                let _ = copy_record(&mut w, r);
            }
        }
    }
    let mut report = Report::default();
    // Counted by channel id, named by topic at the end (no string per message).
    let mut per_channel: BTreeMap<u16, u64> = BTreeMap::new();
    let mut failed = None;
    let errors = salvage(bytes, |s| {
        if failed.is_some() {
            return;
        }
        match &s.record {
            Record::Header(_) | Record::Schema { .. } | Record::Channel(_) => return,
            Record::Message { header, .. } => {
                if !topics.contains_key(&header.channel_id) {
                    *report.orphans.entry(header.channel_id).or_default() += 1;
                    return;
                }
                *per_channel.entry(header.channel_id).or_default() += 1;
            }
            _ => {}
        }
        if let Err(e) = copy_record(&mut w, s.record) {
            failed = Some(e);
        }
    })?;
    if let Some(e) = failed {
        return Err(e).context("writing the recovered file");
    }
    report.errors = errors;
    for (id, n) in per_channel {
        *report.per_topic.entry(topics[&id].clone()).or_default() += n;
    }
    w.finish().context("writing the recovered file")?;
    let buf = std::mem::ManuallyDrop::into_inner(w).into_inner();
    let file = buf
        .into_inner()
        .map_err(|e| e.into_error())
        .context("writing the recovered file")?;
    file.sync_all().context("writing the recovered file")?;
    Ok(report)
}

fn print_report(report: &Report, output: &Path) {
    let total: u64 = report.per_topic.values().sum();
    println!("recovered {total} messages into {}", output.display());
    for (t, n) in &report.per_topic {
        println!("  {t:<16} {n:>8}");
    }
    for (id, n) in &report.orphans {
        println!(
            "  {n} messages of channel {id} not kept: its channel record is in an unreadable part"
        );
    }
    if report.errors.is_empty() {
        println!("the input was readable to its end");
        return;
    }
    println!("not readable (skipped):");
    for e in &report.errors {
        let how = if e.resumable {
            "skipped"
        } else {
            "the copy went on at the next whole chunk, if any"
        };
        println!("  {e}; {how}");
    }
}
