//! Orders the roads of a circuit into one closed loop by walking predecessor/successor links,
//! including roads that are driven against their own s direction.

use super::error::TrackError;
use super::parse::{ContactPoint, OpenDrive};

/// One road of the loop, in driving order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoopStep {
    /// Index into `OpenDrive::roads`.
    pub road: usize,
    /// Driven from its end to its start.
    pub reversed: bool,
}

/// Walks the links from the first road of the file, driven forward, until they come back to it.
pub fn closed_loop(source: &str, doc: &OpenDrive) -> Result<Vec<LoopStep>, TrackError> {
    let by_id: std::collections::HashMap<&str, usize> = doc
        .roads
        .iter()
        .enumerate()
        .map(|(i, r)| (r.id.as_str(), i))
        .collect();
    let index_of = |id: &str| by_id.get(id).copied();
    // Every link names a road of the file, the ones the loop does not walk too: a link to a
    // missing road is a broken file, wherever it is.
    for road in &doc.roads {
        for (link, which) in [
            (&road.predecessor, "predecessor"),
            (&road.successor, "successor"),
        ] {
            if let Some(link) = link.as_ref().filter(|l| index_of(&l.road_id).is_none()) {
                return Err(TrackError::new(
                    source,
                    link.location.clone(),
                    format!(
                        "{which} link points to road \"{}\", which is not in the file",
                        link.road_id
                    ),
                ));
            }
        }
    }
    let mut visited = vec![false; doc.roads.len()];
    visited[0] = true;
    let mut steps = vec![LoopStep {
        road: 0,
        reversed: false,
    }];
    loop {
        let step = *steps.last().expect("the loop starts with one step");
        let road = &doc.roads[step.road];
        let (link, which) = if step.reversed {
            (&road.predecessor, "predecessor")
        } else {
            (&road.successor, "successor")
        };
        let link = link.as_ref().ok_or_else(|| {
            TrackError::new(
                source,
                road.location.clone(),
                format!("has no {which} link, so the roads do not form a closed loop"),
            )
        })?;
        let target = index_of(&link.road_id).ok_or_else(|| {
            TrackError::new(
                source,
                link.location.clone(),
                format!(
                    "{which} link points to road \"{}\", which is not in the file",
                    link.road_id
                ),
            )
        })?;
        let reversed = link.contact == ContactPoint::End;
        if target == 0 {
            if reversed {
                return Err(TrackError::new(
                    source,
                    link.location.clone(),
                    "the loop comes back to the first road at its end: the roads' directions contradict each other",
                ));
            }
            return Ok(steps);
        }
        if visited[target] {
            return Err(TrackError::new(
                source,
                link.location.clone(),
                format!(
                    "{which} link leads back to road \"{}\" before the loop closes at the first road",
                    link.road_id
                ),
            ));
        }
        visited[target] = true;
        steps.push(LoopStep {
            road: target,
            reversed,
        });
    }
}
