//! The skills files shipped with the circuits (issue 23): Thunderhill's is at corner scale, as
//! the issue asked (at least 10 segments, none longer than a fifth of the lap, boundaries
//! nearer the corners' edges than boundaries at random would be), and every channel is the
//! largest share of some segment, so the paper's eq. 3 can choose each.

mod common;

use zcoach_core::control::Channel;
use zcoach_core::corners::Alignment;
use zcoach_core::protocol::{StudyConfig, default_skills_for};
use zcoach_core::session::study_corners;
use zcoach_core::vehicle::VehicleParams;

#[test]
fn thunderhills_skills_file_is_at_corner_scale_and_can_choose_every_channel() {
    let track = common::thunderhill();
    let skills = default_skills_for(&track.id()).expect("Thunderhill has a shipped skills file");
    let lap = track.length();
    assert!(
        skills.segments.len() >= 10,
        "{} segments",
        skills.segments.len()
    );
    let longest = skills.longest_segment(lap) / lap;
    assert!(
        longest <= 0.2,
        "the longest segment is {:.0} % of the lap",
        100.0 * longest
    );
    let corners = study_corners(&track, &VehicleParams::default(), &StudyConfig::default());
    let a = Alignment::of(&skills.boundaries(), &corners);
    assert!(
        a.median_distance < a.uniform_distance,
        "boundaries {:.1} m from the corners' edges (at random {:.1} m)",
        a.median_distance,
        a.uniform_distance
    );
    for c in Channel::ALL {
        assert!(
            skills
                .segments
                .iter()
                .any(|s| Channel::ALL.iter().all(|o| s.p(c) >= s.p(*o))),
            "{c:?} is the largest share of no segment"
        );
    }
}
