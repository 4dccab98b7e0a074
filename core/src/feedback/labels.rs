//! psi(s) of eq. 2: each state's auxiliary label is the cluster of the language feedback
//! given nearest to it by position (the paper: "the language feedback provided at the state
//! closest to s in position"). Feedback from many sessions is dense and mixed along the lap (a
//! different mistake every few metres), so a radius can instead take the commonest cluster
//! said within it: the label then follows what a stretch of track is criticised for rather
//! than the last remark. Brute force over the feedback: a few thousand utterances against a
//! lap resampled at 1 Hz is a few hundred thousand distances.

use crate::geom::Vec2;

/// Feedback positions with their clusters.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackMap {
    points: Vec<(Vec2, u32)>,
    radius: f64,
}

impl FeedbackMap {
    /// The paper's labelling (nearest feedback); `None` when there is no feedback at all (no
    /// label can be given).
    pub fn new(points: Vec<(Vec2, u32)>) -> Option<Self> {
        (!points.is_empty()).then_some(FeedbackMap {
            points,
            radius: 0.0,
        })
    }

    /// Label by the commonest cluster within `radius` metres (ties to the smaller cluster id);
    /// the nearest feedback where none is that close. A radius of 0 is the paper's labelling.
    pub fn with_radius(self, radius: f64) -> Self {
        FeedbackMap { radius, ..self }
    }

    /// The label of a state at `p`.
    pub fn label(&self, p: Vec2) -> u32 {
        let within = (self.radius > 0.0).then(|| self.commonest_within(p));
        within.flatten().unwrap_or_else(|| self.nearest(p))
    }

    /// The cluster of the feedback nearest to `p` (the first of equals).
    fn nearest(&self, p: Vec2) -> u32 {
        let mut best = (f64::INFINITY, 0);
        for (q, c) in &self.points {
            let d = (*q - p).norm();
            if d < best.0 {
                best = (d, *c);
            }
        }
        best.1
    }

    /// The commonest cluster said within the radius of `p` (ties to the smaller id).
    fn commonest_within(&self, p: Vec2) -> Option<u32> {
        let mut counts: Vec<usize> = Vec::new();
        for (q, c) in &self.points {
            if (*q - p).norm() <= self.radius {
                let c = *c as usize;
                if counts.len() <= c {
                    counts.resize(c + 1, 0);
                }
                counts[c] += 1;
            }
        }
        counts
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(c, _)| c as u32)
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

    #[test]
    fn a_radius_takes_the_commonest_cluster_said_within_it() {
        let points = vec![
            (Vec2::new(0.0, 0.0), 4),
            (Vec2::new(6.0, 0.0), 1),
            (Vec2::new(8.0, 0.0), 1),
            (Vec2::new(40.0, 0.0), 3),
        ];
        let nearest = FeedbackMap::new(points.clone()).unwrap();
        let wide = nearest.clone().with_radius(10.0);
        assert_eq!(nearest.label(Vec2::new(1.0, 0.0)), 4);
        assert_eq!(wide.label(Vec2::new(1.0, 0.0)), 1);
        // Nothing within the radius: the nearest.
        assert_eq!(wide.label(Vec2::new(30.0, 0.0)), 3);
        // A tie goes to the smaller cluster id.
        let tie = FeedbackMap::new(vec![(Vec2::new(0.0, 0.0), 5), (Vec2::new(1.0, 0.0), 2)])
            .unwrap()
            .with_radius(5.0);
        assert_eq!(tie.label(Vec2::new(0.0, 0.0)), 2);
    }
}
