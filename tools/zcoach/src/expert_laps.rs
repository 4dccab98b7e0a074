//! Expert laps read from recordings for the skill discovery: every trial that is not practice
//! and whose first run completed a lap (e.g. the laps `zcoach up --input expert` records), with
//! the applied commands at each tick and the track's curvature at each station.

use anyhow::{Result, bail};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use zcoach_compile::skills::dataset::Lap;
use zcoach_core::track::Track;
use zcoach_recording::Recording;

/// The laps of `files`, all on one track (which is returned).
pub fn read(files: &[PathBuf], track: Option<&Path>) -> Result<(Track, Vec<Lap>)> {
    let mut found: Option<Track> = None;
    let mut same_track = crate::recording::SameTrack::default();
    let mut laps = Vec::new();
    let processed = crate::each_file::each_file(files, "reading", |f| {
        let rec = Recording::read(f)?;
        let world = crate::recording::world(&rec, f, track)?;
        same_track.check(f, &world.track)?;
        let practice: Vec<u32> = rec
            .commands
            .iter()
            .filter(|c| c.practice == 1)
            .map(|c| c.trial)
            .collect();
        let applied: HashMap<u64, _> = rec.applied.iter().map(|a| (a.tick, a)).collect();
        let centre = world.track.centre();
        let name = f
            .file_name()
            .map_or_else(|| f.display().to_string(), |n| n.to_string_lossy().into());
        let mut trials: Vec<u32> = rec.states.iter().map(|s| s.trial).collect();
        trials.dedup();
        let before = laps.len();
        for trial in trials {
            if practice.contains(&trial) {
                continue;
            }
            let run: Vec<_> = rec
                .states
                .iter()
                .filter(|s| s.trial == trial && s.run == 0)
                .collect();
            let Some(end) = run.iter().position(|s| s.lap_completed == 1) else {
                continue;
            };
            let mut lap = Lap {
                source: name.clone(),
                trial,
                lap_time: run[end].lap_time,
                period: world.period,
                ..Lap::default()
            };
            for s in &run[..=end] {
                let Some(a) = applied.get(&s.tick) else {
                    bail!(
                        "{}: trial {trial} has no sa/applied at tick {}",
                        f.display(),
                        s.tick
                    );
                };
                lap.ticks.push(s.tick);
                lap.s.push(s.s);
                lap.x.push(s.x);
                lap.y.push(s.y);
                lap.speed.push(s.speed);
                lap.d.push(s.d);
                lap.yaw_rate.push(s.yaw_rate);
                lap.curvature
                    .push(centre.interpolate(centre.curvatures(), s.s));
                lap.steer.push(a.steer);
                lap.throttle.push(a.throttle);
                lap.brake.push(a.brake);
            }
            laps.push(lap);
        }
        if laps.len() == before {
            bail!("{}: no completed lap in any trial", f.display());
        }
        found.get_or_insert_with(|| world.track.clone());
        Ok(())
    });
    processed.outcome("read")?;
    let Some(track) = found else {
        bail!("no expert laps");
    };
    Ok((track, laps))
}
