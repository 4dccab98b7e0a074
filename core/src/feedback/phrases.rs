//! The virtual coach's vocabulary: several ways of saying each thing, as a human coach varies
//! wording. The phrases share words across categories ("brake", "line", "more", "too") so that
//! grouping them by text alone is not trivial, as with real feedback.

use super::Category;

/// The phrases for a category (at least one each).
pub fn phrases(category: Category) -> &'static [&'static str] {
    match category {
        Category::BrakingLate => &[
            "brake earlier",
            "you braked too late there",
            "get on the brakes sooner",
            "start braking before the turn",
            "brake a bit earlier next time",
            "too late on the brakes",
        ],
        Category::BrakingEarly => &[
            "you braked too early",
            "brake later",
            "carry more speed before braking",
            "don't brake so soon",
            "hold off the brakes a little longer",
            "too early on the brakes",
        ],
        Category::OffTheLine => &[
            "stay on the racing line",
            "you are off the line",
            "move back to the line",
            "keep to the ideal line",
            "you drifted wide of the line",
            "position the car on the line",
        ],
        Category::TooMuchSteering => &[
            "too much steering",
            "ease off the wheel",
            "less steering input",
            "don't turn the wheel so much",
            "smoother hands, less lock",
            "you are over steering",
        ],
        Category::TooLittleSteering => &[
            "turn in more",
            "more steering",
            "you need more lock here",
            "turn the wheel more",
            "steer harder into the corner",
            "not enough steering",
        ],
        Category::HesitantThrottle => &[
            "get on the gas",
            "full throttle now",
            "squeeze the throttle",
            "more gas on the straight",
            "don't be shy with the throttle",
            "commit to the throttle",
        ],
        Category::Encouragement => &[
            "nice",
            "good job",
            "there you go",
            "well done",
            "great lap so far",
            "that's it, keep going",
        ],
    }
}
