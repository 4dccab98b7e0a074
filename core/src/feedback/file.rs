//! The feedback file (`zcoach-feedback/1`, JSON) that `zcoach feedback cluster` writes and
//! `zcoach segments train --feedback` reads: the clusters with their descriptions, and every
//! utterance with where it was said and its cluster.

use serde::{Deserialize, Serialize};

use super::Category;
use crate::track::TrackId;

pub const FEEDBACK_FORMAT: &str = "zcoach-feedback/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusterInfo {
    pub id: u32,
    pub description: String,
    /// Utterances in it.
    pub size: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusteredUtterance {
    pub participant: String,
    pub trial: u32,
    pub tick: u64,
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub text: String,
    pub cluster: u32,
    /// The virtual coach's truth, when the feedback came from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category: Option<Category>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackFile {
    pub format: String,
    pub track: TrackId,
    /// `tfidf-kmeans` or `mapping:FILE`.
    pub method: String,
    pub clusters: Vec<ClusterInfo>,
    pub utterances: Vec<ClusteredUtterance>,
}

impl FeedbackFile {
    /// Parses and checks a feedback file; the error names the source and what is wrong.
    pub fn parse(source: &str, text: &str) -> Result<Self, String> {
        let err = |p: String| format!("feedback file {source}: {p}");
        if text.trim().is_empty() {
            return Err(err("empty file".into()));
        }
        let f: FeedbackFile = serde_json::from_str(text).map_err(|e| err(e.to_string()))?;
        if f.format != FEEDBACK_FORMAT {
            return Err(err(format!(
                "format is \"{}\", expected \"{FEEDBACK_FORMAT}\"",
                f.format
            )));
        }
        if f.utterances.is_empty() {
            return Err(err("no utterances".into()));
        }
        if f.clusters.is_empty() {
            return Err(err("no clusters".into()));
        }
        let n = f.clusters.len() as u32;
        if let Some((i, u)) = f
            .utterances
            .iter()
            .enumerate()
            .find(|(_, u)| u.cluster >= n || !(u.x.is_finite() && u.y.is_finite()))
        {
            return Err(err(format!(
                "utterance {i} (\"{}\"): cluster {} of {n}, position ({}, {})",
                u.text, u.cluster, u.x, u.y
            )));
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_feedback_files_are_refused_with_the_reason() {
        assert!(
            FeedbackFile::parse("f.json", "")
                .unwrap_err()
                .contains("empty file")
        );
        assert!(
            FeedbackFile::parse("f.json", "{\"format\": 3}")
                .unwrap_err()
                .starts_with("feedback file f.json:")
        );
        let empty = FeedbackFile {
            format: FEEDBACK_FORMAT.into(),
            track: TrackId {
                name: "t".into(),
                length_m: 10.0,
            },
            method: "tfidf-kmeans".into(),
            clusters: vec![ClusterInfo {
                id: 0,
                description: "brake".into(),
                size: 0,
            }],
            utterances: vec![],
        };
        let text = serde_json::to_string(&empty).unwrap();
        assert!(
            FeedbackFile::parse("f.json", &text)
                .unwrap_err()
                .contains("no utterances")
        );
    }
}
