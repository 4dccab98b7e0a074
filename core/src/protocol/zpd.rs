//! zpd(z), eq. 3 of the paper: how much a participant gains from assistance on the parts of
//! the lap where skill z is expressed.
//!
//! `zpd(z) = sum_i p_{z,i} * (score(align(tau_SA, seg_i)) - score(align(tau_student, seg_i)))`
//!
//! Choices, where the paper is silent:
//! - The segmentation comes from a skills file (written by the offline CompILE tool): for each
//!   segment of the expert lap, its station range on the track, the expert's points over it,
//!   and the probability that it expresses each skill.
//! - `align(tau, seg_i)` is the part of a trial whose track station lies in the segment's
//!   range (stations wrap at the start line).
//! - `score` is a quality, minus the normalised symmetric2 DTW distance (m) between that part
//!   and the expert's points: higher is better, so a positive zpd(z) means the assisted trials
//!   drove skill z's segments closer to the expert than the unassisted ones.
//! - tau_SA is the stage-2 trials, tau_student the stage-1 and stage-3 trials: a segment's
//!   score is the mean over the trials that reached it; a segment no assisted or no unassisted
//!   trial reached is left out.

use super::skill::SkillChoice;
use crate::analysis::dtw::dtw;
use crate::control::Channel;
use crate::geom::Vec2;
use crate::track::TrackId;
use serde::{Deserialize, Serialize};

/// The format tag a skills file carries.
pub const SKILLS_FORMAT: &str = "zcoach-skills/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillSegment {
    /// Station range on the track (m); `end_s < start_s` wraps over the start line.
    pub start_s: f64,
    pub end_s: f64,
    /// Probability that the segment expresses steering, throttle, braking (sums to 1).
    pub p_steer: f64,
    pub p_throttle: f64,
    pub p_brake: f64,
    /// The expert's points over the segment (x, y in m).
    pub expert: Vec<[f64; 2]>,
    /// The skill the segment expresses, as the segmentation names it (a CompILE latent skill
    /// or its language-feedback cluster, e.g. "Braking"); optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skill: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillsFile {
    pub format: String,
    /// The segmentation zpd uses: the segments of one expert lap (the fastest).
    pub segments: Vec<SkillSegment>,
    /// The circuit the skills were learnt on; a file made elsewhere is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackId>,
    /// CompILE's latent skills: what each one's decoder most associates with it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub latents: Vec<LatentSkill>,
    /// Every expert lap's segmentation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub laps: Vec<LapSegmentation>,
}

/// A latent skill z of a CompILE model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatentSkill {
    pub latent: usize,
    /// The name segments of this skill carry (the feedback cluster's description, or `z<k>`).
    pub name: String,
    /// The feedback cluster the decoder's language logits favour for z, and its probability.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cluster: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cluster_description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cluster_p: Option<f64>,
    /// How much the expert works each channel (steer, throttle, brake) in segments of z,
    /// normalised to sum 1: what SkillSA coaching of z would hand the student.
    pub channel_p: [f64; 3],
}

/// One expert lap cut into segments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LapSegmentation {
    /// The recording and trial the lap comes from.
    pub source: String,
    pub trial: u32,
    pub lap_time: f64,
    pub segments: Vec<LapSegment>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LapSegment {
    /// Resampled step range `[start_index, end_index)` and the station range it covers (m).
    pub start_index: usize,
    pub end_index: usize,
    pub start_s: f64,
    pub end_s: f64,
    /// The most likely latent skill, and p_{z,i} over all of them.
    pub latent: usize,
    pub p_z: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("skills file {source_name}: {problem}")]
pub struct SkillsError {
    pub source_name: String,
    pub problem: String,
}

impl SkillsFile {
    /// Parses and checks a skills file (JSON).
    pub fn parse(source_name: &str, text: &str) -> Result<Self, SkillsError> {
        let err = |problem: String| SkillsError {
            source_name: source_name.to_string(),
            problem,
        };
        let f: SkillsFile = serde_json::from_str(text).map_err(|e| err(e.to_string()))?;
        if f.format != SKILLS_FORMAT {
            return Err(err(format!(
                "format is \"{}\", expected \"{SKILLS_FORMAT}\"",
                f.format
            )));
        }
        if f.segments.is_empty() {
            return Err(err("no segments".into()));
        }
        for (l, lap) in f.laps.iter().enumerate() {
            for (i, s) in lap.segments.iter().enumerate() {
                let bad_p = s.p_z.iter().any(|p| !(0.0..=1.0 + 1e-9).contains(p))
                    || (s.p_z.iter().sum::<f64>() - 1.0).abs() > 1e-6;
                if s.start_index > s.end_index || bad_p || s.latent >= s.p_z.len() {
                    return Err(err(format!(
                        "lap {l}, segment {i}: index range {}..{}, latent {}, p_z {:?}",
                        s.start_index, s.end_index, s.latent, s.p_z
                    )));
                }
            }
        }
        for (i, s) in f.segments.iter().enumerate() {
            let p = [s.p_steer, s.p_throttle, s.p_brake];
            if p.iter().any(|v| !(0.0..=1.0).contains(v))
                || (p.iter().sum::<f64>() - 1.0).abs() > 1e-6
            {
                return Err(err(format!(
                    "segment {i}: probabilities {p:?} must be in [0, 1] and sum to 1"
                )));
            }
            if s.expert.len() < 2 || !s.start_s.is_finite() || !s.end_s.is_finite() {
                return Err(err(format!(
                    "segment {i}: needs a finite station range and at least 2 expert points"
                )));
            }
        }
        Ok(f)
    }
}

impl SkillsFile {
    /// A file with only the zpd segmentation.
    pub fn new(segments: Vec<SkillSegment>) -> Self {
        SkillsFile {
            format: SKILLS_FORMAT.into(),
            segments,
            track: None,
            latents: Vec::new(),
            laps: Vec::new(),
        }
    }

    /// Refuses a file learnt on another circuit than `track` (a file without a track, written
    /// by hand or by an older tool, is accepted).
    /// The stations where one zpd segment ends and the next begins (the first segment's start,
    /// the lap's start line, is not one).
    pub fn boundaries(&self) -> Vec<f64> {
        self.segments.iter().skip(1).map(|s| s.start_s).collect()
    }

    /// The longest zpd segment (m) on a lap of `lap_length`.
    pub fn longest_segment(&self, lap_length: f64) -> f64 {
        self.segments
            .iter()
            .map(|s| s.length(lap_length))
            .fold(0.0, f64::max)
    }

    pub fn check_track(&self, source_name: &str, track: &TrackId) -> Result<(), SkillsError> {
        match &self.track {
            Some(t) if !t.matches(track) => Err(SkillsError {
                source_name: source_name.to_string(),
                problem: format!("learnt on {t}, but this is {track}"),
            }),
            _ => Ok(()),
        }
    }
}

impl SkillSegment {
    /// Its length along the lap (m), over the start line where it wraps.
    pub fn length(&self, lap_length: f64) -> f64 {
        (self.end_s - self.start_s).rem_euclid(lap_length)
    }

    fn contains(&self, s: f64) -> bool {
        if self.start_s <= self.end_s {
            (self.start_s..self.end_s).contains(&s)
        } else {
            s >= self.start_s || s < self.end_s
        }
    }

    /// p_{z,i} of eq. 3: how much this segment expresses channel `c`.
    pub fn p(&self, c: Channel) -> f64 {
        match c {
            Channel::Steer => self.p_steer,
            Channel::Throttle => self.p_throttle,
            Channel::Brake => self.p_brake,
        }
    }
}

/// One trial's path: track station and position per tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub s: Vec<f64>,
    pub points: Vec<Vec2>,
}

impl Trace {
    pub fn push(&mut self, s: f64, p: Vec2) {
        self.s.push(s);
        self.points.push(p);
    }
}

/// Mean score of the trials over a segment, if any reached it.
fn mean_score(seg: &SkillSegment, expert: &[Vec2], trials: &[Trace]) -> Option<f64> {
    let scores: Vec<f64> = trials
        .iter()
        .filter_map(|t| {
            let part: Vec<Vec2> =
                t.s.iter()
                    .zip(&t.points)
                    .filter(|(s, _)| seg.contains(**s))
                    .map(|(_, p)| *p)
                    .collect();
            dtw(&part, expert, None).map(|r| -r.normalized)
        })
        .collect();
    (!scores.is_empty()).then(|| scores.iter().sum::<f64>() / scores.len() as f64)
}

/// zpd per channel and its argmax (ties go to the first channel).
pub fn zpd(skills: &SkillsFile, assisted: &[Trace], unassisted: &[Trace]) -> SkillChoice {
    rank_channels(
        skills,
        &segment_gains(skills, Some(assisted), unassisted, 0.0),
    )
}

/// The paper's ablation: the tau_SA term replaced by the constant `constant`, so only the
/// unassisted trials rank the skills (`sum_i p_{z,i} (constant - score(tau_student, seg_i))`).
pub fn zpd_ablation(skills: &SkillsFile, unassisted: &[Trace], constant: f64) -> SkillChoice {
    rank_channels(skills, &segment_gains(skills, None, unassisted, constant))
}

/// Per segment, the bracket of eq. 3: `score(tau_SA) - score(tau_student)`, or with
/// `assisted = None` the ablation's `constant - score(tau_student)`. Rank them with
/// [`rank_channels`] and [`rank_skills`].
///
/// Segments a side never reached (a novice who leaves the track at the first hairpin reaches
/// two or three of eight), by this rule:
/// - reached with assistance but not by the student alone: the student's score there is the
///   worst (lowest) score the student has on any segment reached, since not getting there is
///   at least as bad as the worst segment driven; the gain counts;
/// - not reached with assistance (or by nobody): `None`, no evidence, left out of the ranking
///   (and counted by [`SegmentReach`]).
pub fn segment_gains(
    skills: &SkillsFile,
    assisted: Option<&[Trace]>,
    unassisted: &[Trace],
    constant: f64,
) -> Vec<Option<f64>> {
    let scored: Vec<(Option<f64>, Option<f64>)> = skills
        .segments
        .iter()
        .map(|seg| {
            let expert: Vec<Vec2> = seg.expert.iter().map(|p| Vec2::new(p[0], p[1])).collect();
            let sa = match assisted {
                Some(trials) => mean_score(seg, &expert, trials),
                None => Some(constant),
            };
            (sa, mean_score(seg, &expert, unassisted))
        })
        .collect();
    let worst_reached = scored
        .iter()
        .filter_map(|(_, student)| *student)
        .reduce(f64::min);
    scored
        .iter()
        .map(|&(sa, student)| Some(sa? - student.or(worst_reached)?))
        .collect()
}

/// How many segments each side reached, for the reports: eq. 3's rule for the others is in
/// [`segment_gains`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SegmentReach {
    pub segments: usize,
    /// Reached by the student's unassisted trials.
    pub alone: usize,
    /// Reached by the assisted trials.
    pub assisted: usize,
}

impl SegmentReach {
    pub fn of(skills: &SkillsFile, assisted: &[Trace], unassisted: &[Trace]) -> Self {
        let reached = |trials: &[Trace]| {
            skills
                .segments
                .iter()
                .filter(|seg| trials.iter().any(|t| t.s.iter().any(|s| seg.contains(*s))))
                .count()
        };
        SegmentReach {
            segments: skills.segments.len(),
            alone: reached(unassisted),
            assisted: reached(assisted),
        }
    }
}

/// zpd per channel from the segments' gains, weighted by `p_{z,i}`, and its argmax.
pub fn rank_channels(skills: &SkillsFile, gains: &[Option<f64>]) -> SkillChoice {
    let mut scores = [0.0; 3];
    for (seg, gain) in skills.segments.iter().zip(gains) {
        let Some(gain) = gain else { continue };
        for (k, c) in Channel::ALL.into_iter().enumerate() {
            scores[k] += seg.p(c) * gain;
        }
    }
    SkillChoice::from_scores(scores)
}

/// zpd over the segmentation's own skills (eq. 3 with `p_{z,i}` = 1 for the skill segment i
/// is labelled with, 0 otherwise; an unlabelled segment is its own skill, "segment N"),
/// ranked from the largest down (ties by name).
pub fn rank_skills(skills: &SkillsFile, gains: &[Option<f64>]) -> Vec<(String, f64)> {
    let mut by_skill: std::collections::BTreeMap<String, f64> = Default::default();
    for (i, (seg, gain)) in skills.segments.iter().zip(gains).enumerate() {
        let name = seg.skill.clone().unwrap_or_else(|| format!("segment {i}"));
        *by_skill.entry(name).or_default() += gain.unwrap_or(0.0);
    }
    let mut ranked: Vec<(String, f64)> = by_skill.into_iter().collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    ranked
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(start_s: f64, end_s: f64, p: [f64; 3], y: f64) -> SkillSegment {
        SkillSegment {
            start_s,
            end_s,
            p_steer: p[0],
            p_throttle: p[1],
            p_brake: p[2],
            expert: (0..=10).map(|i| [start_s + i as f64, y]).collect(),
            skill: None,
        }
    }

    fn trace(offset_first: f64, offset_second: f64) -> Trace {
        let mut t = Trace::default();
        for i in 0..=20 {
            let s = i as f64;
            let off = if s < 10.0 {
                offset_first
            } else {
                offset_second
            };
            t.push(s, Vec2::new(s, off));
        }
        t
    }

    #[test]
    fn assistance_that_helps_on_braking_segments_ranks_braking_first() {
        let skills = SkillsFile::new(vec![
            segment(0.0, 10.0, [1.0, 0.0, 0.0], 0.0),
            segment(10.0, 21.0, [0.0, 0.0, 1.0], 0.0),
        ]);
        // Assisted: 1 m off in the steering segment, on the line in the braking one.
        // Unassisted: 1 m off in the steering segment too, 3 m off in the braking one.
        let assisted = [trace(1.0, 0.0)];
        let unassisted = [trace(1.0, 3.0), trace(1.0, 3.0)];
        let c = zpd(&skills, &assisted, &unassisted);
        assert_eq!(c.skill, Channel::Brake);
        assert!(
            c.scores[0].abs() < 1e-12,
            "no gain on steering: {:?}",
            c.scores
        );
        assert!(c.scores[2] > 2.0, "{:?}", c.scores);
        assert_eq!(c.scores[1], 0.0);
    }

    #[test]
    fn the_ranking_over_the_segmentations_skills_sums_their_segments() {
        let mut skills = SkillsFile::new(vec![
            segment(0.0, 10.0, [1.0, 0.0, 0.0], 0.0),
            segment(10.0, 21.0, [0.0, 0.0, 1.0], 0.0),
        ]);
        let assisted = [trace(1.0, 0.0)];
        let unassisted = [trace(2.0, 3.0)];
        // Unlabelled: each segment is its own skill, the braking one gained most.
        let ranked = rank_skills(
            &skills,
            &segment_gains(&skills, Some(&assisted), &unassisted, 0.0),
        );
        assert_eq!(ranked[0].0, "segment 1");
        assert_eq!(ranked[1].0, "segment 0");
        assert!(ranked[0].1 > ranked[1].1 && ranked[1].1 > 0.0, "{ranked:?}");
        // Both labelled with one name: one skill with the sum of the two gains.
        for s in &mut skills.segments {
            s.skill = Some("Car handling".into());
        }
        let one = rank_skills(
            &skills,
            &segment_gains(&skills, Some(&assisted), &unassisted, 0.0),
        );
        assert_eq!(one.len(), 1);
        assert!((one[0].1 - (ranked[0].1 + ranked[1].1)).abs() < 1e-12);
        // Channels from the same gains: braking's probability carries segment 1's gain.
        let c = zpd(&skills, &assisted, &unassisted);
        assert!((c.scores[2] - ranked[0].1).abs() < 1e-12);
        // A labelled skills file round-trips; an unlabelled one stays without the field.
        let text = serde_json::to_string(&skills).unwrap();
        assert!(text.contains("\"skill\":\"Car handling\""));
        assert_eq!(SkillsFile::parse("t", &text).unwrap(), skills);
    }

    #[test]
    fn the_ablation_ranks_by_the_unassisted_trials_alone() {
        let skills = SkillsFile::new(vec![
            segment(0.0, 10.0, [1.0, 0.0, 0.0], 0.0),
            segment(10.0, 21.0, [0.0, 0.0, 1.0], 0.0),
        ]);
        // Unassisted: 3 m off on steering segments, 1 m on braking ones: steering is weakest.
        let c = zpd_ablation(&skills, &[trace(3.0, 1.0)], 0.0);
        assert_eq!(c.skill, Channel::Steer);
        assert!(c.scores[0] > c.scores[2]);
    }

    #[test]
    fn segments_nobody_reached_are_left_out_and_stations_wrap() {
        let wrap = segment(95.0, 5.0, [0.0, 1.0, 0.0], 0.0);
        assert!(wrap.contains(99.0) && wrap.contains(1.0) && !wrap.contains(50.0));
        let skills = SkillsFile::new(vec![segment(500.0, 510.0, [0.0, 1.0, 0.0], 0.0)]);
        let c = zpd(&skills, &[trace(0.0, 0.0)], &[trace(2.0, 2.0)]);
        assert_eq!(c.scores, [0.0; 3]);
    }

    #[test]
    fn a_segment_reached_only_with_assistance_scores_the_student_at_their_worst() {
        let skills = SkillsFile::new(vec![
            segment(0.0, 10.0, [1.0, 0.0, 0.0], 0.0),
            segment(10.0, 21.0, [0.0, 0.0, 1.0], 0.0),
        ]);
        // The student alone stops after the first segment (2 m off there); with assistance
        // the car reaches the braking segment, on the line.
        let mut alone = Trace::default();
        for i in 0..=9 {
            alone.push(i as f64, Vec2::new(i as f64, 2.0));
        }
        let assisted = [trace(2.0, 0.0)];
        let gains = segment_gains(&skills, Some(&assisted), &[alone.clone()], 0.0);
        // Segment 0: no gain; segment 1: the assisted score minus the student's worst (-2 m).
        assert!(gains[0].unwrap().abs() < 1e-9, "{gains:?}");
        assert!((gains[1].unwrap() - 2.0).abs() < 0.1, "{gains:?}");
        assert_eq!(
            zpd(&skills, &assisted, &[alone.clone()]).skill,
            Channel::Brake
        );
        assert_eq!(
            SegmentReach::of(&skills, &assisted, &[alone]),
            SegmentReach {
                segments: 2,
                alone: 1,
                assisted: 2
            }
        );
    }

    #[test]
    fn bad_skills_files_name_the_problem() {
        let ok = serde_json::to_string(&SkillsFile::new(vec![segment(
            0.0,
            10.0,
            [0.5, 0.25, 0.25],
            0.0,
        )]))
        .unwrap();
        assert!(SkillsFile::parse("s.json", &ok).is_ok());
        let e = SkillsFile::parse("s.json", &ok.replace("0.25", "0.3")).unwrap_err();
        assert!(e.to_string().contains("segment 0"), "{e}");
        let e = SkillsFile::parse("s.json", &ok.replace(SKILLS_FORMAT, "other/9")).unwrap_err();
        assert!(e.to_string().contains("format"), "{e}");
        let e = SkillsFile::parse("s.json", "{").unwrap_err();
        assert!(e.to_string().starts_with("skills file s.json"), "{e}");
    }
}
