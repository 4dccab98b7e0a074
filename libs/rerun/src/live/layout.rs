//! The two live layouts. The driver's: the road from behind the car in 3-D (the eye follows a
//! camera fixed behind the car, `EyeControls3D` with a tracking entity), the dashboard (lap
//! timer, speed, time to the expert), the coach's words, and the control sidebar. The
//! experimenter's: the whole track from above with the car and the trial's path so far, the
//! trial (stage, mode, skill), the event log, the zpd scores and the time series. Each is a
//! recording's blueprint of its own (`zcoach-viewer --view` and `--experimenter-view`), so
//! that the two people can watch on two screens, and every view is on screen at once.

use crate::blueprint::{
    ViewProperty, full_window, send_active_with, series, time_following, view_path,
};
use anyhow::{Context, Result};
use rerun::RecordingStream;
use rerun::blueprint::components::{Eye3DKind, PanelState};
use rerun::blueprint::{
    Horizontal, Spatial2DView, Spatial3DView, TextDocumentView, TextLogView, Vertical,
};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    EntityBehavior, EyeControls3D, LineGrid3D,
};

/// Who the layout is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    Driver,
    Experimenter,
}

/// The driver's views, by name.
pub const DRIVER_VIEWS: [&str; 6] = [
    "Road",
    "Dashboard",
    "Coach",
    "Steering",
    "Throttle and brake",
    "Alpha",
];

/// The experimenter's views, by name.
pub const EXPERIMENTER_VIEWS: [&str; 10] = [
    "Track",
    "Trial",
    "Corners",
    "Events",
    "zpd scores",
    "Speed",
    "Time to the expert",
    "Steering",
    "Throttle and brake",
    "Alpha",
];

/// The camera the driver's eye follows (a child of the car).
pub const EYE: &str = "/live/world/car/eye";

impl Layout {
    /// The views of this layout, by name.
    pub fn views(self) -> &'static [&'static str] {
        match self {
            Layout::Driver => &DRIVER_VIEWS,
            Layout::Experimenter => &EXPERIMENTER_VIEWS,
        }
    }

    /// The rerun application the layout's recording belongs to (a blueprint is per
    /// application: two layouts in one viewer need two).
    pub fn application(self) -> &'static str {
        match self {
            Layout::Driver => "zcoach-live",
            Layout::Experimenter => "zcoach-live-experimenter",
        }
    }

    /// Sends this layout as the recording's active blueprint.
    pub fn send(self, rec: &RecordingStream) -> Result<()> {
        match self {
            Layout::Driver => send_driver(rec),
            Layout::Experimenter => {
                crate::blueprint::send_active(rec, experimenter())?;
                Ok(())
            }
        }
    }
}

fn send_driver(rec: &RecordingStream) -> Result<()> {
    let road = Spatial3DView::new(DRIVER_VIEWS[0])
        .with_origin("/live/world")
        .with_contents(["+ $origin/**"])
        .into();
    let eye = EyeControls3D::new()
        .with_kind(Eye3DKind::FirstPerson)
        .with_tracking_entity(EYE);
    let road_path = view_path(&road).context("the road is a view")?;
    // The grid lies at z = 0, over a circuit below sea level it would hang in the sky.
    let grid = LineGrid3D::new().with_visible(false);
    // Nothing in the road answers the mouse: a pointer resting on the view showed a tooltip
    // with axis lines across the road (issue 21, item 13).
    let still = EntityBehavior::new().with_interactive(false);
    let properties = [
        ViewProperty::new(road_path.clone(), "EyeControls3D", &eye),
        ViewProperty::new(road_path.clone(), "LineGrid3D", &grid),
        ViewProperty::entity_behaviour(road_path, "/live/world", &still),
    ];
    let below = Horizontal::new([
        TextDocumentView::new(DRIVER_VIEWS[1])
            .with_origin("/live/dashboard")
            .into(),
        // The newest line on top (a log view scrolled it off its panel: issue 21, item 13).
        TextDocumentView::new(DRIVER_VIEWS[2])
            .with_origin("/live/coach_words")
            .into(),
    ])
    .with_column_shares([0.4, 0.6]);
    let left = Vertical::new([road, below.into()]).with_row_shares([0.72, 0.28]);
    let sidebar = Vertical::new([
        series(DRIVER_VIEWS[3], "/live/series/steer"),
        series(DRIVER_VIEWS[4], "/live/series/pedals"),
        series(DRIVER_VIEWS[5], "/live/series/alpha"),
    ]);
    // The driver has no use for the timeline: the time panel is folded away.
    let blueprint =
        full_window(Horizontal::new([left.into(), sidebar.into()]).with_column_shares([0.7, 0.3]))
            .with_time_panel(time_following().with_state(PanelState::Collapsed));
    send_active_with(rec, blueprint, &properties)
}

fn experimenter() -> rerun::blueprint::Blueprint {
    let v = &EXPERIMENTER_VIEWS;
    let below = Horizontal::new([
        TextDocumentView::new(v[1])
            .with_origin("/live/trial")
            .into(),
        // The last corner against the expert and the time lost per corner so far (`corners`).
        TextDocumentView::new(v[2])
            .with_origin("/live/corners")
            .into(),
        TextLogView::new(v[3]).with_origin("/live/events").into(),
        Spatial2DView::new(v[4]).with_origin("/live/zpd").into(),
    ])
    .with_column_shares([0.18, 0.3, 0.3, 0.22]);
    let left = Vertical::new([
        // The origin is the map's parent: a view ignores its origin's own transform, so with
        // the origin at `/live/map` the y-up mirror logged there was lost and the map showed
        // upside down (issue 21, item 10).
        Spatial2DView::new(v[0])
            .with_origin("/live")
            .with_contents(["+ /live/map/**"])
            .into(),
        below.into(),
    ])
    .with_row_shares([0.65, 0.35]);
    let right = Vertical::new([
        series(v[5], "/live/series/speed"),
        series(v[6], "/live/series/delta"),
        series(v[7], "/live/series/steer"),
        series(v[8], "/live/series/pedals"),
        series(v[9], "/live/series/alpha"),
    ]);
    full_window(Horizontal::new([left.into(), right.into()]).with_column_shares([0.58, 0.42]))
        .with_time_panel(time_following())
}
