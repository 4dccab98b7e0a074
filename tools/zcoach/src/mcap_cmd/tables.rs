//! `zcoach mcap tables FILE...`: each recording streamed into its Arrow tables (one per topic,
//! `zcoach_tables`): rows and columns per table, and the read rate. Files are read in
//! parallel, one per core, and reported in the order given. A file that cannot be read is
//! reported and the others are still read; the exit status is then non-zero.

use anyhow::{Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use zcoach_tables::TableReader;

/// What reading one file gave: the bytes read, and its report or why it failed.
type Outcome = (u64, Result<serde_json::Value>);

/// One file streamed through: its tables (topic, rows, columns) and the bytes read.
fn read_one(f: &Path) -> Outcome {
    let mut reader = match TableReader::open(f) {
        Ok(r) => r,
        Err(e) => return (0, Err(e)),
    };
    let mut rows: BTreeMap<String, usize> = BTreeMap::new();
    for b in reader.by_ref() {
        match b {
            Ok(b) => *rows.entry(b.topic).or_default() += b.batch.num_rows(),
            Err(e) => return (reader.bytes_read(), Err(e)),
        }
    }
    let tables: Vec<_> = reader
        .schemas()
        .map(|(topic, schema)| {
            let columns: Vec<String> = schema
                .fields()
                .iter()
                .map(|c| format!("{}: {}", c.name(), c.data_type()))
                .collect();
            serde_json::json!({
                "topic": topic,
                "rows": rows.get(topic).copied().unwrap_or(0),
                "columns": columns,
            })
        })
        .collect();
    let report = serde_json::json!({"file": f.display().to_string(), "tables": tables});
    (reader.bytes_read(), Ok(report))
}

pub fn run(files: &[PathBuf], json: bool) -> Result<()> {
    let start = Instant::now();
    let results: Vec<Mutex<Option<Outcome>>> = files.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let bar = crate::progress::bar(files.len() as u64, "reading");
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.len());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(f) = files.get(i) else { break };
                    let r = read_one(f);
                    *results[i].lock().expect("a reader panicked") = Some(r);
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let mut bytes = 0u64;
    let mut failed = Vec::new();
    let mut reports = Vec::new();
    for (f, r) in files.iter().zip(results) {
        let (n, r) = r
            .into_inner()
            .expect("a reader panicked")
            .expect("every file is read");
        bytes += n;
        match r {
            Ok(report) => reports.push(report),
            Err(e) => {
                eprintln!("error: {e:#}");
                failed.push(f.display().to_string());
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::json!({"files": reports, "bytes": bytes, "seconds": secs})
        );
    } else {
        for r in &reports {
            println!("{}", r["file"].as_str().unwrap_or(""));
            for t in r["tables"].as_array().into_iter().flatten() {
                println!(
                    "  {:<14} {:>8} rows  {} columns",
                    t["topic"].as_str().unwrap_or(""),
                    t["rows"],
                    t["columns"].as_array().map_or(0, Vec::len)
                );
            }
        }
        println!(
            "read {:.1} MB in {secs:.3} s ({:.0} MB/s, {workers} files at a time)",
            bytes as f64 / 1e6,
            bytes as f64 / 1e6 / secs.max(1e-9)
        );
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} files could not be read: {}",
            failed.len(),
            files.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
