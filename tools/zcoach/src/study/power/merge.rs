//! `zcoach study power --merge DIR...`: the shards' Parquet files read back into the whole
//! power study, refusing a set that is not one: files of different power studies, a shard
//! missing (named) or given twice, a participant missing or twice, a file that says it is a
//! shard it is not. What it prints is then what one run on one machine prints.

use super::shard_file::{self, Row};
use super::{ByStudy, Identity};
use crate::study::shard::{Found, Shard, check_set};
use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The file a shard writes into its `--out` directory.
pub fn file_name(shard: Shard) -> String {
    format!("power-shard-{}-of-{}.parquet", shard.index, shard.count)
}

/// Whether `name` is a shard file's name (not a `.partial` or temporary one).
fn is_shard_file(name: &str) -> bool {
    name.starts_with("power-shard-") && name.ends_with(".parquet")
}

/// The shard files in `dirs` (a file given itself is read too), in name order per directory.
fn shard_files(dirs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if d.is_file() {
            out.push(d.clone());
            continue;
        }
        let found = crate::study::files_in(d, is_shard_file)?;
        if found.is_empty() {
            bail!(
                "{}: no power study shards (power-shard-K-of-N.parquet)",
                d.display()
            );
        }
        out.extend(found);
    }
    Ok(out)
}

/// The whole power study in `dirs`, checked (see the module's doc).
pub fn read(dirs: &[PathBuf]) -> Result<(Identity, ByStudy)> {
    let mut found = Vec::new();
    let mut rows_of: Vec<(PathBuf, Vec<Row>)> = Vec::new();
    for path in shard_files(dirs)? {
        let (header, rows) = shard_file::read(&path)?;
        let shard = Shard {
            index: header.shard,
            count: header.of,
        };
        if !(1..=header.of).contains(&header.shard) {
            bail!("{}: shard {shard} is not a shard", path.display());
        }
        let identity: Identity = serde_json::from_value(header.identity.clone())
            .with_context(|| format!("{}: not a power study this zcoach reads", path.display()))?;
        found.push(Found {
            path: path.clone(),
            shard,
            identity: (identity, header.items),
        });
        rows_of.push((path, rows));
    }
    let differ = |a: &(Identity, usize), b: &(Identity, usize)| {
        if a.1 != b.1 {
            Some(format!("{} participants against {}", b.1, a.1))
        } else if a.0 != b.0 {
            Some(describe(&a.0, &b.0))
        } else {
            None
        }
    };
    check_set(&found, differ, dirs, "power-shard-K-of-N.parquet")?;
    let (identity, items) = found[0].identity.clone();
    let largest = identity.sizes.iter().copied().max().unwrap_or(0);
    let mut by_item: BTreeMap<(usize, usize, usize), (Row, &Path)> = BTreeMap::new();
    for ((path, rows), f) in rows_of.iter().zip(&found) {
        for r in rows {
            let item = locate(&identity, largest, r).with_context(|| {
                format!(
                    "{}: {} {} P-{:02}",
                    path.display(),
                    r.model,
                    r.seed,
                    r.participant
                )
            })?;
            let j = (item.0 * identity.studies + item.1) * largest + item.2 - 1;
            if !f.shard.owns_block(j, items) {
                bail!(
                    "{}: P-{:02} of seed {} ({}) is not shard {}'s",
                    path.display(),
                    r.participant,
                    r.seed,
                    r.model,
                    f.shard
                );
            }
            if let Some((_, other)) = by_item.insert(item, (r.clone(), path)) {
                bail!(
                    "P-{:02} of seed {} ({}) is in {} and {}",
                    r.participant,
                    r.seed,
                    r.model,
                    other.display(),
                    path.display()
                );
            }
        }
    }
    if by_item.len() != items {
        bail!(
            "the shards hold {} of the study's {items} participants (a shard that did not \
             finish? run it again)",
            by_item.len()
        );
    }
    let mut by_study = ByStudy::new();
    for ((m, k, _), (row, _)) in by_item {
        by_study.entry((m, k)).or_default().push(row.outcome);
    }
    Ok((identity, by_study))
}

/// A row's (model, study, participant) in the study, or why it has none.
fn locate(identity: &Identity, largest: usize, r: &Row) -> Result<(usize, usize, usize)> {
    let m = identity
        .models
        .iter()
        .position(|(name, _)| *name == r.model)
        .with_context(|| format!("model {:?} is not the study's", r.model))?;
    let k = r.seed.wrapping_sub(identity.first_seed) as usize;
    if k >= identity.studies {
        bail!("seed {} is not one of the study's", r.seed);
    }
    let i = r.participant as usize;
    if !(1..=largest).contains(&i) {
        bail!("participant {i} is not one of the study's 1-{largest}");
    }
    Ok((m, k, i))
}

/// Which part of two power studies differs, for the refusal.
fn describe(a: &Identity, b: &Identity) -> String {
    let parts = [
        ("study file", a.study != b.study),
        ("learning models", a.models != b.models),
        (
            "seeds",
            a.first_seed != b.first_seed || a.studies != b.studies,
        ),
        ("sizes", a.sizes != b.sizes),
        ("assignment", a.assignment != b.assignment),
        ("circuit", a.track != b.track),
        ("skills file", a.skills != b.skills),
    ];
    let differ: Vec<&str> = parts.iter().filter(|p| p.1).map(|p| p.0).collect();
    format!("other {}", differ.join(", "))
}
