#!/usr/bin/env python3
"""Reads an .rrd written by the live viewer (`zcoach up --view FILE.rrd`) back with the
rerun-sdk Python package of the crate's version and checks it against the session's MCAP
(decoded by mcap-ros2-support): one car pose and one speed per recorded tick, the coach's log
with every trial start and everything the coach said, the expert's line drawn at the start of
each assisted trial and cleared at the start of each other one, and a blueprint of seven views.
Exits non-zero on any difference.

usage: check_live_rrd.py LIVE.rrd SESSION.mcap
"""

import collections
import sys

import rerun as rr
import rerun.experimental as rrx
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main():
    rrd, recording = sys.argv[1], sys.argv[2]
    states = feedback = 0
    trials = {}
    with open(recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, channel, _m, msg in reader.iter_decoded_messages(
                topics=["sim/state", "coach/command", "coach/feedback"]):
            if channel.topic == "sim/state":
                states += 1
            elif channel.topic == "coach/feedback":
                feedback += 1
            elif msg.finished == 0:
                trials[msg.trial] = max(msg.alpha_steer, msg.alpha_throttle, msg.alpha_brake) > 0
    assisted = sum(trials.values())
    reader = rrx.RrdReader(rrd)
    rows = collections.Counter()
    for chunk in reader.stream():
        rows[chunk.entity_path] += chunk.num_rows
    archetypes = collections.defaultdict(set)
    for c in reader.store().schema().component_columns():
        if c.archetype:
            archetypes[c.entity_path].add(c.archetype.split(".")[-1])
    bad = []

    def expect(entity, n, archetype):
        if archetype not in archetypes.get(entity, set()):
            bad.append(f"{entity}: no {archetype} (has {sorted(archetypes.get(entity, []))})")
        if rows[entity] != n:
            bad.append(f"{entity}: {rows[entity]} rows, expected {n}")

    expect("/live/map/car", states, "Arrows2D")
    expect("/live/series/speed", states + 1, "Scalars")
    expect("/live/coach", len(trials) + feedback, "TextLog")
    expect("/live/map/track/expert_line", len(trials), "LineStrips2D" if assisted else "Clear")
    if assisted < len(trials) and "Clear" not in archetypes.get("/live/map/track/expert_line", set()):
        bad.append("the expert line is never cleared, though some trials are unassisted")
    if assisted == 0:
        bad.append("the session has no assisted trial: nothing to check the expert line against")
    blueprints = reader.blueprints()
    views = set()
    if blueprints:
        entities = {c.entity_path for c in reader.store(store=blueprints[0]).schema().component_columns()}
        views = {e for e in entities if e.startswith("/view/") and e.count("/") == 2}
    if len(views) < 7:
        bad.append(f"the blueprint has {len(views)} views, expected 7")
    if bad:
        print(f"{len(bad)} problems in the live .rrd (rerun-sdk {rr.__version__}):")
        for b in bad:
            print("  " + b)
        return 1
    print(f"live .rrd read back by rerun-sdk {rr.__version__}: {states} car poses for {states} ticks, "
          f"{len(trials)} trials ({assisted} assisted; the expert line set at each start, drawn and cleared), "
          f"{feedback} things the coach said, {len(views)} views")
    return 0


if __name__ == "__main__":
    sys.exit(main())
