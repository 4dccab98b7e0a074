#!/usr/bin/env python3
"""A blinded review set's recording (`zcoach study review`) shown in rerun's own viewer,
headless: its viewport must draw data (the track, the car's path, the driver's commands), and
its words must be on screen (the code and the trial, read by RapidOCR), nothing naming the
participant or the condition.

usage: check_review_view.py ZCOACH_BINARY RECORDING.mcap [--keep DIR]
"""

import argparse
import os
import subprocess
import sys
import tempfile

from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_views import direct_view  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zcoach")
    ap.add_argument("recording")
    ap.add_argument("--keep")
    args = ap.parse_args()
    from rapidocr_onnxruntime import RapidOCR  # imported late: it is slow to load

    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "review")
        subprocess.run([args.zcoach, "study", "review", args.recording, "--out", out],
                       check=True, stdout=subprocess.DEVNULL)
        rrd = os.path.join(out, "R01.rrd")
        keep = args.keep or d
        if not direct_view(rrd, d, keep):
            print("check_review_view: the review recording's viewport draws nothing", file=sys.stderr)
            return 1
        img = Image.open(os.path.join(keep, "mcap-direct.png"))
        if args.keep:
            img.save(os.path.join(args.keep, "review-R01.png"))
        found, _ = RapidOCR()(__import__("numpy").asarray(img.convert("RGB")))
        read = " ".join(text for _box, text, _score in (found or []))
        print(f"  read {read[:200]!r}")
        bad = [w for w in ["R01"] if w not in read]
        bad += [w for w in ["P-05", "strong", "skill-sa"] if w.lower() in read.lower()]
        if bad:
            print(f"check_review_view: {bad} (the code must show, no participant or condition)",
                  file=sys.stderr)
            return 1
    print("check_review_view: the review recording draws in the viewer, under its code only")
    return 0


if __name__ == "__main__":
    sys.exit(main())
