#!/usr/bin/env python3
"""Reads the two .rrd files the live viewer wrote for one session (`zcoach up --view
DRIVER.rrd --experimenter-view EXPERIMENTER.rrd`) back with the rerun-sdk Python package of
the crate's version and checks them against the session's MCAP (decoded by
mcap-ros2-support). In each file: one car pose (2-D and 3-D) and one speed per recorded tick,
a dashboard per tick, the coach's log with every trial start and everything the coach said,
the event log with a line per coach event (trial starts and ends, zpd, skill, session end),
thing the coach said, sim event (but trial-over) and process event, the zpd scores each time
the coach sent them, the expert's line (2-D and 3-D) drawn at the start of every trial
(`--expert-line always`, the default and the paper's) or of every assisted trial and cleared
at the others' (`assisted`). The driver's blueprint: six views, the 3-D eye following the
camera behind the car (EyeControls3D's tracking entity); the experimenter's: ten views, the
track view drawing y up (a y-mirror between its origin and the map); the driver's coach panel
starting with the newest line of the coach's log; both time panels following the newest
sim_time. Exits non-zero on any
difference.

usage: check_live_rrd.py DRIVER.rrd EXPERIMENTER.rrd SESSION.mcap [always|assisted]
"""

import collections
import sys

import rerun as rr
import rerun.experimental as rrx
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

EYE = "/live/world/car/eye"
TRIAL_START, ZPD_SCORES, TRIAL_OVER = 0, 2, 5


def session_counts(recording):
    """Messages per kind, and per trial (its start tick, assisted or not)."""
    n = collections.Counter()
    trials = {}
    with open(recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, channel, _m, msg in reader.iter_decoded_messages(
                topics=["sim/state", "coach/command", "coach/feedback", "coach/event", "sim/event",
                        "system/event"]):
            t = channel.topic
            if t == "coach/command":
                if msg.finished == 0:
                    trials[msg.trial] = (msg.tick,
                                         max(msg.alpha_steer, msg.alpha_throttle, msg.alpha_brake) > 0)
            elif t == "coach/event":
                n["zpd"] += msg.kind == ZPD_SCORES
                n["decisions"] += msg.kind != TRIAL_START
            elif t == "sim/event":
                n["sim events"] += msg.kind != TRIAL_OVER
            else:
                n[t] += 1
    return n, trials


def period_ns(recording):
    """The control period of the session (its metadata's rate), in ns."""
    with open(recording, "rb") as f:
        for m in make_reader(f).iter_metadata():
            if m.name == "run" and "rate_hz" in m.metadata:
                return round(1e9 / float(m.metadata["rate_hz"]))
    raise SystemExit(f"check_live_rrd: {recording} has no run metadata with rate_hz")


def blueprint_of(reader):
    """(views, tracking entities of EyeControls3D) of the first blueprint."""
    views, tracking = set(), []
    blueprints = reader.blueprints()
    if not blueprints:
        return views, tracking
    for chunk in reader.store(store=blueprints[0]).stream():
        path = chunk.entity_path
        if path.startswith("/view/") and path.count("/") == 2:
            views.add(path)
        if path.endswith("/EyeControls3D"):
            batch = chunk.to_record_batch()
            if "EyeControls3D:tracking_entity" in batch.schema.names:
                for v in batch.column("EyeControls3D:tracking_entity").to_pylist():
                    tracking += v if isinstance(v, list) else [v]
    return views, tracking


def still_entities(reader):
    """Entities a view of the first blueprint makes non-interactive (an EntityBehavior
    override with interactive false: no hover tooltip)."""
    out = set()
    blueprints = reader.blueprints()
    if not blueprints:
        return out
    marker = "/ViewContents/overrides/"
    for chunk in reader.store(store=blueprints[0]).stream():
        path = chunk.entity_path
        if marker not in path or not path.endswith("/visualizers"):
            continue
        batch = chunk.to_record_batch()
        if "EntityBehavior:interactive" not in batch.schema.names:
            continue
        values = batch.column("EntityBehavior:interactive").to_pylist()
        values = [v[0] if isinstance(v, list) and v else v for v in values]
        if values and values[-1] is False:
            entity = path.split(marker, 1)[1][: -len("/visualizers")]
            out.add("/" + entity)
    return out


def view_origins(reader):
    """{view name: its space origin} of the first blueprint."""
    out = {}
    blueprints = reader.blueprints()
    if not blueprints:
        return out
    for chunk in reader.store(store=blueprints[0]).stream():
        path = chunk.entity_path
        if not (path.startswith("/view/") and path.count("/") == 2):
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        name_col = next((c for c in names if c.endswith(":display_name")), None)
        origin_col = next((c for c in names if c.endswith(":space_origin")), None)
        if name_col and origin_col:
            for name, origin in zip(batch.column(name_col).to_pylist(),
                                    batch.column(origin_col).to_pylist()):
                name = name[0] if isinstance(name, list) else name
                origin = origin[0] if isinstance(origin, list) else origin
                if name is not None and origin is not None:
                    out[name] = origin
    return out


def mirror_y_entities(reader):
    """Entities whose static Transform3D scales y by -1 (the y-up mirror)."""
    out = set()
    for chunk in reader.stream():
        batch = chunk.to_record_batch()
        if "Transform3D:scale" not in batch.schema.names:
            continue
        for v in batch.column("Transform3D:scale").to_pylist():
            v = v[0] if v and isinstance(v[0], list) else v
            if v and len(v) == 3 and v[1] < 0:
                out.add(chunk.entity_path)
    return out


def time_panel_of(reader):
    """(timeline, play state) the first blueprint's time panel asks for."""
    timeline = play = None
    blueprints = reader.blueprints()
    if not blueprints:
        return timeline, play
    for chunk in reader.store(store=blueprints[0]).stream():
        if chunk.entity_path != "/time_panel":
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if not name.endswith((":timeline", ":play_state")):
                continue
            values = [v for v in batch.column(name).to_pylist() if v is not None]
            values = [v[0] if isinstance(v, list) and v else v for v in values]
            if name.endswith(":timeline") and values:
                timeline = values[-1]
            if name.endswith(":play_state") and values:
                play = values[-1]
    return timeline, play


def check_follows_newest_time(rrd, bad):
    """The view follows the newest sim_time (a spawned viewer sat paused at +0 s: issue 21,
    item 11). PlayState: Paused 1, Playing 2, Following 3."""
    timeline, play = time_panel_of(rrx.RrdReader(rrd))
    if timeline != "sim_time" or play not in (3, "Following"):
        bad.append(f"{rrd}: the time panel is on {timeline!r} with play state {play!r}, "
                   "expected sim_time, following")


def check_map_is_y_up(rrd, bad):
    """The track view draws y up: a y-mirror lies strictly between its origin and the map's
    entities (a view ignores its own origin's transform: issue 21, item 10)."""
    reader = rrx.RrdReader(rrd)
    origin = view_origins(reader).get("Track")
    mirrors = mirror_y_entities(reader)
    car = "/live/map/car"
    applied = [m for m in mirrors
               if origin is not None and (car + "/").startswith(m.rstrip("/") + "/")
               and m.rstrip("/") != origin.rstrip("/") and m.startswith(origin.rstrip("/") + "/")]
    if not applied:
        bad.append(f"{rrd}: the Track view (origin {origin!r}) draws y down: no y-mirror between "
                   f"its origin and {car} (mirrors at {sorted(mirrors)})")
    return origin


def line_per_trial(reader, entity, strips):
    """{start time (ns): True when the line was drawn, False when cleared} of `entity`."""
    out = {}
    for chunk in reader.stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        times = batch.column("sim_time").cast("int64").to_pylist()
        for column, drawn in [(strips, True), ("Clear:is_recursive", False)]:
            if column in batch.schema.names:
                for t, v in zip(times, batch.column(column).to_pylist()):
                    if v is not None:
                        out[t] = drawn
    return out


def last_text(reader, entity, column):
    """The text `entity` shows at the recording's end: its row of the latest time."""
    rows = []
    for chunk in reader.stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if column not in batch.schema.names:
            continue
        times = batch.column("sim_time").cast("int64").to_pylist()
        for k, (t, v) in enumerate(zip(times, batch.column(column).to_pylist())):
            if v is not None:
                rows.append((t, k, v[0] if isinstance(v, list) else v))
    return max(rows)[2] if rows else None


def all_texts(reader, entity, column):
    """Every text `entity` showed, in file order."""
    out = []
    for chunk in reader.stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if column in batch.schema.names:
            out += [v[0] if isinstance(v, list) else v for v in batch.column(column).to_pylist()
                    if v is not None]
    return out


def check_corners(driver, experimenter, bad):
    """Issue 22: the experimenter's Corners panel gets each corner's numbers at its end, the
    driver's dashboard the corner and what it cost ("T1 +0.7 s"), both maps the corners' names.
    The session's strong-SA trial drives past T1's end (821 m; T1 ends at 810 m)."""
    exp, drv = rrx.RrdReader(experimenter), rrx.RrdReader(driver)
    panels = all_texts(exp, "/live/corners", "TextDocument:text")
    finished = [p for p in panels if p.startswith("## T1: ") and "in the 1 corners so far" in p]
    if not finished:
        bad.append(f"{experimenter}: the Corners panel never showed T1's numbers: {panels[:3]}")
    if view_origins(exp).get("Corners") != "/live/corners":
        bad.append(f"{experimenter}: no Corners view on /live/corners")
    dash = [t for t in all_texts(drv, "/live/dashboard", "TextDocument:text") if "\n### T1 " in t]
    if not dash:
        bad.append(f"{driver}: the dashboard never said what T1 cost")
    for rrd, reader in ((driver, drv), (experimenter, exp)):
        names = all_texts(reader, "/live/map/corners", "Points2D:labels")
        if not names:
            bad.append(f"{rrd}: no corner names on the live map")
    return len(finished), dash[0].split("### ")[1].split("\n")[0] if dash else None


def check_newest_coach_line_on_top(rrd, bad):
    """The driver's coach panel starts with the newest line of the coach's log (a log view
    scrolled it off its panel: issue 21, item 13)."""
    reader = rrx.RrdReader(rrd)
    newest = last_text(reader, "/live/coach", "TextLog:text")
    panel = last_text(reader, "/live/coach_words", "TextDocument:text")
    if newest is None or panel is None or not panel.startswith(f"## {newest}\n"):
        bad.append(f"{rrd}: the coach panel does not start with the newest line {newest!r}: "
                   f"{panel!r}")
    if view_origins(reader).get("Coach") != "/live/coach_words":
        bad.append(f"{rrd}: the driver's Coach view is not the panel /live/coach_words")
    return newest


def check(rrd, n, trials, want_views, bad, only_assisted):
    states, feedback = n["sim/state"], n["coach/feedback"]
    shown = {t: (a or not only_assisted) for t, (_, a) in trials.items()}
    drawn = sum(shown.values())
    reader = rrx.RrdReader(rrd)
    rows = collections.Counter()
    for chunk in reader.stream():
        rows[chunk.entity_path] += chunk.num_rows
    archetypes = collections.defaultdict(set)
    for c in reader.store().schema().component_columns():
        if c.archetype:
            archetypes[c.entity_path].add(c.archetype.split(".")[-1])

    def expect(entity, count, *kinds):
        for kind in kinds:
            if kind not in archetypes.get(entity, set()):
                bad.append(f"{rrd}: {entity}: no {kind} (has {sorted(archetypes.get(entity, []))})")
        if rows[entity] != count:
            bad.append(f"{rrd}: {entity}: {rows[entity]} rows, expected {count}")

    line_kinds = ["Clear"] if drawn < len(trials) else []
    expect("/live/map/car", states, "Arrows2D")
    # The 3-D car: its box (static) and a pose per tick.
    expect("/live/world/car", states + 1, "Boxes3D", "Transform3D")
    expect(EYE, 2, "Pinhole", "Transform3D")
    expect("/live/series/speed", states + 1, "Scalars")
    expect("/live/dashboard", states, "TextDocument")
    expect("/live/coach", len(trials) + feedback, "TextLog")
    expect("/live/coach_words", len(trials) + feedback, "TextDocument")
    # A trial's start is told once, from its command.
    expect("/live/events", len(trials) + n["decisions"] + feedback + n["sim events"]
           + n["system/event"], "TextLog")
    expect("/live/trial", len(trials), "TextDocument")
    expect("/live/zpd/bars", n["zpd"], "Boxes2D")
    # Before the first scores, a note saying when they come; then a label per score.
    expect("/live/zpd/labels", n["zpd"] + 1, "Points2D")
    expect("/live/map/track/expert_line", len(trials), "LineStrips2D", *line_kinds)
    expect("/live/world/expert_line", len(trials), "LineStrips3D", *line_kinds)
    # Trial by trial: drawn at each trial's start that shows it, cleared at every other's.
    want = {tick * n["period_ns"]: shown[t] for t, (tick, _) in trials.items()}
    for entity, strips in [("/live/map/track/expert_line", "LineStrips2D:strips"),
                           ("/live/world/expert_line", "LineStrips3D:strips")]:
        got = line_per_trial(reader, entity, strips)
        if got != want:
            bad.append(f"{rrd}: {entity} per trial start (ns: drawn) {got}, expected {want}")
    for mesh in ["lane", "verges", "embankments"]:
        expect(f"/live/world/road/{mesh}", 1, "Mesh3D")
    views, tracking = blueprint_of(reader)
    if len(views) != want_views:
        bad.append(f"{rrd}: the blueprint has {len(views)} views, expected {want_views}")
    return len(views), tracking


def main():
    driver, experimenter, recording = sys.argv[1:4]
    only_assisted = (sys.argv[4:5] or ["always"])[0] == "assisted"
    n, trials = session_counts(recording)
    n["period_ns"] = period_ns(recording)
    bad = []
    if sum(a for _, a in trials.values()) in (0, len(trials)):
        bad.append("the session needs assisted and unassisted trials to check the expert line")
    if n["zpd"] == 0:
        bad.append("the coach never sent zpd scores: nothing to check the bars against")
    driver_views, tracking = check(driver, n, trials, 6, bad, only_assisted)
    if tracking != [EYE]:
        bad.append(f"{driver}: the 3-D eye tracks {tracking}, expected [{EYE!r}]")
    # A pointer resting on the road showed a tooltip with axis lines across it (issue 21, 13).
    if "/live/world" not in still_entities(rrx.RrdReader(driver)):
        bad.append(f"{driver}: the road (/live/world) still answers the mouse (hover tooltips)")
    experimenter_views, _ = check(experimenter, n, trials, 10, bad, only_assisted)
    map_origin = check_map_is_y_up(experimenter, bad)
    newest = check_newest_coach_line_on_top(driver, bad)
    corner_panels, corner_line = check_corners(driver, experimenter, bad)
    for rrd in (driver, experimenter):
        check_follows_newest_time(rrd, bad)
    if bad:
        print(f"{len(bad)} problems in the live .rrd files (rerun-sdk {rr.__version__}):")
        for b in bad:
            print("  " + b)
        return 1
    print(f"live .rrd files read back by rerun-sdk {rr.__version__}: {n['sim/state']} car poses "
          f"(2-D and 3-D) and dashboards for {n['sim/state']} ticks, {len(trials)} trials "
          f"({sum(a for _, a in trials.values())} assisted; the expert line drawn at the start of "
          f"{'each assisted one and cleared at the others' if only_assisted else 'every one'}), "
          f"{n['coach/feedback']} things the coach said, {n['zpd']} zpd scores; the driver's "
          f"{driver_views} views with the eye behind the car, the experimenter's {experimenter_views} "
          f"(its track view from {map_origin}, the map below it mirrored to y up); the driver's "
          f"coach panel ends with the newest line on top ({newest!r}); T1's numbers on the Corners "
          f"panel {corner_panels} time(s), on the dashboard {corner_line!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
