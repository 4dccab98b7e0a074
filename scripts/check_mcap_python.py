#!/usr/bin/env python3
"""Decodes Z-COACH recordings with the independent Python readers (`mcap` and
`mcap-ros2-support`, from the schema text in the file alone) and compares every field of
every message with what the Rust side decodes (`zcoach mcap cat`). Also checks the session
metadata and the study config attachment. Exits non-zero on any difference.

usage: check_mcap_python.py ZCOACH_BINARY FILE.mcap [FILE.mcap ...]
"""

import json
import struct
import subprocess
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def fields_of(decoded):
    out = {}
    for name in decoded.__slots__:
        value = getattr(decoded, name)
        if isinstance(value, (bytes, bytearray)):
            value = list(value)
        elif isinstance(value, (list, tuple)):
            value = list(value)
        out[name] = value
    return out


def check_viz(viz, cat_lines):
    """viz/controls and viz/car hold, per tick, the values of the Z-COACH topics they repeat;
    viz/position the car's position; viz/path one path per trial."""
    by_tick = {}
    for line in cat_lines.splitlines():
        m = json.loads(line)
        if m["topic"] in ("input/student", "sa/agent", "sa/applied", "sim/state"):
            by_tick.setdefault(m["message"]["tick"], {})[m["topic"]] = (m["log_time"], m["message"])
    problems = []
    controls = viz.get("viz/controls", [])
    if len(controls) != sum(1 for t in by_tick.values() if "sa/applied" in t):
        problems.append(f"viz/controls: {len(controls)} messages")
    ticks = {t[1]["sim/state"][0]: t[1] for t in by_tick.items() if "sim/state" in t[1]}
    for log_time, d in controls:
        t = ticks.get(log_time)
        if t is None or "sa/applied" not in t:
            problems.append(f"viz/controls at {log_time}: no tick")
            continue
        s, a, g = t["input/student"][1], t["sa/agent"][1], t["sa/applied"][1]
        want = [s["steer"], a["steer"], g["steer"], s["throttle"], a["throttle"], g["throttle"],
                s["brake"], a["brake"], g["brake"], g["alpha_steer"], g["alpha_throttle"], g["alpha_brake"]]
        if list(d.position) != want or len(d.name) != 12:
            problems.append(f"viz/controls at {log_time}: {list(d.position)} vs {want}")
    positions = viz.get("viz/position", [])
    if len(positions) != len(ticks):
        problems.append(f"viz/position: {len(positions)} messages for {len(ticks)} ticks")
    def f32(v):
        return struct.unpack("<f", struct.pack("<f", v))[0]

    for log_time, d in positions:
        st = ticks[log_time]["sim/state"][1]
        x, y, z = struct.unpack("<fff", bytes(d.data))
        if (x, y, z) != (f32(st["x"]), f32(st["y"]), 0.0):
            problems.append(f"viz/position at {log_time}: {(x, y, z)} vs {(st['x'], st['y'])}")
    trials = {t["sim/state"][1]["trial"] for t in ticks.values()}
    if len(viz.get("viz/path", [])) != len(trials):
        problems.append(f"viz/path: {len(viz.get('viz/path', []))} paths for {len(trials)} trials")
    if not controls:
        problems.append("no viz/ channels")
    return problems


def check(zcoach, path):
    cat = subprocess.run([zcoach, "mcap", "cat", path], capture_output=True, check=True, text=True)
    rust = {}
    for line in cat.stdout.splitlines():
        m = json.loads(line)
        rust[(m["topic"], m["sequence"])] = m
    problems = []
    seen = 0
    viz = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            key = (channel.topic, message.sequence)
            if channel.topic.startswith("viz/"):
                # The derived channels for viewers: decoded here, compared below with what
                # they repeat (zcoach mcap cat leaves them out).
                viz.setdefault(channel.topic, []).append((message.log_time, decoded))
                continue
            r = rust.pop(key, None)
            if r is None:
                problems.append(f"{key}: decoded by Python, not by Rust")
                continue
            if r["log_time"] != message.log_time:
                problems.append(f"{key}: log time {message.log_time} vs {r['log_time']}")
            py = fields_of(decoded)
            # zcoach prints NUL-padded text fields (uint8[N], e.g. the feedback's text) as
            # text: compare them as the UTF-8 up to the first NUL.
            for k, v in r["message"].items():
                if isinstance(v, str) and isinstance(py.get(k), list):
                    raw = bytes(py[k])
                    py[k] = raw[: raw.index(0) if 0 in raw else len(raw)].decode("utf-8")
            if py != r["message"]:
                diff = {k: (py.get(k), r["message"].get(k)) for k in set(py) | set(r["message"]) if py.get(k) != r["message"].get(k)}
                problems.append(f"{key}: fields differ (python, rust): {diff}")
            seen += 1
        for key in rust:
            problems.append(f"{key}: decoded by Rust, not by Python")
        problems += check_viz(viz, cat.stdout)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for name in ("session", "versions", "config"):
            if name not in metadata:
                problems.append(f"metadata record {name!r} missing")
        if "participant" not in metadata.get("session", {}):
            problems.append("session metadata has no participant")
        attachments = {a.name: a.data for a in reader.iter_attachments()}
        if "study.toml" not in attachments:
            problems.append("study.toml attachment missing")
        elif attachments["study.toml"].decode() != metadata.get("config", {}).get("study.toml"):
            problems.append("study.toml attachment differs from the config metadata")
    print(f"{path}: {seen} messages decoded by mcap-ros2-support, every field equal to zcoach's decoding" if not problems else f"{path}: {len(problems)} problems")
    for p in problems[:20]:
        print("  " + p)
    return not problems and seen > 0


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    zcoach = sys.argv[1]
    ok = all([check(zcoach, p) for p in sys.argv[2:]])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
