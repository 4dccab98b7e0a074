//! The coach's channel score recomputed from a recording: the ticks of stages 1-3 read back
//! (each `sim/state` joined by tick with the student's and the agent's command, as the coach
//! process joins them live, `zcoach_runtime::convert::coach_tick`) and ranked by core's eq. 3 by
//! channel and its ablation against the same reference cohort the coach built.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

use zcoach_core::protocol::channel_score::{
    ChannelReference, TrialTicks, zpd_by_channel, zpd_by_channel_ablation,
};
use zcoach_core::protocol::{Protocol, StageTicks, StudyConfig};
use zcoach_core::vehicle::VehicleParams;
use zcoach_recording::Recording;
use zcoach_runtime::convert::{channel_code, coach_tick};

use crate::recording::World;

/// The ticks the coach saw in the trials that inform the choice.
pub fn stage_ticks(rec: &Recording, protocol: &Protocol, period: f64) -> StageTicks {
    let students: HashMap<u64, _> = rec.students.iter().map(|s| (s.tick, s)).collect();
    let agents: HashMap<u64, _> = rec.agents.iter().map(|a| (a.tick, a)).collect();
    let mut trials: BTreeMap<u32, TrialTicks> = BTreeMap::new();
    for state in rec
        .states
        .iter()
        .filter(|s| protocol.informs_skill(s.trial))
    {
        if let (Some(s), Some(a)) = (students.get(&state.tick), agents.get(&state.tick)) {
            trials
                .entry(state.trial)
                .or_default()
                .push(coach_tick(state, s, a, period));
        }
    }
    StageTicks::of(protocol, trials.iter().map(|(k, v)| (*k, v)))
}

/// A study's reference: (track source, seed, time limit bits, period bits).
type ReferenceKey = (String, u64, u64, u64);

thread_local! {
    /// Reference cohorts already simulated, by (track, seed, time limit, period): a study's
    /// recordings share one, and it takes longer than reading a recording.
    static REFERENCES: RefCell<HashMap<ReferenceKey, Rc<ChannelReference>>> =
        RefCell::new(HashMap::new());
}

/// The channel score's reference for a study on `world`, as the coach process builds it.
pub(crate) fn reference(world: &World, config: &StudyConfig) -> Rc<ChannelReference> {
    let key = (
        world.track.source().to_string(),
        config.seed,
        config.time_limit.to_bits(),
        world.period.to_bits(),
    );
    if let Some(r) = REFERENCES.with(|c| c.borrow().get(&key).cloned()) {
        return r;
    }
    let car = VehicleParams {
        control_period: world.period,
        ..VehicleParams::default()
    };
    let plan = std::sync::Arc::new(zcoach_core::expert::RacePlan::compute(&world.track, &car));
    let r = Rc::new(zcoach_core::session::channel_reference(
        &world.track,
        &car,
        plan,
        config,
    ));
    REFERENCES.with(|c| c.borrow_mut().insert(key, r.clone()));
    r
}

/// Eq. 3 by channel and its ablation (channel codes) for a recording whose stages 1-3 both
/// have ticks; `None` otherwise.
pub fn channel_choices(
    rec: &Recording,
    world: &World,
    config: &StudyConfig,
    participant: &str,
) -> Option<(u8, u8)> {
    let protocol = Protocol::new(config, participant).ok()?;
    let seen = stage_ticks(rec, &protocol, world.period);
    if seen.assisted.is_empty() || seen.unassisted.is_empty() {
        return None;
    }
    let mut r = reference(world, config);
    // The norms the coach used, when the session had a lab's own (its attachment).
    if let Some(norms) = rec
        .attachment_text("norms.json")
        .and_then(|t| zcoach_core::protocol::norms::NormsFile::parse(&t).ok())
    {
        let mut own = (*r).clone();
        own.norms = norms.norms();
        r = Rc::new(own);
    }
    let full = zpd_by_channel(&r, seen.assisted_alphas, &seen.assisted, &seen.unassisted);
    let ablation = zpd_by_channel_ablation(&r, &seen.unassisted);
    Some((channel_code(full.skill), channel_code(ablation.skill)))
}
