//! The layout of `zcoach rerun`: the map with every path on the left, the trial against the
//! expert by distance under it, then the event log, the zpd bars and the steering spectra; on the right the control time series
//! (steering; throttle and brake; the alphas; the speed). No tabs: every view is on screen at
//! once, so that each can be looked at (and photographed) as it opens. Queries end in `/**`,
//! the only wildcard rerun's entity-path filters have.

use anyhow::{Context, Result};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial2DView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{LogMsg, StoreKind};
use rerun::external::re_sdk_types::blueprint::archetypes::{EntityBehavior, VisualBounds2D};
use rerun::external::re_sdk_types::datatypes::{Range1D, Range2D};
use rerun::{
    AsComponents, EntityPath, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch,
};

/// The views' names, as the viewer shows them (the view check finds them by name).
pub const VIEWS: [&str; 9] = [
    "Track",
    "By distance",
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
    layout().0
}

/// The layout, and the properties of its views that the Rust blueprint API cannot set: the
/// by-distance view's bounds.
fn layout() -> (Blueprint, Vec<ViewProperty>) {
    let map = Spatial2DView::new("Track")
        .with_origin("/")
        .with_contents(["+ /map/**"]);
    let spectra: ContainerLike = Spatial2DView::new("Steering spectra")
        .with_origin("/")
        .with_contents(["+ /spectra/**"])
        .into();
    let spectra_bounds = view_path(&spectra)
        .map(|p| ViewProperty::new(p, "VisualBounds2D", &crate::spectra::SpectrumPlot::bounds()));
    let below_map = Horizontal::new([
        TextLogView::new("Events").with_origin("/events").into(),
        // Bars named by channel on a 2-D canvas (`zpd`): a bar chart named them by entity
        // path in a legend over the bars.
        Spatial2DView::new("zpd scores").with_origin("/zpd").into(),
        spectra,
    ])
    .with_column_shares([0.4, 0.18, 0.42]);
    // A trial against the expert by distance (`by_distance`): the trial under the time cursor.
    let distance: ContainerLike = Spatial2DView::new("By distance")
        .with_origin("/distance")
        .into();
    let [x, y] = crate::by_distance::SCENE;
    let bounds = VisualBounds2D::new(Range2D {
        x_range: Range1D(x),
        y_range: Range1D(y),
    });
    let properties = view_path(&distance)
        .map(|p| ViewProperty::new(p, "VisualBounds2D", &bounds))
        .into_iter()
        .chain(spectra_bounds)
        .collect();
    let left =
        Vertical::new([map.into(), distance, below_map.into()]).with_row_shares([0.4, 0.31, 0.29]);
    let right = Vertical::new([
        series("Steering", "/series/steer"),
        series("Throttle and brake", "/series/pedals"),
        series("Alpha", "/series/alpha"),
        series("Speed", "/series/speed"),
    ]);
    let blueprint =
        full_window(Horizontal::new([left.into(), right.into()]).with_column_shares([0.6, 0.4]))
            .with_time_panel(time_following());
    (blueprint, properties)
}

/// A layout of exactly these views, the blueprint and selection panels collapsed so that the
/// views get the whole window.
pub(crate) fn full_window(root: impl Into<ContainerLike>) -> Blueprint {
    Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

/// The time panel on `sim_time`, following the newest time: a live view shows the newest
/// tick (a spawned viewer used to sit paused at +0 s: issue 21, item 11), and a finished
/// recording opens at its end with the whole session behind it, not playing from +0 s.
pub(crate) fn time_following() -> TimePanel {
    TimePanel::new()
        .with_timeline(crate::SIM_TIME)
        .with_play_state(rerun::blueprint::components::PlayState::Following)
}

/// Sends the blueprint, made active.
pub fn send_blueprint(rec: &RecordingStream) -> Result<()> {
    let (blueprint, properties) = layout();
    send_active_with(rec, blueprint, &properties)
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

/// A view's property that rerun 0.36's Rust blueprint API cannot set (`View::add_property` is
/// crate-private there; its Python API sets them): the archetype is logged at
/// `view/<id>/<name>` of the blueprint's own store, the path the viewer reads it from.
pub struct ViewProperty {
    /// The view's blueprint path (`view/<id>`), from [`view_path`].
    pub view: EntityPath,
    /// The archetype's name (`EyeControls3D`), or the path under the view of an entity's
    /// override (`ViewContents/overrides/<entity>/visualizers`).
    pub name: String,
    pub batches: Vec<SerializedComponentBatch>,
}

impl ViewProperty {
    pub fn new(view: EntityPath, name: &str, archetype: &dyn AsComponents) -> Self {
        Self {
            view,
            name: name.to_owned(),
            batches: archetype.as_serialized_batches(),
        }
    }

    /// `behaviour` (visible, interactive) for `entity` and what is under it in the view,
    /// where rerun's Python API logs an `EntityBehavior` override (the Rust API cannot).
    pub fn entity_behaviour(view: EntityPath, entity: &str, behaviour: &EntityBehavior) -> Self {
        let entity = entity.trim_start_matches('/');
        Self::new(
            view,
            &format!("ViewContents/overrides/{entity}/visualizers"),
            behaviour,
        )
    }
}

/// The blueprint path of a view (None for a container).
pub fn view_path(view: &ContainerLike) -> Option<EntityPath> {
    match view {
        ContainerLike::View(v) => Some(v.blueprint_path()),
        _ => None,
    }
}

/// Sends `blueprint` as the active and default layout with `properties` added to its views:
/// the blueprint is made by rerun (into memory), the properties logged into the same
/// blueprint store, and the whole sent before the command that activates it.
pub fn send_active_with(
    rec: &RecordingStream,
    blueprint: Blueprint,
    properties: &[ViewProperty],
) -> Result<()> {
    let app = rec
        .store_info()
        .map(|info| info.application_id().clone())
        .context("the recording has no application id")?;
    let (made, storage) = RecordingStreamBuilder::new(app.clone())
        .send_properties(false)
        .memory()?;
    send_active(&made, blueprint)?;
    let mut messages = Vec::new();
    let mut activation = None;
    for m in storage.take() {
        match m {
            LogMsg::BlueprintActivationCommand(c) => activation = Some(c),
            m if m.store_id().kind() == StoreKind::Blueprint => messages.push(m),
            _ => {}
        }
    }
    let activation = activation.context("rerun made a blueprint without its activation")?;
    let (extra, extra_storage) = RecordingStreamBuilder::new(app)
        .recording_id(activation.blueprint_id.recording_id().clone())
        .blueprint()
        .send_properties(false)
        .memory()?;
    extra.set_time_sequence("blueprint", 0);
    for p in properties {
        extra.log_serialized_batches(
            format!("{}/{}", p.view, p.name),
            false,
            p.batches.iter().cloned(),
        )?;
    }
    messages.extend(
        extra_storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..))),
    );
    rec.send_blueprint(messages, activation);
    Ok(())
}
