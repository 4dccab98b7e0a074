//! One error type for everything that can be wrong with an OpenDRIVE file.

use std::fmt;

/// What is wrong with a track file, and where: the file, the element (with its line when the
/// XML parser knows it) and a sentence a user can act on.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackError {
    /// The file (or embedded track) the error came from.
    pub source_name: String,
    /// The element at fault, e.g. `line 12: <geometry> of road "3"`; empty for whole-file errors.
    pub location: String,
    /// What is wrong.
    pub message: String,
}

impl TrackError {
    pub(crate) fn new(
        source_name: &str,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self {
            source_name: source_name.to_owned(),
            location: location.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for TrackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.location.is_empty() {
            write!(f, "{}: {}", self.source_name, self.message)
        } else {
            write!(
                f,
                "{}: {}: {}",
                self.source_name, self.location, self.message
            )
        }
    }
}

impl std::error::Error for TrackError {}
