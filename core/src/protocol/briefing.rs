//! What a person at the wheel is told before and after each trial, in plain words: the
//! stage's purpose, the assistance ("the car steers, brakes and accelerates with you"), the
//! time, and after the trial how it went. The words come from an instructions file (TOML,
//! one per language; `config/instructions/en.toml` is the default, embedded here) so that a
//! lab can change or translate them; the protocol only picks which sentence to say.

use super::{Stage, TrialPlan};
use crate::blend::Mode;
use crate::control::Channel;
use serde::Deserialize;

/// The default instructions (English).
pub const DEFAULT_INSTRUCTIONS: &str = include_str!("../../../config/instructions/en.toml");

/// An instructions file: every sentence the participant may be told.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instructions {
    pub language: String,
    pub stage1: String,
    pub stage2: String,
    pub stage3: String,
    pub stage4: String,
    pub stage5: String,
    pub alone: String,
    pub strong: String,
    pub weak: String,
    pub practise_steer: String,
    pub practise_throttle: String,
    pub practise_brake: String,
    pub practise_alone: String,
    pub lap_limit: String,
    pub practice_time: String,
    pub ready: String,
    pub go: String,
    pub lap_done: String,
    pub not_done: String,
    pub practice_done: String,
    pub invasions: String,
    pub most_time: String,
    pub thanks: String,
    pub minutes: String,
    pub minute: String,
    pub seconds: String,
}

impl Default for Instructions {
    fn default() -> Self {
        Self::parse(DEFAULT_INSTRUCTIONS).expect("the shipped instructions parse")
    }
}

/// How a trial went, as its end reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub practice: bool,
    /// The lap time of a completed lap (s).
    pub lap_time: Option<f64>,
    /// How far the trial got (the best run's in practice), a fraction of the lap.
    pub progress: f64,
    pub lane_invasions: u32,
    /// The corner where most time went against the expert, as the corner sentence
    /// (`T4: brakes 12 m early: +0.8 s`), where one lost time.
    pub corner: Option<String>,
}

impl Instructions {
    /// Reads an instructions file's text; the error names the field or line.
    pub fn parse(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }

    /// What the driver is told before `plan`: the stage's purpose before its first trial, the
    /// assistance, the time, and how to start.
    pub fn before(&self, plan: &TrialPlan) -> Vec<String> {
        let mut lines = Vec::new();
        if plan.stage_trial == 0 {
            lines.push(self.stage(plan.stage).to_string());
        }
        lines.push(self.assistance(plan.mode).to_string());
        let time = self.duration(plan.time_limit);
        let timing = if plan.practice {
            &self.practice_time
        } else {
            &self.lap_limit
        };
        lines.push(timing.replace("{time}", &time));
        lines.push(self.ready.clone());
        lines
    }

    /// What the driver is told after a trial.
    pub fn after(&self, result: &TrialResult) -> Vec<String> {
        let percent = format!("{:.0} %", 100.0 * result.progress.clamp(0.0, 1.0));
        let how = match (result.practice, result.lap_time) {
            (true, _) => self.practice_done.replace("{percent}", &percent),
            (false, Some(t)) => self.lap_done.replace("{time}", &lap_time(t)),
            (false, None) => self.not_done.replace("{percent}", &percent),
        };
        let invasions = self
            .invasions
            .replace("{count}", &result.lane_invasions.to_string());
        let mut lines = vec![how, invasions];
        if let Some(c) = &result.corner {
            lines.push(self.most_time.replace("{corner}", c));
        }
        lines
    }

    fn stage(&self, stage: Stage) -> &str {
        match stage {
            Stage::Baseline => &self.stage1,
            Stage::Assisted => &self.stage2,
            Stage::Unassisted => &self.stage3,
            Stage::Practice => &self.stage4,
            Stage::Evaluation => &self.stage5,
        }
    }

    /// The assistance of a trial in the driver's words.
    pub fn assistance(&self, mode: Mode) -> &str {
        match mode {
            Mode::Baseline => &self.alone,
            Mode::StrongSa => &self.strong,
            Mode::WeakSa | Mode::Custom(_) => &self.weak,
            Mode::SkillSa(Channel::Steer) => &self.practise_steer,
            Mode::SkillSa(Channel::Throttle) => &self.practise_throttle,
            Mode::SkillSa(Channel::Brake) => &self.practise_brake,
            Mode::SelfPractice => &self.practise_alone,
        }
    }

    /// `seconds` in words: "3 minutes", "1 minute", "90 seconds".
    pub fn duration(&self, seconds: f64) -> String {
        let s = seconds.round().max(0.0) as u64;
        match (s / 60, s % 60) {
            (1, 0) => self.minute.clone(),
            (m, 0) => self.minutes.replace("{n}", &m.to_string()),
            _ => self.seconds.replace("{n}", &s.to_string()),
        }
    }
}

/// A lap time as drivers read it: `1:44.2`, or `58.3 s` under a minute.
pub fn lap_time(seconds: f64) -> String {
    if seconds < 60.0 {
        return format!("{seconds:.1} s");
    }
    let m = (seconds / 60.0).floor();
    format!("{m:.0}:{:04.1}", seconds - 60.0 * m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(stage: Stage, stage_trial: u32, mode: Mode, practice: bool) -> TrialPlan {
        TrialPlan {
            trial: 0,
            stage,
            stage_trial,
            mode,
            time_limit: if practice { 300.0 } else { 180.0 },
            practice,
        }
    }

    #[test]
    fn the_driver_hears_the_stage_the_assistance_and_the_time() {
        let i = Instructions::default();
        let first = i.before(&plan(Stage::Assisted, 0, Mode::StrongSa, false));
        assert_eq!(
            first,
            [
                i.stage2.as_str(),
                "The car steers, brakes and accelerates with you.",
                "Drive one lap. You have 3 minutes.",
                i.ready.as_str(),
            ]
        );
        let second = i.before(&plan(Stage::Assisted, 1, Mode::StrongSa, false));
        assert_eq!(
            second.len(),
            3,
            "the stage's purpose once, before its first trial"
        );
        let brake = i.before(&plan(
            Stage::Practice,
            0,
            Mode::SkillSa(Channel::Brake),
            true,
        ));
        assert!(
            brake
                .contains(&"Practise your braking: the car steers and accelerates for you.".into())
        );
        assert!(brake[2].starts_with("You have 5 minutes."), "{brake:?}");
        assert_eq!(i.duration(60.0), "1 minute");
        assert_eq!(i.duration(45.0), "45 seconds");
        assert_eq!(i.duration(90.0), "90 seconds");
    }

    #[test]
    fn the_result_says_the_lap_time_or_how_far() {
        let i = Instructions::default();
        let lap = TrialResult {
            practice: false,
            lap_time: Some(104.23),
            progress: 1.0,
            lane_invasions: 3,
            corner: None,
        };
        assert_eq!(i.after(&lap), ["Lap done in 1:44.2.", "Lane invasions: 3."]);
        let cornered = TrialResult {
            corner: Some("T4: brakes 12 m early: +0.8 s".into()),
            ..lap.clone()
        };
        assert_eq!(
            i.after(&cornered)[2],
            "Most time went at T4: brakes 12 m early: +0.8 s."
        );
        let short = TrialResult {
            lap_time: None,
            progress: 0.316,
            ..lap
        };
        assert_eq!(i.after(&short)[0], "You drove 32 % of the lap.");
        let practice = TrialResult {
            practice: true,
            ..short.clone()
        };
        assert_eq!(
            i.after(&practice)[0],
            "Practice over: your best run reached 32 % of the lap."
        );
        assert_eq!(lap_time(58.31), "58.3 s");
        assert_eq!(lap_time(60.04), "1:00.0");
    }

    #[test]
    fn a_lab_file_missing_a_sentence_or_with_a_stray_one_is_refused_by_name() {
        let missing = DEFAULT_INSTRUCTIONS.replace("thanks = ", "# thanks = ");
        let err = Instructions::parse(&missing).unwrap_err();
        assert!(err.contains("thanks"), "{err}");
        let stray = format!("{DEFAULT_INSTRUCTIONS}\nstage6 = \"x\"\n");
        let err = Instructions::parse(&stray).unwrap_err();
        assert!(err.contains("stage6"), "{err}");
    }
}
