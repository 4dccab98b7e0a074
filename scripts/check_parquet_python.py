#!/usr/bin/env python3
"""Exports recordings with `zcoach export parquet` and reads the datasets back with pyarrow
(Hive partitioning) and DuckDB, comparing with the independent Python mcap reader: one row
per message in every table, the participant and trial partitions, the per-tick join, and
x / applied steering values bit for bit. Exits non-zero on any difference.

usage: check_parquet_python.py ZCOACH_BINARY RECORDING.mcap...
"""

import collections
import csv
import io
import struct
import subprocess
import sys
import tempfile

import duckdb
import pyarrow.dataset as ds
from mcap.reader import make_reader


def main():
    zcoach, files = sys.argv[1], sys.argv[2:]
    counts = collections.Counter()
    xs = {}
    steer = {}
    trials = collections.defaultdict(set)
    for path in files:
        with open(path, "rb") as f:
            reader = make_reader(f)
            participant = next(m.metadata["participant"] for m in reader.iter_metadata() if m.name == "session")
            for _s, channel, message in reader.iter_messages():
                if channel.topic.startswith("viz/"):
                    continue  # derived channels for viewers: not exported (their data is here)
                counts[channel.topic] += 1
                body = message.data[4:]
                if channel.topic == "sim/state":
                    tick, = struct.unpack_from("<Q", body, 0)
                    xs[(participant, tick)] = struct.unpack_from("<d", body, 16)[0]
                    trials[participant].add(struct.unpack_from("<I", body, 18 * 8)[0])
                if channel.topic == "sa/applied":
                    tick, = struct.unpack_from("<Q", body, 0)
                    steer[(participant, tick)] = struct.unpack_from("<d", body, 8)[0]
    bad = []
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([zcoach, "export", "parquet", *files, "--out", out], check=True, capture_output=True)
        for topic, n in sorted(counts.items()):
            name = topic.replace("/", "_")
            table = ds.dataset(f"{out}/{name}", format="parquet", partitioning="hive").to_table()
            if table.num_rows != n:
                bad.append(f"{name}: {table.num_rows} rows, {n} messages")
        state = ds.dataset(f"{out}/sim_state", format="parquet", partitioning="hive").to_table().to_pydict()
        got = {(p, t): x for p, t, x in zip(state["participant"], state["tick"], state["x"])}
        if got != xs:
            bad.append("sim_state x differs from the MCAP's")
        seen = collections.defaultdict(set)
        for p, t in zip(state["participant"], state["trial"]):
            seen[p].add(t)
        if dict(seen) != dict(trials):
            bad.append(f"trial partitions {dict(seen)} vs {dict(trials)}")
        rows = duckdb.sql(
            f"select participant, tick, applied_steer from read_parquet('{out}/ticks/*/*/*.parquet', hive_partitioning = true)"
        ).fetchall()
        joined = {(p, t): s for p, t, s in rows}
        if joined != steer:
            bad.append(f"ticks (DuckDB): {len(joined)} joined rows differ from {len(steer)} sa/applied messages")
        # The corners: one DuckDB query gives what `zcoach corners --csv` prints, per trial.
        printed = subprocess.run([zcoach, "corners", *files, "--csv"], check=True, capture_output=True,
                                 text=True).stdout
        want = collections.defaultdict(lambda: [0, 0.0])
        for r in csv.DictReader(io.StringIO(printed)):
            key = (r["participant"], int(r["trial"]))
            want[key][0] += 1
            want[key][1] += float(r["time_lost_s"])
        corner_rows = 0
        if want:
            got = duckdb.sql(
                f"select participant, trial, count(*), sum(time_lost_s) from read_parquet("
                f"'{out}/corners/*/*/*.parquet', hive_partitioning = true) group by all"
            ).fetchall()
            got = {(p, int(t)): [n, lost] for p, t, n, lost in got}
            corner_rows = sum(n for n, _ in got.values())
            if set(got) != set(want) or any(
                got[k][0] != want[k][0] or abs(got[k][1] - want[k][1]) > 1e-9 for k in want
            ):
                bad.append(f"corners (DuckDB) {got} differ from zcoach corners --csv {dict(want)}")
    if bad:
        print(f"{len(bad)} differences:")
        for b in bad:
            print("  " + b)
        return 1
    print(f"Parquet datasets of {len(files)} recording(s) read back by pyarrow and DuckDB: "
          f"{sum(counts.values())} rows in {len(counts)} tables, joined ticks, partitions as expected; "
          f"{corner_rows} corner rows equal to zcoach corners --csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
