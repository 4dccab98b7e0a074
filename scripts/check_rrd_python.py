#!/usr/bin/env python3
"""Reads an .rrd written by `zcoach rerun` back with the rerun-sdk Python package of the
crate's version, and checks that it holds the entities of the README (track edges, expert
line, each trial's path and lane invasions, the control and alpha time series with one row
per recorded message, events, zpd bars, spectra) and a blueprint. Message counts come from
the independent Python mcap reader. Exits non-zero on any difference.

usage: check_rrd_python.py ZCOACH_BINARY RECORDING.mcap
"""

import collections
import os
import subprocess
import sys
import tempfile

import rerun as rr
import rerun.experimental as rrx
from mcap.reader import make_reader


def main():
    zcoach, recording = sys.argv[1], sys.argv[2]
    counts = collections.Counter()
    trials = set()
    participant = session = None
    with open(recording, "rb") as f:
        reader = make_reader(f)
        for md in reader.iter_metadata():
            if md.name == "session":
                participant = md.metadata["participant"]
                session = md.metadata["session"]
        for _schema, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            if channel.topic == "sim/state":
                # trial: uint32 after 18 float64/uint64 fields (CDR header 4 bytes).
                trials.add(int.from_bytes(message.data[4 + 18 * 8 : 4 + 18 * 8 + 4], "little"))
    with tempfile.TemporaryDirectory() as d:
        rrd = os.path.join(d, "out.rrd")
        subprocess.run([zcoach, "rerun", recording, "--save", rrd], check=True, capture_output=True)
        reader = rrx.RrdReader(rrd)
        rows = collections.Counter()
        archetypes = collections.defaultdict(set)
        for chunk in reader.stream():
            rows[chunk.entity_path] += chunk.num_rows
        schema = reader.store().schema()
        for c in schema.component_columns():
            archetypes[c.entity_path].add(c.archetype)
        blueprint = reader.store(store=reader.blueprints()[0]).schema() if reader.blueprints() else None

    bad = []

    def expect(entity, archetype, n=None):
        if archetype not in {a.split(".")[-1] for a in archetypes.get(entity, set()) if a}:
            bad.append(f"{entity}: no {archetype} (has {sorted(archetypes.get(entity, []))})")
        elif n is not None and rows[entity] != n:
            bad.append(f"{entity}: {rows[entity]} rows, expected {n}")

    k = f"{participant}/{session}"
    expect("/map/track/edges", "LineStrips2D")
    expect("/map/track/expert_line", "LineStrips2D")
    expect("/spectra/expert", "LineStrips2D")
    expect("/spectra/axes", "LineStrips2D")
    expect("/map", "Transform3D")
    for t in sorted(trials):
        for what, arch in [("path", "LineStrips2D"), ("label", "Points2D"), ("end", "Points2D"), ("lane_invasions", "Points2D"),
                           ("off_track", "Points2D"), ("feedback", "Points2D")]:
            expect(f"/map/sessions/{k}/trial_{t + 1:02}/{what}", arch)
        expect(f"/spectra/{k}/trial_{t + 1:02}", "LineStrips2D")
    # Time series: one row per message, and one for the series' static style.
    for who, topic in [("student", "input/student"), ("agent", "sa/agent"), ("applied", "sa/applied")]:
        expect(f"/series/steer/{k}/steer/{who}", "Scalars", counts[topic] + 1)
        for ch in ["throttle", "brake"]:
            expect(f"/series/pedals/{k}/{ch}/{who}", "Scalars", counts[topic] + 1)
    for ch in ["steer", "throttle", "brake"]:
        expect(f"/series/alpha/{k}/{ch}", "Scalars", counts["sa/applied"] + 1)
    expect(f"/zpd/{k}/labels", "Points2D")
    expect(f"/series/speed/{k}", "Scalars", counts["sim/state"] + 1)
    expect(f"/map/sessions/{k}/car", "Arrows2D", counts["sim/state"])
    expect(f"/map/sessions/{k}/car_dot", "Points2D", counts["sim/state"])
    expect(f"/events/{k}", "TextLog")
    # By distance: the static panels, the expert's lap, the corners (also on the map), and a
    # row per trial of each of the trial's lines.
    for e in ["/distance/frame", "/distance/corners", "/distance/expert/speed", "/distance/expert/brake"]:
        expect(e, "LineStrips2D", 1)
    expect("/distance/corners/names", "Points2D", 1)
    expect("/map/corners", "Points2D", 1)
    for what in ["speed", "throttle", "brake", "steer", "delta"]:
        expect(f"/distance/sessions/{k}/lap/{what}", "LineStrips2D", len(trials))
    p = k
    if blueprint is None:
        bad.append("no blueprint in the .rrd")
    else:
        entities = {c.entity_path for c in blueprint.component_columns()}
        views = {e for e in entities if e.startswith("/view/") and e.count("/") == 2}
        if "/viewport" not in entities or len(views) < 9:
            bad.append(f"blueprint has {len(views)} views, viewport: {'/viewport' in entities}")
    if bad:
        print(f"{len(bad)} problems in the .rrd (rerun-sdk {rr.__version__}):")
        for b in bad:
            print("  " + b)
        return 1
    print(f"rrd read back by rerun-sdk {rr.__version__}: {len(archetypes)} entities of {p}'s "
          f"{len(trials)} trials as expected, blueprint with {len(views)} views")
    return 0


if __name__ == "__main__":
    sys.exit(main())
