#!/usr/bin/env python3
"""CI check of issue 24's corpora in SQL: a study exported with `zcoach export parquet --study`
and queried with the documented query set in queries/ (DuckDB) gives Table II's means and
counts and the skill-choice agreement equal to `zcoach study report --json` on the same study;
with --datafusion the same two query files run in DataFusion on the same Parquet files and
give the same rows. Means are compared to 1e-9 (SQL sums in its own order), counts exactly.

usage: check_study_sql.py ZCOACH_BINARY STUDY_DIR... [--datafusion] [--time]
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time

import duckdb

QUERIES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "queries")


def query(name):
    with open(os.path.join(QUERIES, name)) as f:
        return f.read()


def fail(msg):
    print(f"check_study_sql: {msg}", file=sys.stderr)
    sys.exit(1)


def duckdb_rows(corpus):
    """Table II's means and the agreement, by the query files, in DuckDB."""
    here = os.getcwd()
    os.chdir(corpus)  # the views' paths are relative to the corpus
    try:
        con = duckdb.connect()
        con.execute(query("duckdb_tables.sql"))
        means = con.sql(query("table2_means.sql")).fetchall()
        agreement = con.sql(query("skill_agreement.sql")).fetchall()
    finally:
        os.chdir(here)
    return means, agreement


def datafusion_rows(corpus):
    """The same two query files in DataFusion, its tables registered over the same files."""
    import datafusion
    import pyarrow as pa

    ctx = datafusion.SessionContext()
    for table, parts in (("trials", ["participant"]), ("stages", ["participant"]),
                         ("participants", ["participant"]), ("corners", ["participant", "trial"])):
        ctx.register_parquet(table, os.path.join(corpus, table),
                             table_partition_cols=[(p, pa.string()) for p in parts])
    rows = lambda sql: [tuple(r.values()) for r in ctx.sql(sql).to_pylist()]
    return rows(query("table2_means.sql")), rows(query("skill_agreement.sql"))


def close(a, b):
    return a == b or (a is not None and b is not None and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9))


def compare(report, means, agreement, engine):
    by = {(m, c): (n, v) for m, c, n, v in means}
    checked = 0
    for row in report["table"]:
        for side, condition in (("a", "self-practice"), ("b", "skill-sa")):
            want_n, want = row[side]["n"], row[side]["mean"]
            got_n, got = by.get((row["metric"], condition), (0, None))
            if got_n != want_n or not close(got, want):
                fail(f"{engine}: {row['metric']} / {condition}: SQL n={got_n} mean={got}, "
                      f"study report n={want_n} mean={want}")
            checked += 1
    want = {a["chooser"]: (a["n"], a["best"], a["weakest"]) for a in report["skill_agreement"]}
    got = {c: (n, b, w) for c, n, b, w in agreement}
    if got != want:
        fail(f"{engine}: skill agreement differs:\n SQL    {sorted(got.items())}\n report {sorted(want.items())}")
    print(f"{engine}: Table II means and counts ({checked} cells) and the skill agreement "
          f"({len(want)} choosers) equal study report's")


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    zcoach, studies = args[0], args[1:]
    timing = "--time" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        corpus = os.path.join(tmp, "corpus")
        started = time.time()
        report = json.loads(subprocess.run([zcoach, "study", "report", "--json", *studies],
                                           check=True, capture_output=True).stdout)
        report_s = time.time() - started
        started = time.time()
        subprocess.run([zcoach, "export", "parquet", "--study", *studies, "--out", corpus],
                       check=True, capture_output=True)
        export_s = time.time() - started
        started = time.time()
        means, agreement = duckdb_rows(corpus)
        duck_s = time.time() - started
        compare(report, means, agreement, "DuckDB")
        if "--datafusion" in sys.argv:
            means_df, agreement_df = datafusion_rows(corpus)
            compare(report, means_df, agreement_df, "DataFusion")
        if timing:
            print(f"study report {report_s:.2f} s; export parquet --study {export_s:.2f} s; "
                  f"the DuckDB queries (tables, Table II, agreement) {duck_s:.3f} s")


if __name__ == "__main__":
    main()
