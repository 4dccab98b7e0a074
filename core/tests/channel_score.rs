//! The per-channel score of eq. 3 (issue 23) on constructed laps: the expert's own lap with one
//! channel's fault put into one corner changes that channel's cost there, and no other.

mod common;

use std::sync::Arc;
use zcoach_core::control::Channel;
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, LapSample, LapTrace};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::protocol::channel_score::{corner_costs, zpd_by_channel, zpd_by_channel_ablation};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

fn corners_of(track: &Track) -> (CornerMap, LapTrace) {
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(track, &car));
    let lap = demonstrations::record(track, &car, plan, 1, 1).swap_remove(0);
    let expert = LapTrace::from_trajectory(&lap.trajectory, track.length());
    let map = CornerMap::find(track.centre(), Some(&expert), &FinderParams::default());
    (map, expert)
}

/// The expert's lap with `change` applied to the samples between `from` and `to`.
fn with_fault(expert: &LapTrace, from: f64, to: f64, change: impl Fn(&mut LapSample)) -> LapTrace {
    let samples = expert.samples().iter().map(|&s| {
        let mut out = s;
        if (from..=to).contains(&s.dist) {
            change(&mut out);
        }
        out
    });
    LapTrace::new(samples, expert.lap_length())
}

/// Each corner's [steer, throttle, brake] cost of `lap` against the expert.
fn costs(lap: &LapTrace, expert: &LapTrace, map: &CornerMap) -> Vec<[f64; 3]> {
    let p = FinderParams::default();
    let cmp = LapComparison::of(lap, expert, map, &p);
    cmp.corners
        .iter()
        .map(|c| corner_costs(c, lap, expert, map, (c.corner.number - 1) as usize))
        .collect()
}

#[test]
fn each_channels_fault_changes_its_own_cost_and_no_other() {
    let track = common::thunderhill();
    let (map, expert) = corners_of(&track);
    let p = FinderParams::default();
    // Corners where the expert brakes and lifts, so that every channel has a phase there.
    let own = LapComparison::of(&expert, &expert, &map, &p);
    let braked: Vec<usize> = own
        .corners
        .iter()
        .filter(|c| c.expert.braking_point.is_some() && c.expert.pickup.is_some())
        .filter(|c| c.expert.min_speed < 0.9 * c.expert.entry_speed)
        .map(|c| (c.corner.number - 1) as usize)
        .collect();
    assert!(braked.len() >= 5, "{braked:?}");
    for k in [
        braked[0],
        braked[braked.len() / 2],
        braked[braked.len() - 1],
    ] {
        let c = map.corners[k].clone();
        let faults: [(Channel, LapTrace); 3] = [
            // The line 1.5 m to the side through the bend.
            (
                Channel::Steer,
                with_fault(&expert, c.turn_in, c.exit, |s| s.offset += 1.5),
            ),
            // The throttle picked up 25 m late after the apex.
            (
                Channel::Throttle,
                with_fault(&expert, c.apex, c.end + 60.0, |s| {
                    s.throttle = expert.at(s.dist - 25.0).map_or(0.0, |e| e.throttle)
                }),
            ),
            // Braking 30 m early.
            (
                Channel::Brake,
                with_fault(&expert, c.start - 120.0, c.apex, |s| {
                    s.brake = expert.at(s.dist + 30.0).map_or(0.0, |e| e.brake)
                }),
            ),
        ];
        for (channel, lap) in &faults {
            for (j, cost) in costs(lap, &expert, &map).iter().enumerate() {
                for z in Channel::ALL {
                    let v = cost[z as usize];
                    if j == k && z == *channel {
                        assert!(v > 0.05, "T{}: a {channel:?} fault costs {v} s", k + 1);
                    } else {
                        assert!(
                            v.abs() < 1e-9,
                            "a {channel:?} fault in T{} moved T{}'s {z:?} cost to {v}",
                            k + 1,
                            j + 1
                        );
                    }
                }
            }
            // eq. 3 by channel: assistance that removes the fault (the assisted lap is the
            // expert's) ranks the faulted channel first, and so does the ablation.
            let choice = zpd_by_channel(
                std::slice::from_ref(&expert),
                std::slice::from_ref(lap),
                &expert,
                &map,
                &p,
            );
            assert_eq!(choice.skill, *channel, "{:?}", choice.scores);
            let ablation = zpd_by_channel_ablation(std::slice::from_ref(lap), &expert, &map, &p);
            assert_eq!(ablation.skill, *channel, "{:?}", ablation.scores);
        }
    }
}

/// A participant: the truth's weakest channel, the choices of eq. 3 by channel and of its
/// ablation, the ablation's costs (steer, throttle, brake), the truth's deficits (1 - p).
type Row = (Channel, Channel, Channel, [f64; 3], [f64; 3]);

/// For participants P-01 ... P-`n`: (weakest channel by the truth, the choice of eq. 3 by
/// channel with a StrongSA trial as the assisted side and the baseline as the unassisted).
fn choices(track: &Track, time_limit: f64, n: usize) -> Vec<Row> {
    use zcoach_core::agent::{Agent, AgentParams};
    use zcoach_core::blend::{Blend, Mode};
    use zcoach_core::drivers::pilot::Pilot;
    use zcoach_core::protocol::StudyConfig;
    use zcoach_core::runner::{Assist, TrialConfig, run_trial};
    use zcoach_core::session::{expert_demonstrations, participant_profile};
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(track, &car));
    let demos = expert_demonstrations(track, &car, plan.clone(), 1);
    let (map, expert) = corners_of(track);
    let trial = TrialConfig {
        time_limit,
        ..TrialConfig::default()
    };
    let config = StudyConfig::default();
    let p = FinderParams::default();
    (1..=n)
        .map(|i| {
            let profile = participant_profile(&config, &format!("P-{i:02}"));
            let drive = |mode: Option<Mode>| {
                let mut pilot =
                    Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed);
                let mut agent = mode.map(|_| Agent::new(demos.clone(), AgentParams::default()));
                let assist = agent.as_mut().zip(mode).map(|(agent, mode)| Assist {
                    agent,
                    blend: Blend::new(mode),
                });
                let r = run_trial(track, &car, &mut pilot, assist, &trial, |_| {});
                LapTrace::from_trajectory(&r.trajectory, track.length())
            };
            let base = drive(None);
            let strong = drive(Some(Mode::StrongSa));
            let choice =
                zpd_by_channel(&[strong], std::slice::from_ref(&base), &expert, &map, &p).skill;
            let ablation = zpd_by_channel_ablation(&[base], &expert, &map, &p);
            if std::env::var_os("ZCOACH_PRINT").is_some() {
                let q = profile.proficiency;
                println!(
                    "  P-{i:02} s {:.2} t {:.2} b {:.2} agg {:+.2}: costs {:.2?}",
                    q.steer, q.throttle, q.brake, profile.aggression, ablation.scores
                );
            }
            let q = profile.proficiency;
            let deficit = [1.0 - q.steer, 1.0 - q.throttle, 1.0 - q.brake];
            (
                profile.weakest(),
                choice,
                ablation.skill,
                ablation.scores,
                deficit,
            )
        })
        .collect()
}

/// A measurement of where the score stands (`-- --nocapture` prints it; README, issue 23): the
/// agreement with the truth's weakest channel, and each channel cost's rank correlation with
/// each channel's deficit. It asserts what holds today: the steering cost follows the
/// steering deficit on both circuits.
#[test]
fn how_often_eq3_by_channel_finds_the_weakest_channel() {
    for (name, track, limit) in [
        ("Z-Park", Track::default_circuit(), 180.0),
        ("Thunderhill", common::thunderhill(), 285.0),
    ] {
        let c = choices(&track, limit, 50);
        let agree = c.iter().filter(|(w, z, ..)| w == z).count();
        let agree_ablation = c.iter().filter(|(w, _, a, ..)| w == a).count();
        // Each channel's cost over the population's median of it: a coach who has seen the
        // other students (their laps, not their truth) knows what is typical.
        let median = |z: usize| {
            let mut v: Vec<f64> = c.iter().map(|x| x.3[z]).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2].max(1e-9)
        };
        let m = [median(0), median(1), median(2)];
        let normalised = c
            .iter()
            .filter(|x| {
                let s = [x.3[0] / m[0], x.3[1] / m[1], x.3[2] / m[2]];
                zcoach_core::protocol::SkillChoice::from_scores(s).skill == x.0
            })
            .count();
        println!(
            "{name}: the ablation's costs over the population's medians = weakest for {normalised}/50"
        );
        let ranks = |v: Vec<f64>| {
            let mut idx: Vec<usize> = (0..v.len()).collect();
            idx.sort_by(|a, b| v[*a].total_cmp(&v[*b]));
            let mut r = vec![0.0; v.len()];
            for (rank, i) in idx.into_iter().enumerate() {
                r[i] = rank as f64;
            }
            r
        };
        let spearman = |a: Vec<f64>, b: Vec<f64>| {
            let (ra, rb) = (ranks(a), ranks(b));
            let n = ra.len() as f64;
            let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
            let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
            let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
            let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
            cov / (va * vb).sqrt()
        };
        for z in 0..3 {
            let rho: Vec<f64> = (0..3)
                .map(|d| {
                    let a = c.iter().map(|x| x.3[z]).collect();
                    let b = c.iter().map(|x| x.4[d]).collect();
                    spearman(a, b)
                })
                .collect();
            if z == 0 {
                assert!(
                    rho[0] > 0.3,
                    "{name}: the steering cost against the steering deficit {rho:?}"
                );
            }
            let row: Vec<String> = rho.iter().map(|r| format!("{r:+.2}")).collect();
            println!(
                "{name}: Spearman of the {:?} cost with the steer/throttle/brake deficits {row:?}",
                Channel::ALL[z]
            );
        }
        let share = |pick: fn(&Row) -> Channel| {
            Channel::ALL.map(|ch| c.iter().filter(|x| pick(x) == ch).count())
        };
        println!(
            "{name}: eq. 3 by channel = weakest for {agree}/50, its ablation {agree_ablation}/50; chosen steer/throttle/brake {:?}, ablation {:?}, weakest {:?}",
            share(|x| x.1),
            share(|x| x.2),
            share(|x| x.0)
        );
    }
}
