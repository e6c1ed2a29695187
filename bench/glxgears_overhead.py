#!/usr/bin/env python3
"""Passthrough overhead of the layer on glxgears under Xvfb.

Runs glxgears natively, under the layer in passthrough (forwarding only), and
under the layer recording every frame's Stream (RESTYLE_RECORD=1, nothing
written), in alternating rounds, and reports frames per second and the ratio
to native for each window size. The machines are shared and noisy: only the
ratios of runs interleaved in one invocation mean anything.

Usage: glxgears_overhead.py BUILD_DIR [--rounds N] [--seconds S] [--sizes WxH,...]
Prints a Markdown table on stdout.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import time

FPS = re.compile(r"(\d+) frames in ([\d.]+) seconds = +([\d.]+) FPS")


def start_xvfb():
    for n in range(80, 120):
        if os.path.exists("/tmp/.X11-unix/X%d" % n) or os.path.exists("/tmp/.X%d-lock" % n):
            continue
        p = subprocess.Popen(["Xvfb", ":%d" % n, "-screen", "0", "1920x1080x24", "-nolisten", "tcp"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if os.path.exists("/tmp/.X11-unix/X%d" % n):
                return p, ":%d" % n
            if p.poll() is not None:
                break
            time.sleep(0.05)
        p.kill()
    sys.exit("glxgears_overhead: could not start Xvfb")


def run(env_extra, display, size, seconds):
    """One glxgears run; returns the FPS of its last full report."""
    w, h = size.split("x")
    env = dict(os.environ, DISPLAY=display, vblank_mode="0")
    # The layer goes to glxgears alone (`env` sets it), never to `timeout`.
    cmd = ["timeout", "-s", "INT", str(seconds), "env"] + ["%s=%s" % kv for kv in env_extra.items()] + \
          ["glxgears", "-geometry", "%sx%s+0+0" % (w, h)]
    out = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
    reports = FPS.findall(out)
    if not reports:
        sys.exit("glxgears_overhead: no FPS report from %s:\n%s" % (" ".join(cmd), out))
    return float(reports[-1][2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=11)
    ap.add_argument("--sizes", default="300x300,1280x720")
    a = ap.parse_args()
    layer = os.path.abspath(os.path.join(a.build, "lib", "librestyle.so"))
    configs = [("native", {}),
               ("layer, passthrough", {"LD_PRELOAD": layer}),
               ("layer, recording Streams", {"LD_PRELOAD": layer, "RESTYLE_RECORD": "1"})]
    xvfb, display = start_xvfb()
    try:
        rows = []
        for size in a.sizes.split(","):
            fps = {name: [] for name, _ in configs}
            for r in range(a.rounds):
                for name, env in configs:
                    fps[name].append(run(env, display, size, a.seconds))
                    print("  %s %s round %d: %.0f fps" % (size, name, r + 1, fps[name][-1]), file=sys.stderr)
            native = statistics.median(fps["native"])
            for name, _ in configs:
                m = statistics.median(fps[name])
                rows.append((size, name, m, m / native, ", ".join("%.0f" % f for f in fps[name])))
    finally:
        xvfb.terminate()
    print("| window | configuration | median fps | ratio to native | runs (fps) |")
    print("| --- | --- | ---: | ---: | --- |")
    for size, name, m, ratio, runs in rows:
        print("| %s | %s | %.0f | %.3f | %s |" % (size, name, m, ratio, runs))


if __name__ == "__main__":
    main()
