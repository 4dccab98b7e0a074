"""A virtual X display for the viewer checks: rerun's viewer needs a screen, and Xvfb gives it
one without a monitor (shared by check_views.py and check_spawned_viewer.py)."""

import os
import subprocess
import time

WIDTH, HEIGHT = 1920, 1080


def free_display():
    """The first X display number in 90..199 that no server holds (socket or lock file)."""
    for n in range(90, 200):
        if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
            return n
    raise SystemExit("no free X display number in 90..199")


def start_xvfb(display):
    """An Xvfb server on `display` at the viewer's screen size, given a second to come up."""
    xvfb = subprocess.Popen(["Xvfb", f":{display}", "-screen", "0", f"{WIDTH}x{HEIGHT}x24",
                             "-nolisten", "tcp"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    return xvfb
