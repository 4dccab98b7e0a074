//! A study split into shards (issue 24): `--shard K/N` gives a run the participants whose
//! number is K modulo N (P-K, P-(K+N), ...), a deterministic, disjoint share, so that N runs,
//! on one machine or on a cluster's nodes writing into one shared directory, make exactly the
//! recordings one run makes (each participant's session is seeded by the study and its id
//! alone). Each shard, when it ends, writes a manifest `shard-K-of-N.json` into the directory;
//! `zcoach study report` reads the manifests it finds and refuses a set that is not one whole
//! study: shards of different studies, a shard missing (named), a shard given twice, a shard
//! that did not complete, or a participant's recording in two of the directories given.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Shard K of N (1 <= K <= N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// The most shards a study may be cut into.
const MAX_SHARDS: usize = 10_000;

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("{s:?} is not K/N (e.g. 2/4)"))?;
        let parse = |x: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| format!("{s:?}: {x:?} is not a number"))
        };
        let (index, count) = (parse(k)?, parse(n)?);
        if !(1..=MAX_SHARDS).contains(&count) || !(1..=count).contains(&index) {
            return Err(format!("{s:?}: K/N needs 1 <= K <= N <= {MAX_SHARDS}"));
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether participant `i` (1-based) is this shard's.
    pub fn owns(&self, i: usize) -> bool {
        (i - 1) % self.count == self.index - 1
    }

    /// Whether item `j` (0-based) of `total` is in this shard's block: shard K of N has the
    /// K-th of N contiguous blocks of as equal sizes as can be. A power study's items are its
    /// participants study by study, so that a shard simulates few seeds and builds few seeds'
    /// references (each seed's coach reference is set up once per shard that has it).
    pub fn owns_block(&self, j: usize, total: usize) -> bool {
        j < total && j * self.count / total == self.index - 1
    }

    fn file_name(&self) -> String {
        format!("shard-{}-of-{}.json", self.index, self.count)
    }
}

/// What a shard leaves beside its recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub shard: usize,
    pub of: usize,
    /// The study's size (all shards).
    pub participants: usize,
    /// The study files the recordings were made with, by name, as written into the directory.
    pub study: BTreeMap<String, String>,
    /// This shard's participants, and those that failed (an incomplete shard).
    pub ids: Vec<String>,
    pub failed: Vec<String>,
}

const FORMAT: &str = "zcoach-study-shard/1";

/// Writes shard `shard`'s manifest into `dir` (atomically: a reader never sees half of it).
pub fn write_manifest(
    dir: &Path,
    shard: Shard,
    participants: usize,
    study_files: &[PathBuf],
    ids: Vec<String>,
    failed: Vec<String>,
) -> Result<PathBuf> {
    let mut study = BTreeMap::new();
    for f in study_files {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let text =
            std::fs::read_to_string(f).with_context(|| format!("cannot read {}", f.display()))?;
        study.insert(name, text);
    }
    let m = Manifest {
        format: FORMAT.into(),
        shard: shard.index,
        of: shard.count,
        participants,
        study,
        ids,
        failed,
    };
    let path = dir.join(shard.file_name());
    write_atomically(&path, serde_json::to_string_pretty(&m)?.as_bytes())?;
    Ok(path)
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so
/// that runs sharing the directory never read a half-written file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// The manifests in the directories among `paths`, with where each was found.
fn manifests(paths: &[PathBuf]) -> Result<Vec<(PathBuf, Manifest)>> {
    let mut out = Vec::new();
    for dir in paths.iter().filter(|p| p.is_dir()) {
        let found = super::files_in(dir, |n| n.starts_with("shard-") && n.ends_with(".json"))?;
        for f in found {
            let text = std::fs::read_to_string(&f)
                .with_context(|| format!("cannot read {}", f.display()))?;
            let m: Manifest = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a study shard manifest", f.display()))?;
            if m.format != FORMAT {
                bail!("{}: format {:?}, expected {FORMAT}", f.display(), m.format);
            }
            out.push((f, m));
        }
    }
    Ok(out)
}

/// One shard's file as found: where, which shard, and what study it says it is of.
pub struct Found<T> {
    pub path: PathBuf,
    pub shard: Shard,
    pub identity: T,
}

/// Refuses shard files that are not one whole set: shards of different studies (`differ`
/// says how two identities differ, `None` when they are the same study), a shard given twice,
/// a shard missing (named; `pattern` is the file name it would have, with K and N). An empty
/// set passes.
pub fn check_set<T>(
    found: &[Found<T>],
    differ: impl Fn(&T, &T) -> Option<String>,
    looked_in: &[PathBuf],
    pattern: &str,
) -> Result<()> {
    let Some(first) = found.first() else {
        return Ok(());
    };
    let of = first.shard.count;
    for f in &found[1..] {
        let what = if f.shard.count != of {
            Some(format!("{} shards against {of}", f.shard.count))
        } else {
            differ(&first.identity, &f.identity)
        };
        if let Some(what) = what {
            bail!(
                "shards of different studies: {} and {} ({what})",
                first.path.display(),
                f.path.display()
            );
        }
    }
    let mut by_index: BTreeMap<usize, Vec<&PathBuf>> = BTreeMap::new();
    for f in found {
        by_index.entry(f.shard.index).or_default().push(&f.path);
    }
    if let Some((k, twice)) = by_index.iter().find(|(_, v)| v.len() > 1) {
        bail!("shard {k}/{of} given more than once: {}", listed(twice));
    }
    let missing: Vec<String> = (1..=of)
        .filter(|k| !by_index.contains_key(k))
        .map(|k| format!("{k}/{of}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard{} {} of this study missing (no {pattern} in {})",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            listed(looked_in)
        );
    }
    Ok(())
}

/// Refuses a set of study directories that is not one whole study (see the module's doc);
/// directories without manifests (a study run whole, before shards existed) pass as they are.
/// `recordings`: the recordings the report will read.
pub fn check_whole(paths: &[PathBuf], recordings: &[PathBuf]) -> Result<()> {
    let found: Vec<Found<Manifest>> = manifests(paths)?
        .into_iter()
        .map(|(path, m)| Found {
            path,
            shard: Shard {
                index: m.shard,
                count: m.of,
            },
            identity: m,
        })
        .collect();
    let differ = |a: &Manifest, b: &Manifest| {
        if a.participants != b.participants {
            Some(format!(
                "{} participants against {}",
                b.participants, a.participants
            ))
        } else if a.study != b.study {
            Some("other study files".to_string())
        } else {
            None
        }
    };
    check_set(&found, differ, paths, "shard-K-of-N.json")?;
    if let Some(f) = found.iter().find(|f| !f.identity.failed.is_empty()) {
        bail!(
            "shard {} did not complete ({}: {} failed); run it again to finish it",
            f.shard,
            f.path.display(),
            f.identity.failed.join(", ")
        );
    }
    // One recording in two places (a directory given twice, a whole run's directory beside
    // its shards') would be counted twice. Two studies whose directories have the same name
    // make recordings of the same names too, but other bytes: those may be reported together.
    let mut seen: BTreeMap<String, Vec<&PathBuf>> = BTreeMap::new();
    for r in recordings {
        let Some(name) = r.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            continue;
        };
        let earlier = seen.entry(name.clone()).or_default();
        for other in earlier.iter() {
            if same_file(other, r)? {
                bail!(
                    "{name} is in two of the places given ({} and {}): a participant counted twice",
                    other.display(),
                    r.display()
                );
            }
        }
        earlier.push(r);
    }
    Ok(())
}

/// Whether two paths hold the same recording: one file, or the same bytes.
fn same_file(a: &Path, b: &Path) -> Result<bool> {
    let read = |p: &Path| std::fs::read(p).with_context(|| format!("cannot read {}", p.display()));
    let (ma, mb) = (std::fs::metadata(a), std::fs::metadata(b));
    if let (Ok(ma), Ok(mb)) = (&ma, &mb)
        && ma.len() != mb.len()
    {
        return Ok(false);
    }
    if let (Ok(x), Ok(y)) = (a.canonicalize(), b.canonicalize())
        && x == y
    {
        return Ok(true);
    }
    Ok(read(a)? == read(b)?)
}

/// Paths as "a, b, c".
fn listed<P: AsRef<Path>>(paths: &[P]) -> String {
    paths
        .iter()
        .map(|p| p.as_ref().display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cut_the_participants_into_disjoint_shares_that_cover_them() {
        let shards: Vec<Shard> = (1..=3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 1..=10 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1, "P-{i}");
        }
        assert!(shards[0].owns(1) && shards[0].owns(4) && shards[2].owns(3));
        assert!(Shard::ALL.owns(7));
        // Blocks: 10 items in 3 shards as 4 + 3 + 3 (or so), each item once, in order.
        let owner = |j: usize| shards.iter().position(|s| s.owns_block(j, 10)).unwrap();
        let owners: Vec<usize> = (0..10).map(owner).collect();
        assert!(owners.windows(2).all(|w| w[0] <= w[1]), "{owners:?}");
        for (k, s) in shards.iter().enumerate() {
            let n = (0..10).filter(|&j| s.owns_block(j, 10)).count();
            assert!((3..=4).contains(&n), "shard {k}: {n}");
        }
        assert!(!shards[2].owns_block(10, 10), "beyond the total");
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "1/20000"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
