//! The corners of a circuit, as a coach numbers them: where the lane centre bends (its
//! curvature, smoothed over a car's length or so), widened to where the expert drives it: from
//! its braking point to where it is back at full throttle. Between corners lie the straights.
//! Everything is measured in lap distance from the start line (the track's station: the start
//! line is at station 0), so a corner is the same stretch of road for every lap.

use super::trace::{LapTrace, first_reaching};
use crate::track::Path;
use serde::Serialize;

/// Which way a corner turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Turn {
    Left,
    Right,
}

impl Turn {
    pub fn name(self) -> &'static str {
        match self {
            Turn::Left => "left",
            Turn::Right => "right",
        }
    }
}

/// One corner, its stations in lap distance (m), in driving order:
/// `start <= turn_in <= apex <= exit <= end`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Corner {
    /// 1 for the first corner after the start line.
    pub number: u32,
    pub turn: Turn,
    /// Where the corner's stretch begins: the expert's braking point, or the turn-in where it
    /// does not brake.
    pub start: f64,
    /// Where the road starts to bend (the smoothed curvature passes the finder's threshold).
    pub turn_in: f64,
    /// The expert's slowest point in the bend, or the tightest point where it does not slow.
    pub apex: f64,
    /// Where the road stops bending.
    pub exit: f64,
    /// Where the corner's stretch ends: the expert back at full throttle, or the exit.
    pub end: f64,
    /// Heading change through the bend (degrees, positive).
    pub angle_deg: f64,
    /// Tightest radius of the smoothed centre line (m).
    pub min_radius: f64,
}

impl Corner {
    /// `T1`, `T2`, ...
    pub fn name(&self) -> String {
        format!("T{}", self.number)
    }
}

/// Straights shorter than this (m) are split between the corners either side.
pub const MIN_STRAIGHT: f64 = 10.0;

/// How the finder reads the geometry and the expert's lap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinderParams {
    /// Curvature is averaged over this much road (m) first: a lane's sampling wiggles and a
    /// kink shorter than a car are not corners.
    pub smoothing: f64,
    /// A bend is a corner when its radius gets below this (m) ...
    pub enter_radius: f64,
    /// ... and lasts while the radius stays below this (m), turning the same way.
    pub leave_radius: f64,
    /// Two bends the same way with less straight than this between them are one corner
    /// (a double apex).
    pub merge_gap: f64,
    /// Bends that turn less than this (degrees) are kinks, not corners.
    pub min_angle_deg: f64,
    /// How far before the turn-in the expert's braking is looked for (m).
    pub brake_lookback: f64,
    /// Brake (0..1) that counts as braking, and throttle that counts as full.
    pub brake_level: f64,
    pub full_throttle: f64,
}

impl Default for FinderParams {
    fn default() -> Self {
        Self {
            smoothing: 30.0,
            enter_radius: 400.0,
            leave_radius: 800.0,
            merge_gap: 40.0,
            min_angle_deg: 15.0,
            brake_lookback: 300.0,
            brake_level: 0.05,
            full_throttle: 0.95,
        }
    }
}

/// The corners of a circuit and the lap length they divide.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerMap {
    pub lap_length: f64,
    pub corners: Vec<Corner>,
}

/// A stretch of the lap: a corner or the straight between two.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Section {
    /// `T3`, or `T2-T3` for the straight between them (`start-T1`, `T9-finish`).
    pub name: String,
    pub from: f64,
    pub to: f64,
    /// The corner's index in [`CornerMap::corners`], `None` for a straight.
    pub corner: Option<usize>,
}

/// Curvature every metre of the centre line.
fn curvature_per_metre(centre: &Path) -> Vec<f64> {
    let n = centre.length().floor() as usize + 1;
    (0..n)
        .map(|i| centre.interpolate(centre.curvatures(), i as f64))
        .collect()
}

/// `raw` averaged over `window` metres (around the lap on a closed path).
fn smoothed(centre: &Path, raw: &[f64], window: f64) -> Vec<f64> {
    let n = raw.len();
    let half = (window / 2.0).round() as isize;
    let at = |i: isize| -> f64 {
        if centre.is_closed() {
            raw[i.rem_euclid(n as isize) as usize]
        } else {
            raw[i.clamp(0, n as isize - 1) as usize]
        }
    };
    (0..n as isize)
        .map(|i| (-half..=half).map(|k| at(i + k)).sum::<f64>() / (2 * half + 1) as f64)
        .collect()
}

/// A bend of the smoothed curvature: metres `[from, to]`, turning one way.
#[derive(Debug, Clone, Copy)]
struct Bend {
    from: usize,
    to: usize,
    sign: f64,
    peak: f64,
}

/// Bends of the smoothed curvature `kappa`; their angles are the heading change of the
/// unsmoothed `raw` (smoothing spreads a bend beyond where it turns, and blurs an S).
fn bends(kappa: &[f64], raw: &[f64], p: &FinderParams) -> Vec<Bend> {
    let (enter, leave) = (1.0 / p.enter_radius, 1.0 / p.leave_radius);
    let mut out: Vec<Bend> = Vec::new();
    let mut run: Option<Bend> = None;
    for (i, &k) in kappa.iter().enumerate() {
        let sign = k.signum();
        match &mut run {
            Some(b) if k.abs() >= leave && sign == b.sign => {
                b.to = i;
                b.peak = b.peak.max(k.abs());
            }
            _ => {
                if let Some(b) = run.take().filter(|b| b.peak >= enter) {
                    out.push(b);
                }
                run = (k.abs() >= leave).then_some(Bend {
                    from: i,
                    to: i,
                    sign,
                    peak: k.abs(),
                });
            }
        }
    }
    out.extend(run.filter(|b| b.peak >= enter));
    // A double apex: the same way again after a short straight.
    let mut merged: Vec<Bend> = Vec::new();
    for b in out {
        match merged.last_mut() {
            Some(m) if m.sign == b.sign && ((b.from - m.to) as f64) < p.merge_gap => {
                m.to = b.to;
                m.peak = m.peak.max(b.peak);
            }
            _ => merged.push(b),
        }
    }
    merged.retain(|b| angle_deg(raw, b) >= p.min_angle_deg);
    merged
}

/// Heading change through a bend (degrees): the curvature summed over its metres.
fn angle_deg(raw: &[f64], b: &Bend) -> f64 {
    raw[b.from..=b.to].iter().sum::<f64>().abs().to_degrees()
}

/// Where a lap's braking for a corner begins, looking from `from` to `apex`: the start of the
/// first brake application that reaches half the stretch's peak brake (a dab of the brake
/// before the real braking is not the braking point).
pub(super) fn braking_point(lap: &LapTrace, from: f64, apex: f64, p: &FinderParams) -> Option<f64> {
    let w = lap.window(from, apex);
    let peak = w.iter().map(|s| s.brake).fold(0.0, f64::max);
    if peak < p.brake_level {
        return None;
    }
    let mut start = None;
    for (i, s) in w.iter().enumerate() {
        if s.brake < p.brake_level {
            start = None;
            continue;
        }
        if start.is_none() {
            let before = if i > 0 { w[i - 1].dist } else { s.dist };
            start = first_reaching(&w, before, p.brake_level, |x| x.brake);
        }
        if s.brake >= 0.5 * peak {
            return start;
        }
    }
    None
}

impl CornerMap {
    /// The corners of a circuit from its lane centre and, where given, the expert's lap.
    pub fn find(centre: &Path, expert: Option<&LapTrace>, p: &FinderParams) -> Self {
        let raw = curvature_per_metre(centre);
        let kappa = smoothed(centre, &raw, p.smoothing);
        let found = bends(&kappa, &raw, p);
        let mut corners: Vec<Corner> = found
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let tightest = (b.from..=b.to)
                    .max_by(|&i, &j| kappa[i].abs().total_cmp(&kappa[j].abs()))
                    .expect("a bend has a metre");
                Corner {
                    number: k as u32 + 1,
                    turn: if b.sign > 0.0 {
                        Turn::Left
                    } else {
                        Turn::Right
                    },
                    start: b.from as f64,
                    turn_in: b.from as f64,
                    apex: tightest as f64,
                    exit: b.to as f64,
                    end: b.to as f64,
                    angle_deg: angle_deg(&raw, b),
                    min_radius: 1.0 / b.peak,
                }
            })
            .collect();
        if let Some(expert) = expert {
            Self::fit_to_expert(&mut corners, expert, p);
        }
        // Corners with (almost) no road between them meet halfway: a metre of "straight"
        // between the two halves of an S is not a straight.
        for k in 1..corners.len() {
            if corners[k].start - corners[k - 1].end < MIN_STRAIGHT {
                let b = 0.5 * (corners[k - 1].end + corners[k].start);
                corners[k - 1].end = b;
                corners[k].start = b;
            }
        }
        Self {
            lap_length: centre.length(),
            corners,
        }
    }

    /// Apex at the expert's slowest point (where it slows in the bend), start at its braking
    /// point, end where it is back at full throttle; neighbours share a boundary where those
    /// stretches would overlap.
    fn fit_to_expert(corners: &mut [Corner], expert: &LapTrace, p: &FinderParams) {
        let n = corners.len();
        for k in 0..n {
            let c = corners[k].clone();
            let bend = expert.window(c.turn_in, c.exit);
            if let (Some(first), Some(last)) = (bend.first(), bend.last()) {
                let slowest = bend
                    .iter()
                    .min_by(|a, b| a.speed.total_cmp(&b.speed))
                    .expect("not empty");
                if first.speed.min(last.speed) - slowest.speed > 0.5 {
                    corners[k].apex = slowest.dist;
                }
            }
            let apex = corners[k].apex;
            let prev_exit = if k > 0 { corners[k - 1].exit } else { 0.0 };
            let look_from = prev_exit.max(c.turn_in - p.brake_lookback);
            if let Some(b) = braking_point(expert, look_from, apex, p) {
                corners[k].start = b.min(c.turn_in);
            }
            let next_turn_in = corners.get(k + 1).map_or(expert.covered(), |n| n.turn_in);
            let after = expert.window(apex, next_turn_in);
            if let Some(full) = first_reaching(&after, apex, p.full_throttle, |s| s.throttle) {
                corners[k].end = full.max(c.exit);
            }
        }
        for k in 1..n {
            if corners[k - 1].end > corners[k].start {
                let b = 0.5 * (corners[k - 1].exit + corners[k].turn_in);
                corners[k - 1].end = b;
                corners[k].start = b;
            }
        }
    }

    /// The lap cut into corners and the straights between them, in driving order, covering
    /// `[0, lap_length]` without gaps (straights of no length are left out).
    pub fn sections(&self) -> Vec<Section> {
        let mut out = Vec::new();
        let mut at = 0.0;
        let mut before = "start".to_string();
        for (k, c) in self.corners.iter().enumerate() {
            if c.start > at {
                out.push(Section {
                    name: format!("{before}-{}", c.name()),
                    from: at,
                    to: c.start,
                    corner: None,
                });
            }
            out.push(Section {
                name: c.name(),
                from: c.start.max(at),
                to: c.end,
                corner: Some(k),
            });
            at = c.end;
            before = c.name();
        }
        if self.lap_length > at {
            out.push(Section {
                name: format!("{before}-finish"),
                from: at,
                to: self.lap_length,
                corner: None,
            });
        }
        out
    }

    /// The corner a lap distance lies in.
    pub fn corner_at(&self, dist: f64) -> Option<&Corner> {
        self.corners
            .iter()
            .find(|c| (c.start..=c.end).contains(&dist))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    /// An open path through straights and arcs, a point every metre: `(length, curvature)`
    /// pieces (curvature positive left).
    fn road(pieces: &[(f64, f64)]) -> Path {
        let (mut p, mut h) = (Vec2::new(0.0, 0.0), 0.0_f64);
        let mut points = vec![p];
        for &(length, kappa) in pieces {
            for _ in 0..length.round() as usize {
                h += kappa * 0.5;
                p += Vec2::new(h.cos(), h.sin());
                h += kappa * 0.5;
                points.push(p);
            }
        }
        Path::from_points(points, false)
    }

    fn find(path: &Path) -> CornerMap {
        CornerMap::find(path, None, &FinderParams::default())
    }

    #[test]
    fn a_hairpin_is_one_left_corner_of_180_degrees_where_the_road_bends() {
        let r = 20.0;
        let path = road(&[
            (300.0, 0.0),
            (std::f64::consts::PI * r, 1.0 / r),
            (300.0, 0.0),
        ]);
        let map = find(&path);
        assert_eq!(map.corners.len(), 1, "{map:?}");
        let c = &map.corners[0];
        assert_eq!((c.name(), c.turn), ("T1".to_string(), Turn::Left));
        assert!((c.angle_deg - 180.0).abs() < 3.0, "{c:?}");
        // The bend is 300..363 m; smoothing over 30 m moves its ends by less than 15 m.
        assert!((285.0..=300.0).contains(&c.turn_in), "{c:?}");
        assert!((363.0..=378.0).contains(&c.exit), "{c:?}");
        assert!((c.min_radius - r).abs() / r < 0.2, "{c:?}");
        assert!((c.turn_in..=c.exit).contains(&c.apex));
        // The lap is a straight, the corner and a straight, with no gap.
        let s = map.sections();
        assert_eq!(
            s.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
            ["start-T1", "T1", "T1-finish"]
        );
        assert!(s.windows(2).all(|w| w[0].to == w[1].from));
        assert_eq!((s[0].from, s[2].to), (0.0, path.length()));
    }

    #[test]
    fn an_s_bend_is_a_left_then_a_right() {
        let r = 50.0;
        let quarter = std::f64::consts::FRAC_PI_2 * r;
        let path = road(&[
            (200.0, 0.0),
            (quarter, 1.0 / r),
            (quarter, -1.0 / r),
            (200.0, 0.0),
        ]);
        let map = find(&path);
        let turns: Vec<Turn> = map.corners.iter().map(|c| c.turn).collect();
        assert_eq!(turns, [Turn::Left, Turn::Right], "{map:?}");
        for c in &map.corners {
            assert!((c.angle_deg - 90.0).abs() < 8.0, "{c:?}");
        }
        // They meet where the curvature changes sign, at 200 + 78.5 m.
        let meet = 200.0 + quarter;
        assert!((map.corners[0].exit - meet).abs() <= 2.0, "{map:?}");
        assert!((map.corners[1].turn_in - meet).abs() <= 2.0, "{map:?}");
        assert_eq!(map.sections().len(), 4); // start-T1, T1, T2, T2-finish
    }

    #[test]
    fn a_straight_and_a_gentle_kink_have_no_corner() {
        assert!(find(&road(&[(800.0, 0.0)])).corners.is_empty());
        // 10 degrees over 100 m at R 573 m: below both thresholds.
        let kink = road(&[
            (300.0, 0.0),
            (100.0, 10f64.to_radians() / 100.0),
            (300.0, 0.0),
        ]);
        assert!(find(&kink).corners.is_empty());
        let map = find(&road(&[(800.0, 0.0)]));
        assert_eq!(map.sections().len(), 1);
        assert_eq!(map.sections()[0].name, "start-finish");
    }

    #[test]
    fn a_double_apex_is_one_corner_and_two_bends_apart_are_two() {
        let r = 40.0;
        let bend = std::f64::consts::FRAC_PI_4 * r;
        let double = road(&[
            (200.0, 0.0),
            (bend, 1.0 / r),
            (20.0, 0.0),
            (bend, 1.0 / r),
            (200.0, 0.0),
        ]);
        assert_eq!(find(&double).corners.len(), 1);
        let apart = road(&[
            (200.0, 0.0),
            (bend, 1.0 / r),
            (150.0, 0.0),
            (bend, 1.0 / r),
            (200.0, 0.0),
        ]);
        assert_eq!(find(&apart).corners.len(), 2);
    }
}
