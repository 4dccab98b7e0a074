//! A cohort's norms as a file: the reference the channel score reads each measure against
//! (`channel_score::ChannelNorms`), built from a lab's own recorded participants
//! (`zcoach study norms`) instead of the simulated novices the coach uses by default. One row
//! per participant: the stage-2 measures (assisted) and the stages 1 and 3 measures (alone),
//! steer, throttle, brake.

use super::channel_score::ChannelNorms;
use serde::{Deserialize, Serialize};

/// The format name a norms file carries.
pub const FORMAT: &str = "zcoach-norms/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormsFile {
    pub format: String,
    /// Where the rows come from, in words (`12 people of lab-study`).
    pub source: String,
    /// The circuit the measures were taken on (they are read against its expert lap).
    pub circuit: String,
    /// The recordings the rows come from, by file name.
    pub sessions: Vec<String>,
    pub assisted: Vec<[f64; 3]>,
    pub alone: Vec<[f64; 3]>,
}

impl NormsFile {
    /// Reads a norms file; the error says what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let f: NormsFile = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if f.format != FORMAT {
            return Err(format!("format {:?}, expected {FORMAT:?}", f.format));
        }
        if f.assisted.is_empty() || f.alone.is_empty() {
            return Err("no rows: norms need at least one assisted and one alone row".into());
        }
        for (what, rows) in [("assisted", &f.assisted), ("alone", &f.alone)] {
            if let Some(i) = rows.iter().position(|r| r.iter().any(|x| !x.is_finite())) {
                return Err(format!("{what} row {} is not three finite numbers", i + 1));
            }
        }
        Ok(f)
    }

    pub fn norms(&self) -> ChannelNorms {
        ChannelNorms::of(&self.assisted, &self.alone)
    }

    /// What the coach's norms were, in words.
    pub fn describe(&self) -> String {
        format!(
            "{} ({} assisted and {} alone rows, on {})",
            self.source,
            self.assisted.len(),
            self.alone.len(),
            self.circuit
        )
    }
}

/// The coach's default norms, in words.
pub const SIMULATED: &str = "simulated novices (the default reference cohort)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_norms_file_reads_back_and_bad_ones_are_refused() {
        let good = NormsFile {
            format: FORMAT.into(),
            source: "3 people of s".into(),
            circuit: "zpark".into(),
            sessions: vec!["P-01-s.mcap".into()],
            assisted: vec![[0.1, 0.2, 0.3], [0.2, 0.1, 0.0]],
            alone: vec![[1.0, 2.0, 3.0]],
        };
        let text = serde_json::to_string(&good).unwrap();
        let back = NormsFile::parse(&text).unwrap();
        assert_eq!(back, good);
        assert_eq!(back.norms().assisted[0], vec![0.1, 0.2]);
        for (bad, says) in [
            (text.replace(FORMAT, "x/1"), "format"),
            (text.replace("[1.0,2.0,3.0]", ""), "no rows"),
            (text.replace("\"circuit\"", "\"track\""), "unknown field"),
        ] {
            let e = NormsFile::parse(&bad).unwrap_err();
            assert!(e.contains(says), "{says:?} in {e}");
        }
    }
}
