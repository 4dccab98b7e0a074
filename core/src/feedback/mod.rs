//! Language feedback: what a driving coach says about a student's driving, and what the
//! skill discovery learns from it (the paper's weak supervision, eq. 2). The study's coaching
//! dataset is not public, so [`virtual_coach`] produces noisy utterances from the gap between a
//! student and the expert; [`cluster`] groups utterances into N clusters (TF-IDF and k-means)
//! or applies a language model's mapping; [`labels`] gives each state the cluster of the
//! feedback nearest by position, psi(s).

pub mod cluster;
pub mod corner_coach;
pub mod file;
pub mod labels;
pub mod phrases;
pub mod reference;
pub mod virtual_coach;

use serde::{Deserialize, Serialize};

/// What the virtual coach saw the student do, the ground truth behind an utterance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Category {
    BrakingLate,
    BrakingEarly,
    OffTheLine,
    TooMuchSteering,
    TooLittleSteering,
    HesitantThrottle,
    Encouragement,
}

impl Category {
    pub const ALL: [Category; 7] = [
        Category::BrakingLate,
        Category::BrakingEarly,
        Category::OffTheLine,
        Category::TooMuchSteering,
        Category::TooLittleSteering,
        Category::HesitantThrottle,
        Category::Encouragement,
    ];

    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            Category::BrakingLate => "braking-late",
            Category::BrakingEarly => "braking-early",
            Category::OffTheLine => "off-the-line",
            Category::TooMuchSteering => "too-much-steering",
            Category::TooLittleSteering => "too-little-steering",
            Category::HesitantThrottle => "hesitant-throttle",
            Category::Encouragement => "encouragement",
        }
    }
}

/// One thing the coach said, where the car was when it was said.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Utterance {
    pub tick: u64,
    pub trial: u32,
    /// Track station (m) and position (m) of the car.
    pub s: f64,
    pub x: f64,
    pub y: f64,
    /// What the coach saw (the truth the clustering is judged against).
    pub category: Category,
    /// The category of the phrase said: another one when the coach misattributed the mistake.
    pub said: Category,
    pub text: String,
}
