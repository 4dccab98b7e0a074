//! The world one car drives in: track, vehicle and lap events, advanced one control period at a
//! time. The headless runner and the sim process both step it.

use crate::control::Controls;
use crate::drivers::Observation;
use crate::events::{LapTracker, TickEvents};
use crate::geom::wrap_angle;
use crate::track::{SurfaceKind, Track};
use crate::vehicle::{Ground, Vehicle, VehicleParams, VehicleState};

#[derive(Debug, Clone)]
pub struct Sim<'t> {
    track: &'t Track,
    vehicle: Vehicle,
    laps: LapTracker,
    hint: Option<usize>,
    tick: u64,
    s: f64,
    d: f64,
    events: TickEvents,
    recovery: Option<Recovery>,
}

/// Putting a car that left the track back on it: after `after` seconds off the track, at the
/// lane centre of the station where it left, at rest, facing the way of travel. The trial's
/// clock runs on (the time lost stays in the trial); the lap's progress is the best reached.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Recovery {
    after: f64,
    /// The station of the last tick on the track.
    last_on: f64,
    /// Seconds off the track so far.
    off_for: f64,
}

impl<'t> Sim<'t> {
    /// A car at rest on the lane centre at station `start_s`, facing the direction of travel.
    pub fn new(track: &'t Track, params: VehicleParams, start_s: f64) -> Self {
        let pose = track.pose_at(start_s);
        let state = VehicleState::at_rest(pose.point, pose.heading);
        let proj = track.project(pose.point, None);
        Self {
            track,
            vehicle: Vehicle::new(params, state),
            laps: LapTracker::new(track.length(), proj.s, 0.0),
            hint: Some(proj.segment),
            tick: 0,
            s: proj.s,
            d: proj.d,
            events: TickEvents::default(),
            recovery: None,
        }
    }

    /// Puts the car back on the track after `after` seconds off it (`None`: never).
    pub fn with_recovery(mut self, after: Option<f64>) -> Self {
        self.recovery = after.map(|after| Recovery {
            after,
            last_on: self.s,
            off_for: 0.0,
        });
        self
    }

    pub fn track(&self) -> &'t Track {
        self.track
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn time(&self) -> f64 {
        self.tick as f64 * self.vehicle.params().control_period
    }

    pub fn state(&self) -> &VehicleState {
        self.vehicle.state()
    }

    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// Track station and lateral offset of the car now.
    pub fn track_position(&self) -> (f64, f64) {
        (self.s, self.d)
    }

    /// Events detected on reaching the current state.
    pub fn events(&self) -> TickEvents {
        self.events
    }

    pub fn laps(&self) -> &LapTracker {
        &self.laps
    }

    /// The lap fraction this run has covered, 1 at the tick a lap completes (what
    /// `sim/state` publishes and Table II's progress is measured from).
    pub fn progress(&self) -> f64 {
        if self.events.lap_completed.is_some() {
            1.0
        } else {
            self.laps.progress()
        }
    }

    pub fn observation(&self) -> Observation<'_> {
        Observation {
            tick: self.tick,
            time: self.time(),
            state: self.vehicle.state(),
            track_s: self.s,
            track_d: self.d,
        }
    }

    /// The ground under the car: grip by surface, grade along the car's heading.
    fn ground(&self) -> Ground {
        let params = self.vehicle.params();
        let mut ground = match self.track.surface_at(self.s, self.d) {
            SurfaceKind::Lane | SurfaceKind::Verge => Ground::asphalt(params),
            SurfaceKind::Grass => Ground::grass(params),
        };
        let along = wrap_angle(self.vehicle.state().yaw - self.track.pose_at(self.s).heading);
        ground.grade = self.track.grade_at(self.s) * along.cos();
        ground
    }

    /// Applies one command for one control period; returns the command after the input guard.
    /// With [`Sim::with_recovery`], a car off the track too long is put back afterwards.
    pub fn step(&mut self, controls: Controls) -> Controls {
        let ground = self.ground();
        let before = self.vehicle.state().position();
        let applied = self.vehicle.step(controls, ground);
        self.tick += 1;
        let after = self.vehicle.state().position();
        let proj = self.track.project(after, self.hint);
        self.hint = Some(proj.segment);
        self.s = proj.s;
        self.d = proj.d;
        let half_width = self.track.half_width_at(proj.s);
        self.events = self.laps.update(
            self.time(),
            proj.s,
            proj.d,
            half_width,
            (after - before).norm(),
        );
        self.recover();
        applied
    }

    /// After a tick: counts the time off the track and, past the limit, puts the car back.
    fn recover(&mut self) {
        let dt = self.vehicle.params().control_period;
        let Some(r) = self.recovery.as_mut() else {
            return;
        };
        if self.events.off_track <= 0.0 {
            r.last_on = self.s;
            r.off_for = 0.0;
            return;
        }
        r.off_for += dt;
        if r.off_for < r.after - 1e-9 {
            return;
        }
        let (station, off_for) = (r.last_on, r.off_for);
        r.off_for = 0.0;
        let pose = self.track.pose_at(station);
        let params = self.vehicle.params().clone();
        self.vehicle = Vehicle::new(params, VehicleState::at_rest(pose.point, pose.heading));
        let proj = self.track.project(pose.point, self.hint);
        self.hint = Some(proj.segment);
        self.s = proj.s;
        self.d = proj.d;
        self.events.off_track = 0.0;
        self.events.recovered = Some(off_for);
    }
}
