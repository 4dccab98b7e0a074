//! `zcoach mcap recover`: copies every record that can still be read (schemas, channels,
//! messages of every whole chunk, metadata, attachments) into a new, finalised file. It is
//! written as `OUT.partial` and renamed when complete.

use anyhow::{Context, Result, bail};
use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;
use mcap::{Compression, WriteOptions};
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use zcoach_recording::copy::copy_record;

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

pub fn run(file: &Path, output: Option<PathBuf>) -> Result<()> {
    let bytes = super::read(file)?;
    let output = output.unwrap_or_else(|| default_output(file));
    if output.exists() {
        bail!(
            "{} exists already: choose another --output",
            output.display()
        );
    }
    let mut partial = output.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    let out = std::fs::File::create(&partial)
        .with_context(|| format!("cannot create {}", partial.display()))?;
    let mut profile = String::new();
    let mut header_seen = false;
    let mut writer = None;
    let mut per_topic: BTreeMap<String, u64> = BTreeMap::new();
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut stopped = None;
    let mut pending_out = Some(out);
    let reader = ChunkFlattener::new_with_options(&bytes, Options::IgnoreEndMagic.into())
        .with_context(|| format!("{}: cannot read", file.display()))?;
    for record in reader {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                stopped = Some(e.to_string());
                break;
            }
        };
        if let Record::Header(h) = &record {
            profile = h.profile.clone();
            header_seen = true;
            continue;
        }
        if writer.is_none() {
            if !header_seen {
                bail!("{}: no header record", file.display());
            }
            writer = Some(
                WriteOptions::new()
                    .compression(Some(Compression::Zstd))
                    .profile(profile.clone())
                    .library(concat!("zcoach mcap recover ", env!("CARGO_PKG_VERSION")))
                    .create(BufWriter::new(pending_out.take().expect("file")))?,
            );
        }
        let w = writer.as_mut().expect("writer");
        match &record {
            Record::Channel(c) => {
                topics.insert(c.id, c.topic.clone());
            }
            Record::Message { header, .. } => {
                if let Some(t) = topics.get(&header.channel_id) {
                    *per_topic.entry(t.clone()).or_default() += 1;
                }
            }
            _ => {}
        }
        copy_record(w, record)?;
    }
    let Some(mut w) = writer else {
        bail!("{}: nothing readable after the header", file.display());
    };
    w.finish()?;
    drop(w);
    std::fs::rename(&partial, &output).with_context(|| {
        format!(
            "cannot rename {} to {}",
            partial.display(),
            output.display()
        )
    })?;
    let total: u64 = per_topic.values().sum();
    println!("recovered {total} messages into {}", output.display());
    for (t, n) in &per_topic {
        println!("  {t:<16} {n:>8}");
    }
    match stopped {
        Some(why) => println!(
            "the input ends in an unreadable record ({why}); everything before it was kept"
        ),
        None => println!("the input was readable to its end"),
    }
    Ok(())
}
