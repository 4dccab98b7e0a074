#!/usr/bin/env python3
"""The steering spectra of a study's students beside the expert's, as a markdown table: the
mean amplitude (weighted by trials) of stage 1, and of stage 5 per stage-4 practice, at a few
frequencies, from `zcoach fft --json`.

usage: zcoach fft DIR/*.mcap --json | python3 scripts/spectra_table.py
"""

import json
import sys

SHOWN = (0.05, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0)


def main():
    d = json.load(sys.stdin)
    f = d["frequency"]
    idx = [i for i, x in enumerate(f) if round(x, 2) in SHOWN]

    def mean(stage, practice=None):
        gs = [g for g in d["groups"] if g["stage"] == stage
              and (practice is None or g["condition"].endswith(practice))]
        n = sum(g["trials"] for g in gs)
        if n == 0:
            return None, 0
        return [sum(g["amplitude"][i] * g["trials"] for g in gs) / n for i in range(len(f))], n

    rows = [("expert", d["expert"], None)]
    for label, stage, practice in [("students, stage 1", 1, None),
                                   ("stage 5, self-practice", 5, "self-practice"),
                                   ("stage 5, SkillSA", 5, "skill-sa")]:
        amp, n = mean(stage, practice)
        if amp is not None:
            rows.append((f"{label} ({n} trials)", amp, n))
    print("| amplitude at (Hz) | " + " | ".join(f"{f[i]:.2f}" for i in idx) + " |")
    print("| --- |" + " --- |" * len(idx))
    for label, amp, _ in rows:
        print(f"| {label} | " + " | ".join(f"{amp[i]:.4f}" for i in idx) + " |")


if __name__ == "__main__":
    main()
