//! psi(s) of eq. 2: each state's auxiliary label is the cluster of the language feedback
//! given nearest to it by position (the paper: "the language feedback provided at the state
//! closest to s in position"). Brute force over the feedback: a few thousand utterances
//! against a lap resampled at 1 Hz is a few hundred thousand distances.

use crate::geom::Vec2;

/// Feedback positions with their clusters.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackMap {
    points: Vec<(Vec2, u32)>,
}

impl FeedbackMap {
    /// `None` when there is no feedback at all (no label can be given).
    pub fn new(points: Vec<(Vec2, u32)>) -> Option<Self> {
        (!points.is_empty()).then_some(FeedbackMap { points })
    }

    /// The cluster of the feedback nearest to `p` (the first of equals).
    pub fn label(&self, p: Vec2) -> u32 {
        let mut best = (f64::INFINITY, 0);
        for (q, c) in &self.points {
            let d = (*q - p).norm();
            if d < best.0 {
                best = (d, *c);
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_feedback_gives_the_label() {
        let m =
            FeedbackMap::new(vec![(Vec2::new(0.0, 0.0), 2), (Vec2::new(10.0, 0.0), 5)]).unwrap();
        assert_eq!(m.label(Vec2::new(1.0, 3.0)), 2);
        assert_eq!(m.label(Vec2::new(7.0, -1.0)), 5);
        assert!(FeedbackMap::new(vec![]).is_none());
    }
}
