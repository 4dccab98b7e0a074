//! The driving lane across a road: where its edges and paved verges lie at a station, in the
//! road's own lateral coordinate t (from the lane offset and the stacked lane widths).

use super::TrackError;
use super::opendrive::parse::{LaneSection, Road};

/// Lane types that are paved and drivable at full grip beside the driving lane.
const PAVED_VERGE: [&str; 3] = ["shoulder", "border", "curb"];

/// The driving lane's edges and paved verges at one road station, in road coordinates (t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LaneCut {
    pub t_lo: f64,
    pub t_hi: f64,
    pub verge_lo: f64,
    pub verge_hi: f64,
}

fn section_at(road: &Road, s: f64) -> &LaneSection {
    let after = road.lane_sections.partition_point(|ls| ls.s0 <= s);
    &road.lane_sections[after.saturating_sub(1)]
}

/// Lane edges across the road at station `s`, from the lane offset and the stacked widths.
pub(super) fn lane_cut(source: &str, road: &Road, s: f64) -> Result<LaneCut, TrackError> {
    let section = section_at(road, s);
    let ds = s - section.s0;
    let offset = road.lane_offset.value(s);
    // (t_low, t_high, kind) of every lane, ordered by t.
    let mut lanes: Vec<(f64, f64, &str)> =
        Vec::with_capacity(section.left.len() + section.right.len());
    let mut t = offset;
    for lane in &section.right {
        let w = lane.width.value(ds);
        lanes.push((t - w, t, lane.kind.as_str()));
        t -= w;
    }
    lanes.reverse();
    let mut t = offset;
    for lane in &section.left {
        let w = lane.width.value(ds);
        lanes.push((t, t + w, lane.kind.as_str()));
        t += w;
    }
    let driving: Vec<usize> = (0..lanes.len())
        .filter(|&i| lanes[i].2 == "driving")
        .collect();
    let &[k] = driving.as_slice() else {
        return Err(TrackError::new(
            source,
            section.location.clone(),
            format!(
                "has {} driving lanes; a circuit needs exactly one per lane section",
                driving.len()
            ),
        ));
    };
    let (t_lo, t_hi, _) = lanes[k];
    if t_hi - t_lo <= 0.5 {
        return Err(TrackError::new(
            source,
            section.location.clone(),
            format!("the driving lane is {:.2} m wide at s={s:.2}", t_hi - t_lo),
        ));
    }
    let paved = |range: &mut dyn Iterator<Item = usize>| -> f64 {
        range
            .take_while(|&i| PAVED_VERGE.contains(&lanes[i].2))
            .map(|i| lanes[i].1 - lanes[i].0)
            .sum()
    };
    Ok(LaneCut {
        t_lo,
        t_hi,
        verge_lo: paved(&mut (0..k).rev()),
        verge_hi: paved(&mut (k + 1..lanes.len())),
    })
}
