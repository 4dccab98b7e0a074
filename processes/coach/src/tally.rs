//! What a trial's end reports of how far the driver got. A practice trial is several runs,
//! each put back at the start, so its "how far" is the best run's, not the last state's (the
//! last run may have just begun: a 31.6 % run followed by a reset read as "best 4.2 %").

use zcoach_schemas::SimState;

/// The states of the trial being driven, reduced to what its end reports.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrialTally {
    /// The furthest any run of the trial reached (fraction of the lap).
    best_progress: f64,
    /// Lane invasions of the runs before the current one (each run starts a new count).
    earlier_runs_invasions: u32,
    last: Option<SimState>,
}

impl TrialTally {
    /// Takes one state of the trial.
    pub fn state(&mut self, s: &SimState) {
        self.best_progress = self.best_progress.max(s.progress);
        if let Some(last) = self.last.filter(|l| l.run != s.run) {
            self.earlier_runs_invasions += last.lane_invasions;
        }
        self.last = Some(*s);
    }

    /// How far the trial got: the best run's progress in practice, the last state's in a
    /// trial of one run (where the car may also have gone backwards before the end).
    pub fn progress(&self, practice: bool) -> Option<f64> {
        let last = self.last?;
        Some(if practice {
            self.best_progress
        } else {
            last.progress
        })
    }

    /// The newest state's tick (0 before the first).
    pub fn last_tick(&self) -> u64 {
        self.last.map_or(0, |s| s.tick)
    }

    /// Lane invasions over the whole trial, every run's.
    pub fn lane_invasions(&self) -> Option<u32> {
        self.last
            .map(|s| self.earlier_runs_invasions + s.lane_invasions)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(run: u32, progress: f64, invasions: u32) -> SimState {
        let mut s: SimState = bytemuck::Zeroable::zeroed();
        s.run = run;
        s.progress = progress;
        s.lane_invasions = invasions;
        s
    }

    #[test]
    fn practice_reports_the_best_run_not_the_last() {
        let mut t = TrialTally::default();
        assert_eq!(t.progress(true), None, "no state, nothing to report");
        for (p, n) in [(0.05, 0), (0.2, 1), (0.316, 2)] {
            t.state(&state(1, p, n));
        }
        // Put back at the start: the last run has just begun, its count anew.
        for (p, n) in [(0.0, 0), (0.042, 1)] {
            t.state(&state(2, p, n));
        }
        assert_eq!(t.progress(true), Some(0.316));
        assert_eq!(t.progress(false), Some(0.042), "one run: where it ended");
        assert_eq!(t.lane_invasions(), Some(3), "both runs' invasions");
    }
}
