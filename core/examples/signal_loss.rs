//! Where the coach's signal is lost (issue 23): why eq. 3 by channel finds the weakest channel
//! for about two students in three and not for the 80 % asked.
//!
//! A hundred novices (a population no study draws from) each drive one unassisted and one StrongSA
//! trial, then the same again (the same student, the noise running on: a retest), and, for each
//! channel, the same student with the other two channels made expert's (the channel's faults
//! alone). Printed, for each of the coach's six measures (`protocol::channel_score`), its rank
//! correlation with its own channel's deficit (1 - proficiency):
//!
//! - over the novices as they are (what the coach gets);
//! - retest: with itself on the second pair of trials (how much is trial-to-trial noise, which
//!   more trials would average away);
//! - the channel's faults alone (what the other channels' faults take away), over everyone and
//!   within each temperament (what the direction of the faults takes away);
//!
//! then three probe trials per novice, one SkillSA(z) trial per channel (the agent at 0.8 on the
//! other two, the student alone on z: a diagnostic the paper's protocol does not have), each
//! read by z's measure of what it cost: steering the line, throttle the speed held back, braking
//! the share of time lost against the expert's lap;
//!
//! then the agreement with the weakest channel that the measures as they are, their retest, the
//! measures of each channel's faults alone, and the coach's assisted steering with the two
//! pedal probes would give (percentiles within the novices, StrongSA's 0.8 on the assisted
//! term), each also counted as right when the chosen channel's proficiency is within 0.05 of the
//! lowest (a coach as good as right); and the ceiling the population itself sets: how often the
//! second-weakest channel is within 0.05 of the weakest (proficiencies are Beta(1, 4), so the
//! weakest channel is often a fine distinction), and, for a measure that equals the deficit
//! plus Gaussian noise at several noise levels, its rank correlation with the deficit and the
//! agreement of the largest of three such (20,000 novices).
//!
//! `cargo run --release -p zcoach-core --example signal_loss [TRACK.xodr [TIME_LIMIT]]`
//! (default: the embedded Z-Park, 180 s).

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;
use zcoach_core::analysis::stats::spearman;
use zcoach_core::blend::{Blend, Mode};
use zcoach_core::control::Channel;
use zcoach_core::corners::LapTrace;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::drivers::student::{Population, Proficiency, StudentProfile};
use zcoach_core::expert::RacePlan;
use zcoach_core::protocol::StudyConfig;
use zcoach_core::protocol::channel_score::{
    ChannelReference, TrialTicks, alone_measures, assisted_measures, percentile,
};
use zcoach_core::runner::{Assist, TrialConfig, run_trial};
use zcoach_core::session::{agent, channel_reference, expert_demonstrations};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

const NOVICES: usize = 100;
const NOVICE_SEED: u64 = 23;
const CEILING_NOVICES: usize = 20_000;
const STRONG_SA: f64 = 0.8;
const LABELS: [&str; 6] = [
    "assisted steer",
    "assisted throttle",
    "assisted brake",
    "alone steer",
    "alone throttle",
    "alone brake",
];

/// What the example drives with.
struct World {
    track: Track,
    car: VehicleParams,
    plan: Arc<RacePlan>,
    reference: ChannelReference,
    demos: Vec<zcoach_core::agent::Demonstration>,
    config: StudyConfig,
    trial: TrialConfig,
}

impl World {
    /// One unassisted and one StrongSA trial of `pilot` (in that order, its noise running on):
    /// the six measures, assisted (steer, throttle, brake) then alone.
    fn measures(&self, pilot: &mut Pilot) -> [f64; 6] {
        let r = run_trial(&self.track, &self.car, pilot, None, &self.trial, |_| {});
        let lap = LapTrace::from_trajectory(&r.trajectory, self.track.length());
        let alone = alone_measures(&lap, &self.reference);
        let r = self.assisted(pilot, Mode::StrongSa);
        let with = assisted_measures(&TrialTicks::from_trajectory(&r.trajectory));
        [with[0], with[1], with[2], alone[0], alone[1], alone[2]]
    }

    /// One trial of `pilot` with the agent blended in by `mode`.
    fn assisted(&self, pilot: &mut Pilot, mode: Mode) -> zcoach_core::runner::TrialResult {
        let mut agent = agent(self.demos.clone(), self.car.control_period);
        let assist = Assist {
            agent: &mut agent,
            blend: Blend::new(mode),
        };
        run_trial(
            &self.track,
            &self.car,
            pilot,
            Some(assist),
            &self.trial,
            |_| {},
        )
    }

    /// One SkillSA(z) probe trial per channel z: z's measure of what it cost alone (steering
    /// the line, throttle the speed held back, braking the share of time lost).
    fn probes(&self, pilot: &mut Pilot) -> [f64; 3] {
        std::array::from_fn(|z| {
            let r = self.assisted(pilot, Mode::SkillSa(Channel::ALL[z]));
            let lap = LapTrace::from_trajectory(&r.trajectory, self.track.length());
            match z {
                2 => self.time_lost(&lap),
                _ => alone_measures(&lap, &self.reference)[z],
            }
        })
    }

    /// The share of time lost against the expert's lap where the lap ended, plus one for a lap
    /// that ended before half distance (off the track or out of time).
    fn time_lost(&self, lap: &LapTrace) -> f64 {
        let expert = &self.reference.expert;
        let lost = lap
            .samples()
            .last()
            .and_then(|l| {
                let e = expert.time_at(l.dist)?;
                Some((l.time - e) / e.max(1.0))
            })
            .unwrap_or(1.0);
        let short = lap.covered() < 0.5 * self.track.length();
        lost + if short { 1.0 } else { 0.0 }
    }

    fn pilot(&self, profile: &StudentProfile) -> Pilot {
        Pilot::new(
            self.plan.clone(),
            self.car.clone(),
            profile.errors(),
            profile.seed,
        )
    }
}

/// One novice as measured.
struct Row {
    timid: bool,
    novice: [f64; 6],
    retest: [f64; 6],
    /// Each measure with only its own channel's faults (the others expert).
    own_only: [f64; 6],
    /// The probe trials' measures (steer, throttle, brake).
    probes: [f64; 3],
    /// The truth (steer, throttle, brake), which only the simulator knows.
    proficiency: [f64; 3],
}

impl Row {
    /// Channel z's deficit, 1 - proficiency: what a measure of z should follow.
    fn deficit(&self, z: usize) -> f64 {
        1.0 - self.proficiency[z]
    }

    fn weakest(&self) -> usize {
        argmin(&self.proficiency)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (track, limit) = common::track_and_limit()?;
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(&track, &car));
    let config = StudyConfig {
        time_limit: limit,
        ..StudyConfig::default()
    };
    let reference = channel_reference(&track, &car, plan.clone(), &config);
    let demos = expert_demonstrations(&track, &car, plan.clone(), config.seed);
    let world = World {
        demos,
        trial: TrialConfig {
            time_limit: limit,
            ..TrialConfig::default()
        },
        track,
        car,
        plan,
        reference,
        config,
    };
    let rows: Vec<Row> = Population::novices(NOVICE_SEED, NOVICES)
        .iter()
        .map(|profile| row(&world, profile))
        .collect();
    println!(
        "{} ({} s trials, study seed {}): {NOVICES} novices",
        world.track.id(),
        limit,
        world.config.seed
    );
    print_correlations(&rows);
    print_agreement(&rows);
    print_ceiling();
    Ok(())
}

fn row(world: &World, profile: &StudentProfile) -> Row {
    let mut pilot = world.pilot(profile);
    let novice = world.measures(&mut pilot);
    let retest = world.measures(&mut pilot);
    let probes = world.probes(&mut pilot);
    let proficiency = profile.proficiency.to_array();
    let mut own_only = [0.0; 6];
    for z in 0..3 {
        let mut keep = [1.0; 3];
        keep[z] = proficiency[z];
        let alone = StudentProfile {
            proficiency: Proficiency::from_array(keep),
            ..*profile
        };
        let m = world.measures(&mut world.pilot(&alone));
        (own_only[z], own_only[z + 3]) = (m[z], m[z + 3]);
    }
    Row {
        timid: profile.aggression < 0.0,
        novice,
        retest,
        own_only,
        probes,
        proficiency,
    }
}

fn rho(rows: &[&Row], x: impl Fn(&Row) -> f64, y: impl Fn(&Row) -> f64) -> f64 {
    let xs: Vec<f64> = rows.iter().map(|r| x(r)).collect();
    let ys: Vec<f64> = rows.iter().map(|r| y(r)).collect();
    spearman(&xs, &ys).unwrap_or(f64::NAN)
}

fn print_correlations(rows: &[Row]) {
    let all: Vec<&Row> = rows.iter().collect();
    let timid: Vec<&Row> = rows.iter().filter(|r| r.timid).collect();
    let bold: Vec<&Row> = rows.iter().filter(|r| !r.timid).collect();
    println!(
        "rank correlation with the own channel's deficit ({} timid, {} aggressive)",
        timid.len(),
        bold.len()
    );
    println!(
        "measure                  novices  retest  own faults alone  alone, timid  alone, aggressive"
    );
    for (m, label) in LABELS.iter().enumerate() {
        let own = |r: &Row| r.deficit(m % 3);
        println!(
            "{label:<24} {:+7.2} {:+7.2} {:+17.2} {:+13.2} {:+18.2}",
            rho(&all, |r| r.novice[m], own),
            rho(&all, |r| r.novice[m], |r| r.retest[m]),
            rho(&all, |r| r.own_only[m], own),
            rho(&timid, |r| r.own_only[m], own),
            rho(&bold, |r| r.own_only[m], own),
        );
    }
    println!("probe trial (SkillSA on the channel)  novices  timid  aggressive");
    for (z, label) in [
        "steer: the line",
        "throttle: speed held back",
        "brake: time lost",
    ]
    .iter()
    .enumerate()
    {
        let own = |r: &Row| r.deficit(z);
        println!(
            "{label:<36} {:+7.2} {:+6.2} {:+11.2}",
            rho(&all, |r| r.probes[z], own),
            rho(&timid, |r| r.probes[z], own),
            rho(&bold, |r| r.probes[z], own),
        );
    }
}

/// Within this of the lowest proficiency a chosen channel counts as near the weakest.
const NEAR: f64 = 0.05;

/// The shares of `rows` whose largest `sum_k weights[k] percentile(measure k)` (measure k of
/// channel k % 3, percentiles within the rows) is the weakest channel, and is a channel within
/// [`NEAR`] of the lowest proficiency.
fn agreement(rows: &[Row], weights: [f64; 6], measures: impl Fn(&Row) -> [f64; 6]) -> (f64, f64) {
    let cohort: Vec<Vec<f64>> = (0..6)
        .map(|m| {
            let mut v: Vec<f64> = rows.iter().map(|r| measures(r)[m]).collect();
            v.sort_by(f64::total_cmp);
            v
        })
        .collect();
    let (mut exact, mut near) = (0usize, 0usize);
    for r in rows {
        let x = measures(r);
        let mut zpd = [0.0; 3];
        for (m, w) in weights.iter().enumerate() {
            zpd[m % 3] += w * percentile(&cohort[m], x[m]);
        }
        let chosen = argmax(&zpd);
        exact += usize::from(chosen == r.weakest());
        let lowest = r.proficiency.iter().copied().fold(f64::INFINITY, f64::min);
        near += usize::from(r.proficiency[chosen] <= lowest + NEAR);
    }
    let n = rows.len() as f64;
    (exact as f64 / n, near as f64 / n)
}

fn argmax(v: &[f64]) -> usize {
    (0..v.len()).fold(0, |best, i| if v[i] > v[best] { i } else { best })
}

fn argmin(v: &[f64]) -> usize {
    (0..v.len()).fold(0, |best, i| if v[i] < v[best] { i } else { best })
}

fn print_agreement(rows: &[Row]) {
    const COACH: [f64; 6] = [STRONG_SA, STRONG_SA, STRONG_SA, 1.0, 1.0, 1.0];
    const PROBES: [f64; 6] = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    let with_probes = |r: &Row| [r.novice[0], r.probes[1], r.probes[2], 0.0, 0.0, 0.0];
    println!(
        "agreement with the weakest channel (in brackets: the chosen channel within {NEAR} of the lowest proficiency)"
    );
    for (what, (exact, near)) in [
        ("the coach's measures", agreement(rows, COACH, |r| r.novice)),
        ("their retest", agreement(rows, COACH, |r| r.retest)),
        (
            "each channel's faults alone",
            agreement(rows, COACH, |r| r.own_only),
        ),
        (
            "assisted steering, throttle and brake probes",
            agreement(rows, PROBES, with_probes),
        ),
    ] {
        println!(
            "  {what:<46} {:3.0} % ({:.0} %)",
            100.0 * exact,
            100.0 * near
        );
    }
}

/// The population's ceiling: three measures, each the channel's deficit plus Gaussian noise.
fn print_ceiling() {
    let novices = Population::novices(0xCE11_1A6E, CEILING_NOVICES);
    let deficits: Vec<[f64; 3]> = novices
        .iter()
        .map(|s| s.proficiency.to_array().map(|p| 1.0 - p))
        .collect();
    let mut gaps: Vec<f64> = deficits
        .iter()
        .map(|d| {
            let mut d = *d;
            d.sort_by(|a, b| b.total_cmp(a));
            d[0] - d[1]
        })
        .collect();
    gaps.sort_by(f64::total_cmp);
    let close = gaps.partition_point(|g| *g < NEAR);
    println!(
        "the weakest channel's lead: the second-lowest proficiency within {NEAR} of the lowest for {:.0} % of novices; median lead {:.3}",
        100.0 * close as f64 / gaps.len() as f64,
        gaps[gaps.len() / 2]
    );
    println!(
        "the ceiling ({CEILING_NOVICES} novices): a measure = deficit + noise; its rank correlation with the deficit, the agreement of the largest of three"
    );
    println!("noise sd  rank correlation  agreement");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for sd in [0.0_f64, 0.01, 0.02, 0.03, 0.05, 0.08, 0.1, 0.15, 0.2] {
        let noise = Normal::new(0.0, sd.max(1e-12)).expect("a valid sd");
        let measured: Vec<[f64; 3]> = deficits
            .iter()
            .map(|d| d.map(|x| x + noise.sample(&mut rng)))
            .collect();
        let xs: Vec<f64> = measured.iter().map(|m| m[0]).collect();
        let ys: Vec<f64> = deficits.iter().map(|d| d[0]).collect();
        let hits = measured
            .iter()
            .zip(&novices)
            .filter(|(m, s)| argmax(&m[..]) == s.weakest() as usize)
            .count();
        println!(
            "{sd:8.2} {:17.2} {:9.0} %",
            spearman(&xs, &ys).unwrap_or(f64::NAN),
            100.0 * hits as f64 / novices.len() as f64
        );
    }
}
