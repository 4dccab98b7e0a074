//! The assisting agent (pi_agent of the paper): from the student's state it finds the nearest
//! point of the expert demonstrations, takes the expert state a fixed number of recorded steps
//! ahead as its route target, plans along the expert line toward it, and follows that plan
//! with PID controllers on heading (to a look-ahead waypoint) and speed.
//!
//! The original code scanned every recorded point every tick; here each demonstration keeps
//! the index found last tick and searches a window around it (a full scan happens only on the
//! first tick and after a reset or a jump).

use crate::control::Controls;
use crate::drivers::Observation;
use crate::geom::{Vec2, wrap_angle};
use serde::Serialize;

/// One expert lap as recorded at the control rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Demonstration {
    pub points: Vec<Vec2>,
    pub speed: Vec<f64>,
}

impl Demonstration {
    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// A PID controller on a scalar error sampled at the control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pid {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Bound on the integral term's contribution.
    pub integral_limit: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct PidState {
    integral: f64,
    last_error: Option<f64>,
}

impl PidState {
    fn update(&mut self, pid: &Pid, error: f64, dt: f64) -> f64 {
        self.integral += error * dt;
        if pid.ki > 0.0 {
            let bound = pid.integral_limit / pid.ki;
            self.integral = self.integral.clamp(-bound, bound);
        }
        let derivative = self.last_error.map_or(0.0, |last| (error - last) / dt);
        self.last_error = Some(error);
        pid.kp * error + pid.ki * self.integral + pid.kd * derivative
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentParams {
    /// Recorded steps between the nearest expert point and the route target (original: 500).
    pub route_steps: usize,
    /// Recorded steps ahead whose expert speed is the speed target.
    pub speed_preview_steps: usize,
    /// Half-width of the nearest-point search window (recorded steps).
    pub search_window: usize,
    /// Look-ahead waypoint distance: `max(min, time * speed)` along the plan.
    pub lookahead_min: f64,
    pub lookahead_time: f64,
    /// Heading error (rad) to steering command.
    pub lateral: Pid,
    /// Speed error (m/s) to pedal (positive throttle, negative brake).
    pub longitudinal: Pid,
    pub max_throttle: f64,
    pub max_brake: f64,
    pub control_period: f64,
}

impl Default for AgentParams {
    fn default() -> Self {
        Self {
            route_steps: 500,
            speed_preview_steps: 12,
            search_window: 40,
            lookahead_min: 6.0,
            lookahead_time: 0.6,
            lateral: Pid {
                kp: 1.2,
                ki: 0.02,
                kd: 0.08,
                integral_limit: 0.1,
            },
            longitudinal: Pid {
                kp: 0.35,
                ki: 0.05,
                kd: 0.0,
                integral_limit: 0.2,
            },
            max_throttle: 1.0,
            max_brake: 1.0,
            control_period: crate::vehicle::CONTROL_PERIOD,
        }
    }
}

/// The agent's command and what it found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AgentOutput {
    pub controls: Controls,
    /// Distance from the car to the nearest expert point (m): input to the off-track rule.
    pub distance_to_expert: f64,
    pub target_speed: f64,
    /// The route target (expert point `route_steps` ahead).
    pub route_target: Vec2,
}

#[derive(Debug, Clone)]
pub struct Agent {
    demos: Vec<Demonstration>,
    params: AgentParams,
    hints: Vec<Option<usize>>,
    lateral: PidState,
    longitudinal: PidState,
}

impl Agent {
    /// Needs at least one non-empty demonstration.
    pub fn new(demos: Vec<Demonstration>, params: AgentParams) -> Self {
        assert!(
            !demos.is_empty() && demos.iter().all(|d| d.len() > 2),
            "the agent needs expert demonstrations"
        );
        let n = demos.len();
        Self {
            demos,
            params,
            hints: vec![None; n],
            lateral: PidState::default(),
            longitudinal: PidState::default(),
        }
    }

    pub fn demonstrations(&self) -> &[Demonstration] {
        &self.demos
    }

    pub fn reset(&mut self) {
        self.hints.iter_mut().for_each(|h| *h = None);
        self.lateral = PidState::default();
        self.longitudinal = PidState::default();
    }

    /// Nearest point of one demonstration. With a hint (last tick's index) only the window of
    /// `search_window` points either side is scanned; while the nearest point sits on the
    /// window's edge (the car moved further than the window since the last tick) the window is
    /// re-centred there and scanned again. A full scan happens only without a hint.
    fn nearest_in(&mut self, k: usize, p: Vec2) -> (usize, f64) {
        let best = nearest_windowed(
            &self.demos[k].points,
            p,
            self.hints[k],
            self.params.search_window,
        );
        self.hints[k] = Some(best.0);
        (best.0, best.1.sqrt())
    }

    pub fn act(&mut self, obs: &Observation) -> AgentOutput {
        let st = obs.state;
        let p = st.position();
        // Nearest point over all demonstrations.
        let mut nearest = (0, 0, f64::INFINITY);
        for k in 0..self.demos.len() {
            let (i, d) = self.nearest_in(k, p);
            if d < nearest.2 {
                nearest = (k, i, d);
            }
        }
        let (k, i, distance) = nearest;
        let demo = &self.demos[k];
        let n = demo.len();
        let route_end = (i + self.params.route_steps) % n;
        // Plan: the expert line from the nearest point toward the route target; follow the
        // waypoint one look-ahead distance along it.
        let v = st.speed();
        let lookahead = (self.params.lookahead_time * v).max(self.params.lookahead_min);
        let mut j = i;
        let mut along = 0.0;
        while along < lookahead && j != route_end {
            let next = (j + 1) % n;
            along += (demo.points[next] - demo.points[j]).norm();
            j = next;
        }
        let to = demo.points[j] - p;
        let heading_error = wrap_angle(to.y.atan2(to.x) - st.yaw);
        let dt = self.params.control_period;
        let steer = self
            .lateral
            .update(&self.params.lateral, heading_error, dt)
            .clamp(-1.0, 1.0);
        let target_speed = demo.speed[(i + self.params.speed_preview_steps) % n];
        let pedal = self
            .longitudinal
            .update(&self.params.longitudinal, target_speed - v, dt);
        let (throttle, brake) = if pedal >= 0.0 {
            (pedal.min(self.params.max_throttle), 0.0)
        } else {
            (0.0, (-pedal).min(self.params.max_brake))
        };
        AgentOutput {
            controls: Controls {
                steer,
                throttle,
                brake,
            },
            distance_to_expert: distance,
            target_speed,
            route_target: demo.points[route_end],
        }
    }
}

fn min_by_second(a: (usize, f64), b: (usize, f64)) -> (usize, f64) {
    if b.1 < a.1 { b } else { a }
}

/// Index and squared distance of the point of the closed polyline `points` nearest to `p`,
/// searched around `hint` (see [`Agent::nearest_in`]), or over all points without one.
fn nearest_windowed(points: &[Vec2], p: Vec2, hint: Option<usize>, window: usize) -> (usize, f64) {
    let n = points.len();
    let d2 = |i: usize| (points[i] - p).norm_squared();
    let Some(hint) = hint else {
        return (0..n)
            .map(|i| (i, d2(i)))
            .fold((0, f64::INFINITY), min_by_second);
    };
    let w = window.clamp(1, (n / 2).max(1));
    let scan = |centre: usize, best: (usize, f64)| {
        (0..=2 * w)
            .map(|o| (centre + n - w + o) % n)
            .map(|i| (i, d2(i)))
            .fold(best, min_by_second)
    };
    let mut centre = hint % n;
    let mut best = scan(centre, (centre, d2(centre)));
    // At most once around the loop.
    for _ in 0..n / w {
        let offset = (best.0 + w + n - centre) % n;
        let on_edge = offset == 0 || offset == 2 * w;
        if !on_edge {
            break;
        }
        centre = best.0;
        best = scan(centre, best);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A loop of 1,000 points with a wiggle, so nearest points are not trivial.
    fn loop_points() -> Vec<Vec2> {
        (0..1000)
            .map(|i| {
                let a = i as f64 / 1000.0 * std::f64::consts::TAU;
                let r = 300.0 + 20.0 * (7.0 * a).sin();
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect()
    }

    #[test]
    fn the_window_finds_what_a_full_scan_finds_as_the_car_goes_round() {
        let pts = loop_points();
        let mut hint = None;
        let mut i = 0usize;
        // Mostly 3 points per tick; every 50th tick a jump of 90, more than the 40-point window.
        for k in 0..4000 {
            i = (i + if k % 50 == 0 { 90 } else { 3 }) % pts.len();
            let a = i as f64 / pts.len() as f64 * std::f64::consts::TAU;
            let p = pts[i] + Vec2::new(a.cos(), a.sin()) * 5.0;
            let (found, d2) = nearest_windowed(&pts, p, hint, 40);
            let (want, want_d2) = nearest_windowed(&pts, p, None, 40);
            assert_eq!(
                found, want,
                "tick {k}: windowed {found} vs full scan {want}"
            );
            assert_eq!(d2, want_d2);
            hint = Some(found);
        }
    }
}
