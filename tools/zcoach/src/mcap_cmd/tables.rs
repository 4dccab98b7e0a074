//! `zcoach mcap tables FILE...`: each recording streamed into its Arrow tables (one per topic,
//! `zcoach_tables`): rows and columns per table, and the read rate. A file that cannot be read
//! is reported and the others are still read; the exit status is then non-zero.

use anyhow::{Result, bail};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use zcoach_tables::TableReader;

pub fn run(files: &[PathBuf], json: bool) -> Result<()> {
    let start = Instant::now();
    let mut bytes = 0u64;
    let mut failed = Vec::new();
    let mut reports = Vec::new();
    for f in files {
        let mut reader = match TableReader::open(f) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e:#}");
                failed.push(f.display().to_string());
                continue;
            }
        };
        let mut rows: BTreeMap<String, usize> = BTreeMap::new();
        let mut error = None;
        for b in reader.by_ref() {
            match b {
                Ok(b) => *rows.entry(b.topic).or_default() += b.batch.num_rows(),
                Err(e) => {
                    error = Some(e);
                    break;
                }
            }
        }
        bytes += reader.bytes_read();
        if let Some(e) = error {
            eprintln!("error: {e:#}");
            failed.push(f.display().to_string());
            continue;
        }
        let tables: Vec<_> = reader
            .schemas()
            .map(|(topic, schema)| {
                serde_json::json!({
                    "topic": topic,
                    "rows": rows.get(topic).copied().unwrap_or(0),
                    "columns": schema.fields().iter().map(|c| format!("{}: {}", c.name(), c.data_type())).collect::<Vec<_>>(),
                })
            })
            .collect();
        reports.push(serde_json::json!({"file": f.display().to_string(), "tables": tables}));
    }
    let secs = start.elapsed().as_secs_f64();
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
            "read {:.1} MB in {secs:.3} s ({:.0} MB/s)",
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
