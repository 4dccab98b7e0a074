//! The corner finder on both circuits, and laps against the expert corner by corner.

mod common;

use std::sync::Arc;
use zcoach_core::corners::advice;
use zcoach_core::corners::{CornerMap, FinderParams, LapComparison, LapSample, LapTrace, Turn};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;

fn expert_lap(track: &Track) -> LapTrace {
    let car = VehicleParams::default();
    let plan = Arc::new(RacePlan::compute(track, &car));
    let lap = demonstrations::record(track, &car, plan, 1, 1).swap_remove(0);
    LapTrace::from_trajectory(&lap.trajectory, track.length())
}

fn corners_of(track: &Track) -> (CornerMap, LapTrace) {
    let expert = expert_lap(track);
    let map = CornerMap::find(track.centre(), Some(&expert), &FinderParams::default());
    (map, expert)
}

/// (turn, start, end) of every corner, stations rounded to the metre.
fn layout(map: &CornerMap) -> Vec<(Turn, i64, i64)> {
    map.corners
        .iter()
        .map(|c| (c.turn, c.start.round() as i64, c.end.round() as i64))
        .collect()
}

fn assert_well_formed(map: &CornerMap) {
    for c in &map.corners {
        assert!(
            c.start <= c.turn_in && c.turn_in <= c.apex && c.apex <= c.exit && c.exit <= c.end,
            "{c:?}"
        );
    }
    let s = map.sections();
    assert_eq!(s.first().unwrap().from, 0.0);
    assert_eq!(s.last().unwrap().to, map.lap_length);
    assert!(s.windows(2).all(|w| w[0].to == w[1].from), "{s:?}");
}

#[test]
fn z_park_has_eight_corners_where_its_generator_put_them() {
    let (map, _) = corners_of(&Track::default_circuit());
    assert_well_formed(&map);
    use Turn::*;
    // The 20 m hairpin (braked for from 447 m, after the 1.5 km straight), the R300 and R220
    // sweepers, the R45 chicane (left-right-left) and the two medium corners.
    assert_eq!(
        layout(&map),
        [
            (Left, 447, 810),
            (Right, 1064, 1311),
            (Left, 1585, 1986),
            (Left, 2014, 2192),
            (Right, 2192, 2279),
            (Left, 2279, 2336),
            (Left, 2464, 2648),
            (Left, 2704, 3066),
        ]
    );
    let hairpin = &map.corners[0];
    assert!((hairpin.angle_deg - 180.0).abs() < 3.0 && hairpin.min_radius < 25.0);
}

#[test]
fn thunderhill_has_fifteen_corners() {
    let (map, _) = corners_of(&common::thunderhill());
    assert_well_formed(&map);
    use Turn::*;
    assert_eq!(
        layout(&map),
        [
            (Left, 0, 143),
            (Left, 254, 640),
            (Right, 701, 954),
            (Left, 954, 1077),
            (Right, 1164, 1379),
            (Left, 1412, 1591),
            (Left, 1653, 1840),
            (Left, 1889, 2073),
            (Left, 2210, 2413),
            (Right, 2478, 2582),
            (Left, 2696, 2929),
            (Left, 2974, 3084),
            (Right, 3084, 3158),
            (Left, 3158, 3281),
            (Right, 3507, 3921),
        ]
    );
}

#[test]
fn the_expert_against_itself_loses_nothing_anywhere() {
    for track in [Track::default_circuit(), common::thunderhill()] {
        let (map, expert) = corners_of(&track);
        let cmp = LapComparison::of(&expert, &expert, &map, &FinderParams::default());
        assert_eq!(cmp.corners.len(), map.corners.len());
        assert_eq!(cmp.sections.len(), map.sections().len());
        assert_eq!(cmp.lap_delta, Some(0.0));
        for s in &cmp.sections {
            assert_eq!(s.time_lost, 0.0, "{}", s.name);
        }
        for c in &cmp.corners {
            assert_eq!(c.time_lost(), 0.0);
            assert_eq!(c.line_vs_expert(), [0.0; 3]);
            assert_eq!(c.driver, c.expert);
            assert!(c.braking_vs_expert().is_none_or(|m| m == 0.0));
            assert!(advice::faults(c).is_empty(), "{}", advice::sentence(c));
        }
    }
}

/// The expert's lap, 10 % slower through corner `k` only: speeds times 0.9 and every moment
/// inside it stretched by 1/0.9.
fn slowed_in(expert: &LapTrace, map: &CornerMap, k: usize) -> LapTrace {
    let c = &map.corners[k];
    let mut extra = 0.0;
    let mut prev: Option<LapSample> = None;
    let samples: Vec<LapSample> = expert
        .samples()
        .iter()
        .map(|&s| {
            if let Some(p) = prev {
                let inside = (s.dist.min(c.end) - p.dist.max(c.start)).max(0.0);
                extra += (s.time - p.time) * inside / (s.dist - p.dist) * (1.0 / 0.9 - 1.0);
            }
            prev = Some(s);
            let mut out = s;
            out.time += extra;
            if (c.start..=c.end).contains(&s.dist) {
                out.speed *= 0.9;
            }
            out
        })
        .collect();
    LapTrace::new(samples, expert.lap_length())
}

#[test]
fn a_lap_slower_in_one_corner_loses_its_time_there_only_and_is_told_the_speed() {
    let track = common::thunderhill();
    let (map, expert) = corners_of(&track);
    let p = FinderParams::default();
    for k in [1, 8, 14] {
        let lap = slowed_in(&expert, &map, k);
        let cmp = LapComparison::of(&lap, &expert, &map, &p);
        let c = &map.corners[k];
        let expected =
            (expert.time_at(c.end).unwrap() - expert.time_at(c.start).unwrap()) * (1.0 / 0.9 - 1.0);
        for s in &cmp.sections {
            let want = if s.corner == Some(k) { expected } else { 0.0 };
            assert!(
                (s.time_lost - want).abs() < 0.05,
                "{}: {} s lost, {want} expected",
                s.name,
                s.time_lost
            );
        }
        let lost = cmp.worst(3);
        assert_eq!(lost.len(), 1);
        assert_eq!(lost[0].corner.number, k as u32 + 1);
        let said = advice::sentence(lost[0]);
        assert!(
            said.starts_with(&c.name()) && said.contains("km/h less"),
            "{said}"
        );
        assert!((cmp.sum_of_sections() - cmp.lap_delta.unwrap()).abs() < 1e-9);
    }
}

#[test]
fn an_unfinished_lap_is_compared_on_the_corners_it_drove() {
    let track = Track::default_circuit();
    let (map, expert) = corners_of(&track);
    // The expert's lap cut in the middle of the fourth corner.
    let cut = 0.5 * (map.corners[3].start + map.corners[3].end);
    let part = LapTrace::new(
        expert.samples().iter().copied().filter(|s| s.dist <= cut),
        expert.lap_length(),
    );
    let cmp = LapComparison::of(&part, &expert, &map, &FinderParams::default());
    assert_eq!(cmp.lap_delta, None);
    assert_eq!(cmp.corners.len(), 3);
    let last = cmp.sections.last().unwrap();
    assert!(last.to <= cut && last.name == "T3-T4", "{:?}", cmp.sections);
}

#[test]
fn corners_watched_as_the_lap_is_driven_equal_the_comparison_afterwards() {
    let track = common::thunderhill();
    let (map, expert) = corners_of(&track);
    let p = FinderParams::default();
    let lap = slowed_in(&expert, &map, 4);
    let after = LapComparison::of(&lap, &expert, &map, &p);
    let mut watch = zcoach_core::corners::CornerWatch::new(map.clone(), expert.clone(), p);
    let mut live = Vec::new();
    for s in lap.samples() {
        live.extend(watch.push(*s));
    }
    assert_eq!(live, after.corners);
    assert_eq!(watch.done().len(), 15);
    assert!((watch.delta().unwrap() - after.lap_delta.unwrap()).abs() < 1e-9);
    // A new run starts from nothing.
    watch.restart();
    assert!(watch.done().is_empty() && watch.delta().is_none());
    let first = watch.push(expert.samples()[0]);
    assert!(first.is_empty());
}

/// Issue 22, item 6: the coach's words come from the corners. The virtual coach spoke only its
/// passenger-seat phrases ("too much steering"), never a corner or a measured number.
#[test]
fn the_corner_coach_names_the_corner_and_the_measured_fault_after_it() {
    use zcoach_core::control::Controls;
    use zcoach_core::feedback::Category;
    use zcoach_core::feedback::corner_coach::{CornerCoach, CornerTick};
    let track = common::thunderhill();
    let (map, expert) = corners_of(&track);
    let ticks = |lap: &LapTrace| -> Vec<CornerTick> {
        lap.samples()
            .iter()
            .enumerate()
            .map(|(k, s)| CornerTick {
                tick: k as u64,
                trial: 0,
                run: 0,
                progress: s.dist / lap.lap_length(),
                run_time: s.time,
                s: s.dist,
                d: s.offset,
                x: 0.0,
                y: 0.0,
                speed: s.speed,
                controls: Controls {
                    steer: s.steer,
                    throttle: s.throttle,
                    brake: s.brake,
                },
            })
            .collect()
    };
    let said = |lap: &LapTrace| {
        let mut coach = CornerCoach::new(track.centre(), expert.clone(), 64).unwrap();
        ticks(lap)
            .iter()
            .filter_map(|t| coach.observe(t))
            .collect::<Vec<_>>()
    };
    assert!(
        said(&expert).is_empty(),
        "the expert's own lap: nothing to say"
    );
    let slowed = slowed_in(&expert, &map, 4);
    let words = said(&slowed);
    assert_eq!(words.len(), 1, "{words:?}");
    let w = &words[0];
    assert!(
        w.text.starts_with("T5: ") && w.text.contains("km/h less") && w.text.len() <= 64,
        "{w:?}"
    );
    assert_eq!(w.said, Category::BrakingEarly);
    // Said where the corner ends.
    let end = map.corners[4].end;
    assert!(w.s >= end && w.s < end + 5.0, "{w:?}");
    // After the trial, the corner where most time went: the slowed one, as its sentence.
    let mut coach = CornerCoach::new(track.centre(), expert.clone(), 64).unwrap();
    for t in ticks(&expert) {
        coach.observe(&t);
    }
    assert_eq!(
        coach.most_time_in(0),
        None,
        "the expert loses no time anywhere"
    );
    let mut coach = CornerCoach::new(track.centre(), expert.clone(), 64).unwrap();
    for t in ticks(&slowed) {
        coach.observe(&t);
    }
    let most = coach.most_time_in(0).expect("a corner lost time");
    assert!(most.starts_with("T5: ") && most.ends_with(" s"), "{most}");
    assert_eq!(coach.most_time_in(1), None, "another trial's");
}
