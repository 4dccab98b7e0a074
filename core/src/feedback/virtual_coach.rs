//! A virtual driving coach: it watches the student tick by tick against the expert at the same
//! station and speaks when a mistake has lasted a moment, like a coach in the passenger seat.
//! It is noisy on purpose, at seeded rates, as the study's human feedback was: it says the same
//! thing in different words, sometimes names the wrong mistake, sometimes says nothing, and
//! now and then encourages.
//!
//! Mistakes (first match wins, checked in this order):
//! - braking late: the expert brakes here and the student brakes less than half as hard while
//!   more than 1 m/s faster;
//! - braking early: the student brakes where the expert does not, more than 1 m/s slower;
//! - off the line: more than `line_tolerance` m from the expert's lateral offset;
//! - too much steering: the wheel turned more than 1.5 times and `steer_tolerance` beyond the
//!   expert's; too little: less than half the expert's where the expert steers more than the
//!   tolerance;
//! - hesitant throttle: the expert is on the throttle (> 0.7), the student barely (< 0.35)
//!   and not braking.
//!
//! Encouragement comes after `praise_after` s without a mistake.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::phrases::phrases;
use super::reference::ExpertReference;
use super::{Category, Utterance};
use crate::control::Controls;

/// How the coach speaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoachParams {
    /// Seconds per observed tick.
    pub period: f64,
    /// A mistake must last this long (s) before the coach says something.
    pub min_duration: f64,
    /// Silence after speaking (s).
    pub cooldown: f64,
    /// Encouragement after this long without a mistake (s).
    pub praise_after: f64,
    /// The chance that a mistake the coach would comment on passes without a word.
    pub miss_rate: f64,
    /// The chance that the coach names another mistake than the one it saw.
    pub misattribution_rate: f64,
    pub line_tolerance: f64,
    pub steer_tolerance: f64,
}

impl Default for CoachParams {
    fn default() -> Self {
        CoachParams {
            period: crate::vehicle::CONTROL_PERIOD,
            min_duration: 0.5,
            cooldown: 3.0,
            praise_after: 8.0,
            miss_rate: 0.2,
            misattribution_rate: 0.1,
            line_tolerance: 1.5,
            steer_tolerance: 0.03,
        }
    }
}

/// One observed tick of the student.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observed {
    pub tick: u64,
    pub trial: u32,
    pub s: f64,
    pub d: f64,
    pub x: f64,
    pub y: f64,
    pub speed: f64,
    pub controls: Controls,
}

/// The coach's judgement of one tick, before persistence and noise. The expert's commands
/// are small numbers on this car (braking peaks near 0.27, the wheel mostly within 0.06), so
/// the tests are relative to the expert's own.
pub fn mistake(
    reference: &ExpertReference,
    params: &CoachParams,
    o: &Observed,
) -> Option<Category> {
    let e = reference.at(o.s);
    let c = o.controls;
    if e.brake > 0.05 && c.brake < 0.5 * e.brake && o.speed > e.speed + 1.0 {
        return Some(Category::BrakingLate);
    }
    if c.brake > 0.05 && e.brake < 0.01 && o.speed < e.speed - 1.0 {
        return Some(Category::BrakingEarly);
    }
    if (o.d - e.d).abs() > params.line_tolerance {
        return Some(Category::OffTheLine);
    }
    let (cs, es) = (c.steer.abs(), e.steer.abs());
    if cs > es + params.steer_tolerance && cs > 1.5 * es {
        return Some(Category::TooMuchSteering);
    }
    if es > params.steer_tolerance && cs < 0.5 * es {
        return Some(Category::TooLittleSteering);
    }
    if e.throttle > 0.7 && c.throttle < 0.35 && c.brake < 0.02 {
        return Some(Category::HesitantThrottle);
    }
    None
}

/// The coach for one participant's session.
#[derive(Debug, Clone)]
pub struct VirtualCoach {
    reference: ExpertReference,
    params: CoachParams,
    rng: ChaCha8Rng,
    /// The mistake being watched and since which tick.
    current: Option<(Category, u64)>,
    /// Whether the current mistake was already dealt with (spoken about or let pass).
    handled: bool,
    last_spoken: Option<u64>,
    clean_since: Option<u64>,
    trial: Option<u32>,
}

impl VirtualCoach {
    pub fn new(reference: ExpertReference, params: CoachParams, seed: u64) -> Self {
        VirtualCoach {
            reference,
            params,
            rng: ChaCha8Rng::seed_from_u64(seed),
            current: None,
            handled: false,
            last_spoken: None,
            clean_since: None,
            trial: None,
        }
    }

    fn ticks(&self, seconds: f64) -> u64 {
        (seconds / self.params.period).round() as u64
    }

    /// Watches one tick; returns what the coach says at it, if anything.
    pub fn observe(&mut self, o: &Observed) -> Option<Utterance> {
        if self.trial != Some(o.trial) {
            // A new trial: nothing carries over but the random stream.
            self.trial = Some(o.trial);
            self.current = None;
            self.handled = false;
            self.last_spoken = None;
            self.clean_since = Some(o.tick);
        }
        let quiet = self
            .last_spoken
            .is_none_or(|t| o.tick >= t + self.ticks(self.params.cooldown));
        match mistake(&self.reference, &self.params, o) {
            Some(m) => {
                self.clean_since = None;
                if self.current.map(|c| c.0) != Some(m) {
                    self.current = Some((m, o.tick));
                    self.handled = false;
                }
                let since = self.current.map_or(o.tick, |c| c.1);
                let lasted = o.tick + 1 - since >= self.ticks(self.params.min_duration).max(1);
                if lasted && quiet && !self.handled {
                    self.handled = true;
                    if self.rng.random_bool(self.params.miss_rate) {
                        return None;
                    }
                    return Some(self.say(o, m));
                }
                None
            }
            None => {
                self.current = None;
                let since = *self.clean_since.get_or_insert(o.tick);
                if quiet && o.tick >= since + self.ticks(self.params.praise_after) {
                    self.clean_since = Some(o.tick);
                    return Some(self.say(o, Category::Encouragement));
                }
                None
            }
        }
    }

    fn say(&mut self, o: &Observed, category: Category) -> Utterance {
        self.last_spoken = Some(o.tick);
        let said = if category != Category::Encouragement
            && self.rng.random_bool(self.params.misattribution_rate)
        {
            let others: Vec<Category> = Category::ALL
                .into_iter()
                .filter(|c| *c != category && *c != Category::Encouragement)
                .collect();
            others[self.rng.random_range(0..others.len())]
        } else {
            category
        };
        let options = phrases(said);
        let text = options[self.rng.random_range(0..options.len())].to_string();
        Utterance {
            tick: o.tick,
            trial: o.trial,
            s: o.s,
            x: o.x,
            y: o.y,
            category,
            said,
            text,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expert::RacePlan;
    use crate::expert::demonstrations;
    use crate::track::Track;
    use crate::vehicle::VehicleParams;
    use std::sync::Arc;

    fn world() -> (ExpertReference, Vec<crate::runner::TrialResult>) {
        let track = Track::default_circuit();
        let car = VehicleParams::default();
        let plan = Arc::new(RacePlan::compute(&track, &car));
        let laps = demonstrations::record(&track, &car, plan, 1, 3);
        (
            ExpertReference::from_lap(&laps[0].trajectory, track.length()),
            laps,
        )
    }

    fn observed(t: &crate::runner::Trajectory, i: usize, controls: Controls) -> Observed {
        Observed {
            tick: t.tick[i],
            trial: 0,
            s: t.s[i],
            d: t.d[i],
            x: t.x[i],
            y: t.y[i],
            speed: t.speed[i],
            controls,
        }
    }

    #[test]
    fn the_expert_itself_is_mostly_praised_and_a_mistake_is_named() {
        let (reference, laps) = world();
        let lap = &laps[0].trajectory;
        let params = CoachParams {
            miss_rate: 0.0,
            misattribution_rate: 0.0,
            ..CoachParams::default()
        };
        let mut coach = VirtualCoach::new(reference.clone(), params, 1);
        let said: Vec<Utterance> = (0..lap.len())
            .filter_map(|i| coach.observe(&observed(lap, i, lap.applied.get(i))))
            .collect();
        let praise = said
            .iter()
            .filter(|u| u.category == Category::Encouragement)
            .count();
        assert!(praise * 2 > said.len(), "the expert is praised: {said:?}");
        // The same lap with the wheel held straight: too little steering in the corners.
        let mut coach = VirtualCoach::new(reference, params, 1);
        let said: Vec<Utterance> = (0..lap.len())
            .filter_map(|i| {
                let mut c = lap.applied.get(i);
                c.steer = 0.0;
                coach.observe(&observed(lap, i, c))
            })
            .collect();
        assert!(
            said.iter()
                .filter(|u| u.category == Category::TooLittleSteering)
                .count()
                >= 3,
            "{said:?}"
        );
        for u in &said {
            assert!(phrases(u.said).contains(&u.text.as_str()));
            assert_eq!(u.said, u.category, "no misattribution at rate 0");
        }
        // Utterances are at least the cooldown apart.
        for w in said.windows(2) {
            assert!(
                w[1].tick - w[0].tick >= 60,
                "{} then {}",
                w[0].tick,
                w[1].tick
            );
        }
    }

    #[test]
    fn noise_happens_at_its_seeded_rates_and_the_seed_fixes_everything() {
        let (reference, laps) = world();
        let lap = &laps[0].trajectory;
        let params = CoachParams {
            miss_rate: 0.3,
            misattribution_rate: 0.3,
            cooldown: 1.0,
            ..CoachParams::default()
        };
        // Late on the brakes everywhere: full throttle, no brake, the whole lap, ten times.
        let run_with = |params: CoachParams, seed: u64| {
            let mut coach = VirtualCoach::new(reference.clone(), params, seed);
            let mut said = Vec::new();
            for trial in 0..10 {
                for i in 0..lap.len() {
                    let mut o = observed(
                        lap,
                        i,
                        Controls {
                            steer: lap.applied.steer[i],
                            throttle: 1.0,
                            brake: 0.0,
                        },
                    );
                    o.trial = trial;
                    o.speed += 5.0;
                    said.extend(coach.observe(&o));
                }
            }
            said
        };
        let run = |seed: u64| run_with(params, seed);
        let said = run(4);
        let mistakes: Vec<&Utterance> = said
            .iter()
            .filter(|u| u.category != Category::Encouragement)
            .collect();
        assert!(mistakes.len() > 30, "{}", mistakes.len());
        let wrong =
            mistakes.iter().filter(|u| u.said != u.category).count() as f64 / mistakes.len() as f64;
        assert!((0.15..0.45).contains(&wrong), "misattributed {wrong}");
        let words: std::collections::BTreeSet<&str> =
            mistakes.iter().map(|u| u.text.as_str()).collect();
        assert!(words.len() >= 4, "synonyms used: {words:?}");
        assert_eq!(run(4), said);
        assert_ne!(run(5), said);
        // Misses: the same mistakes without the miss rate are commented on more often, by
        // about 1 / (1 - 0.3).
        let mut always = params;
        always.miss_rate = 0.0;
        let all = run_with(always, 4)
            .iter()
            .filter(|u| u.category != Category::Encouragement)
            .count();
        let kept = mistakes.len() as f64 / all as f64;
        assert!(
            (0.55..0.85).contains(&kept),
            "commented {kept} of the mistakes"
        );
    }
}
