//! The layout of `zcoach rerun`: the map with every path on the left, the event log, the
//! zpd bars and the steering spectra under it; on the right the control time series
//! (steering; throttle and brake; the alphas; the speed). No tabs: every view is on screen at
//! once, so that each can be looked at (and photographed) as it opens. Queries end in `/**`,
//! the only wildcard rerun's entity-path filters have.

use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal,
    SelectionPanel, Spatial2DView, TextLogView, TimeSeriesView, Vertical,
};

/// The views' names, as the viewer shows them (the view check finds them by name).
pub const VIEWS: [&str; 8] = [
    "Track",
    "Events",
    "zpd scores",
    "Steering",
    "Throttle and brake",
    "Alpha",
    "Speed",
    "Steering spectra",
];

/// A time-series view of everything under `root`.
pub(crate) fn series(name: &str, root: &str) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin(root)
        .with_contents(["+ $origin/**"])
        .into()
}

/// The layout.
pub fn blueprint() -> Blueprint {
    let map = Spatial2DView::new("Track")
        .with_origin("/")
        .with_contents(["+ /map/**"]);
    let spectra = Spatial2DView::new("Steering spectra")
        .with_origin("/")
        .with_contents(["+ /spectra/**"]);
    let below_map = Horizontal::new([
        TextLogView::new("Events").with_origin("/events").into(),
        BarChartView::new("zpd scores").with_origin("/zpd").into(),
        spectra.into(),
    ])
    .with_column_shares([0.45, 0.2, 0.35]);
    let left = Vertical::new([map.into(), below_map.into()]).with_row_shares([0.62, 0.38]);
    let right = Vertical::new([
        series("Steering", "/series/steer"),
        series("Throttle and brake", "/series/pedals"),
        series("Alpha", "/series/alpha"),
        series("Speed", "/series/speed"),
    ]);
    full_window(Horizontal::new([left.into(), right.into()]).with_column_shares([0.6, 0.4]))
}

/// A layout of exactly these views, the blueprint and selection panels collapsed so that the
/// views get the whole window.
pub(crate) fn full_window(root: impl Into<ContainerLike>) -> Blueprint {
    Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

/// Sends the blueprint, made active.
pub fn send_blueprint(rec: &RecordingStream) -> Result<()> {
    send_active(rec, blueprint())
}

/// Sends `blueprint` as the recording's active and default layout.
pub fn send_active(rec: &RecordingStream, blueprint: Blueprint) -> Result<()> {
    blueprint.send(
        rec,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}
