#!/usr/bin/env python3
"""Decodes Z-COACH recordings with the independent Python readers (`mcap` and
`mcap-ros2-support`, from the schema text in the file alone) and compares every field of
every message with what the Rust side decodes (`zcoach mcap cat`). Also checks the session
metadata and the study config attachment. Exits non-zero on any difference.

usage: check_mcap_python.py ZCOACH_BINARY FILE.mcap [FILE.mcap ...]
"""

import json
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


def check(zcoach, path):
    cat = subprocess.run([zcoach, "mcap", "cat", path], capture_output=True, check=True, text=True)
    rust = {}
    for line in cat.stdout.splitlines():
        m = json.loads(line)
        rust[(m["topic"], m["sequence"])] = m
    problems = []
    seen = 0
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            key = (channel.topic, message.sequence)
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
