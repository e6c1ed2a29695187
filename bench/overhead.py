#!/usr/bin/env python3
"""Overhead of restyle on real programs, each native and under restyle.

Programs (all in Debian or built here):
  - glxgears (mesa-utils) at each --sizes window: native; `restyle run
    --present passthrough`; the overlay with toon, pencil and blueprint,
    each without and with --skip-app-draws. glxgears draws display lists of
    fixed-function geometry every frame: the case restyle is built for.
  - restyle-demo (demo/, OSMesa, frames ended by glFinish): native,
    passthrough, inplace toon without and with --skip-app-draws (OSMesa has
    no window to lay an overlay on).
  - es2gears_x11 (mesa-utils): GLES 2 through EGL, GLSL programs and vertex
    buffers, captured after their vertex stage: native, passthrough, the
    overlay with toon without and with --skip-app-draws.
  - glmark2 (glmark2-x11): two scenes (GLMARK2_SCENES) at 640x480, native
    and the overlay with toon without and with --skip-app-draws. It reaches
    its swap through a loader swapcount.c does not see: each run is one
    scene for --seconds (glmark2's own duration), its fps the one glmark2
    says, the styled frames the lines of restyle's --stats file over that
    time, CPU time that of the processes run. bench/glmark2.py measures
    the capture of its whole default list.

Every run preloads bench/swapcount.c (built here with cc) into the program,
natively too, which counts frames at the program's swap (or glFinish) for
--seconds after --warmup seconds, with the process's CPU time (all threads)
and, for styled runs, the styled frames restyle drew over the same window
(lines of its --stats file). One Xvfb serves every run. All configurations
run once per round, in an order rotated from round to round, so noise hits
them alike; each cell is the median of the rounds, and the ratio is that
median over the median of the same program's native runs. Then, for the
passthrough goal (within 3% of native), each program runs --pairs times
natively and under passthrough back to back, and the ratio of each pair is
reported (median and range), which drifts far less than the rounds' fps.

The headline column is what a user gets: the styled frames restyle showed
per second over min(native fps, 60), the most the program could show on a
60 Hz display (under --skip-app-draws the program's own fps says nothing of
it: the overlay is a mailbox). The verdicts at the end are judged on it
(overlay toon, with and without --skip-app-draws: at least 1) and, for
passthrough, on the paired fps and CPU ratios (within 3%) and on
librestyle.so's share of the CPU samples under perf (at most 3%; "not
judged" without perf).

Usage: overhead.py BUILD_DIR [--rounds N] [--seconds S] [--warmup S]
                   [--sizes WxH,...] [--only glxgears,demo,es2gears,glmark2] [--pairs N]
Prints Markdown tables on stdout, progress on stderr.
"""
import argparse
import json
import os
import re
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))

DISPLAY_HZ = 60.0  # a user sees at most the display's refresh rate
# Two glmark2 scenes drawn with GLSL programs: one mesh of 7k triangles
# from a vertex buffer, and a lit mesh of 14k.
GLMARK2_SCENES = ["build:use-vbo=true", "shading:shading=phong"]
PASSTHROUGH_MARGIN = 0.03  # passthrough's goal: within 3% of native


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
    sys.exit("overhead: could not start Xvfb")


class Runner:
    def __init__(self, args, tmp, display):
        self.a = args
        self.tmp = tmp
        self.display = display
        self.build = os.path.abspath(args.build)
        self.restyle = os.path.join(self.build, "bin", "restyle")
        self.shim = os.path.join(tmp, "swapcount.so")
        subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", self.shim, os.path.join(HERE, "swapcount.c"), "-ldl"],
                       check=True)
        self.runtime = os.path.join(tmp, "runtime")
        os.makedirs(self.runtime, mode=0o700, exist_ok=True)
        self.n = 0

    def run(self, program, restyle_args, finish=False, perf=None):
        """One run; returns (fps, cpu ms per frame, styled fps or None, latency or None).
        perf: a file for `perf record` of the whole run."""
        if program[0] == "glmark2":
            return self.run_glmark2(program, restyle_args)
        self.n += 1
        out = os.path.join(self.tmp, "count-%d.txt" % self.n)
        stats = os.path.join(self.tmp, "stats-%d.jsonl" % self.n)
        env = dict(os.environ, DISPLAY=self.display, vblank_mode="0", XDG_RUNTIME_DIR=self.runtime,
                   SWAPCOUNT_OUT=out, SWAPCOUNT_WARMUP=str(self.a.warmup), SWAPCOUNT_SECONDS=str(self.a.seconds),
                   LD_PRELOAD=self.shim)
        if finish:
            env["SWAPCOUNT_FINISH"] = "1"
        env["SWAPCOUNT_STATS"] = stats
        styled = restyle_args is not None and "passthrough" not in restyle_args
        if restyle_args is None:
            cmd = program
        else:
            cmd = [self.restyle, "run"] + restyle_args + (["--stats", stats] if styled else []) + ["--"] + program
        if perf:
            cmd = ["perf", "record", "-q", "-e", "cpu-clock", "-o", perf, "--"] + cmd
        errfile = os.path.join(self.tmp, "stderr-%d.txt" % self.n)
        with open(errfile, "w") as ef:
            p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=ef, start_new_session=True)
        deadline = time.monotonic() + self.a.warmup + self.a.seconds + 30
        while not os.path.exists(out) and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.05)
        # SIGTERM first: `restyle run` ends its program (which runs in a
        # process group of its own) and then itself.
        for sig, wait in ((signal.SIGTERM, 5), (signal.SIGKILL, 5)):
            try:
                os.killpg(p.pid, sig)
            except ProcessLookupError:
                pass
            try:
                p.wait(timeout=wait)
                break
            except subprocess.TimeoutExpired:
                pass
        err = open(errfile, errors="replace").read()
        if not os.path.exists(out):
            sys.exit("overhead: no count from %s:\n%s" % (" ".join(cmd), err[-2000:]))
        frames, seconds, cpu, styled_frames = open(out).read().split()
        frames, seconds, cpu, styled_frames = int(frames), float(seconds), float(cpu), int(styled_frames)
        latency = None
        if styled and styled_frames > 0 and os.path.exists(stats):
            # The steady state: as many of the last lines as the window
            # counted (the few written between its end and the SIGTERM are
            # steady-state frames too).
            lines = [json.loads(l) for l in open(stats) if l.strip()]
            window = lines[-styled_frames:]
            lat = [l["render_ms"]["latency"] for l in window if "latency" in l.get("render_ms", {})]
            latency = statistics.median(lat) if lat else None
        return (frames / seconds, 1000.0 * cpu / max(frames, 1),
                styled_frames / seconds if styled and styled_frames >= 0 else None, latency)


    def run_glmark2(self, program, restyle_args):
        """glmark2 reaches its swap through a loader swapcount.c does not
        see: it runs one scene for --seconds (its own `duration`) and says its
        own fps; the styled frames are the --stats lines over that time."""
        self.n += 1
        stats = os.path.join(self.tmp, "stats-%d.jsonl" % self.n)
        env = dict(os.environ, DISPLAY=self.display, vblank_mode="0", XDG_RUNTIME_DIR=self.runtime)
        env.pop("LD_PRELOAD", None)
        prog = program[:2] + ["%s:duration=%g" % (program[2], self.a.seconds)] + program[3:]
        styled = restyle_args is not None and "passthrough" not in restyle_args
        cmd = prog if restyle_args is None else (
            [self.restyle, "run"] + restyle_args + (["--stats", stats] if styled else []) + ["--"] + prog)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=self.a.seconds + 60)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        m = re.search(r"FPS: (\d+)", p.stdout)
        if not m:
            sys.exit("overhead: no FPS from %s:\n%s" % (" ".join(cmd), (p.stdout + p.stderr)[-2000:]))
        fps = float(m.group(1))
        cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        styled_fps, latency = None, None
        if styled:
            lines = [json.loads(l) for l in open(stats) if l.strip()] if os.path.exists(stats) else []
            styled_fps = len(lines) / self.a.seconds
            lat = [l["render_ms"]["latency"] for l in lines if "latency" in l.get("render_ms", {})]
            latency = statistics.median(lat) if lat else None
        return fps, 1000.0 * cpu / max(fps * self.a.seconds, 1), styled_fps, latency


def layer_share(runner, argv, rargs, finish):
    """One passthrough run under `perf record -e cpu-clock` (all of the
    program's threads): the percentage of its samples in librestyle.so, the
    layer's own cost, which no noise between runs blurs. None without perf."""
    if not shutil.which("perf"):
        return None
    data = os.path.join(runner.tmp, "perf-%d.data" % (runner.n + 1))
    try:
        runner.run(argv, rargs, finish, perf=data)
        rep = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso", "--stdio", "-q"],
                             capture_output=True, text=True, timeout=120).stdout
    except (SystemExit, subprocess.SubprocessError, OSError):
        return None
    total, rows = 0.0, 0
    for line in rep.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].endswith("%"):
            rows += 1
            if parts[1] == "librestyle.so":
                total += float(parts[0][:-1])
    return total if rows else None  # no samples at all: perf did not record (permissions?)


def configurations(a, build):
    demo = os.path.join(build, "bin", "restyle-demo")
    cfgs = []  # (program name, configuration name, argv, restyle args or None, frames end at glFinish)
    only = set(a.only.split(","))
    if "glxgears" in only:
        for size in a.sizes.split(","):
            w, h = size.split("x")
            prog = ["glxgears", "-geometry", "%sx%s+0+0" % (w, h)]
            name = "glxgears %s" % size
            cfgs.append((name, "native", prog, None, False))
            cfgs.append((name, "passthrough", prog, ["--present", "passthrough"], False))
            for style in ("toon", "pencil", "blueprint"):
                cfgs.append((name, "overlay %s" % style, prog, ["--present", "overlay", "--style", style], False))
                cfgs.append((name, "overlay %s, --skip-app-draws" % style, prog,
                             ["--present", "overlay", "--style", style, "--skip-app-draws"], False))
    if "demo" in only and os.path.exists(demo):
        prog = [demo, "--size", "640x480", "--frames", "100000", "--out", os.devnull]
        name = "restyle-demo 640x480 (OSMesa)"
        cfgs.append((name, "native", prog, None, True))
        cfgs.append((name, "passthrough", prog, ["--present", "passthrough"], True))
        cfgs.append((name, "inplace toon", prog, ["--present", "inplace", "--style", "toon"], True))
        cfgs.append((name, "inplace toon, --skip-app-draws", prog,
                     ["--present", "inplace", "--style", "toon", "--skip-app-draws"], True))
    shader_programs = []
    if "es2gears" in only and shutil.which("es2gears_x11"):
        shader_programs.append(("es2gears_x11 (GLES 2, EGL)", ["es2gears_x11"]))
    if "glmark2" in only and shutil.which("glmark2"):
        for scene in GLMARK2_SCENES:
            shader_programs.append(("glmark2 %s 640x480" % scene, ["glmark2", "-b", scene, "-s", "640x480"]))
    for name, prog in shader_programs:
        cfgs.append((name, "native", prog, None, False))
        cfgs.append((name, "passthrough", prog, ["--present", "passthrough"], False))
        cfgs.append((name, "overlay toon", prog, ["--present", "overlay", "--style", "toon"], False))
        cfgs.append((name, "overlay toon, --skip-app-draws", prog,
                     ["--present", "overlay", "--style", "toon", "--skip-app-draws"], False))
    return cfgs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--warmup", type=float, default=1.5)
    ap.add_argument("--sizes", default="640x480,1280x720")
    ap.add_argument("--only", default="glxgears,demo,es2gears,glmark2")
    ap.add_argument("--pairs", type=int, default=3)
    a = ap.parse_args()
    cfgs = configurations(a, os.path.abspath(a.build))
    tmp = tempfile.mkdtemp(prefix="restyle-overhead-")
    xvfb, display = start_xvfb()
    results = {i: [] for i in range(len(cfgs))}
    try:
        r = Runner(a, tmp, display)
        for rnd in range(a.rounds):
            order = list(range(len(cfgs)))
            k = (rnd * 7) % len(order)
            order = order[k:] + order[:k]
            if rnd % 2:
                order.reverse()
            for i in order:
                prog, name, argv, rargs, finish = cfgs[i]
                res = r.run(argv, rargs, finish)
                results[i].append(res)
                print("  round %d %s, %s: %.1f fps, %.2f ms CPU a frame%s" %
                      (rnd + 1, prog, name, res[0], res[1], "" if res[2] is None else ", %.1f styled fps" % res[2]),
                      file=sys.stderr)
        # Passthrough against native in back-to-back pairs (the order
        # alternating), a ratio per pair: the machine's drift between the
        # two runs of a pair is small, so the ratios spread far less than
        # the rounds' fps do.
        pairs, shares = {}, {}
        for i, (prog, name, argv, rargs, finish) in enumerate(cfgs):
            if name != "passthrough":
                continue
            pairs[prog] = []
            for k in range(a.pairs):
                runs = [(None, "native"), (rargs, "passthrough")]
                if k % 2:
                    runs.reverse()
                got = {}
                for ra, label in runs:
                    got[label] = r.run(argv, ra, finish)
                pairs[prog].append((got["passthrough"][0] / got["native"][0], got["passthrough"][1] / got["native"][1]))
                print("  pair %d %s: fps ratio %.3f, CPU ratio %.3f" % ((k + 1, prog) + pairs[prog][-1]), file=sys.stderr)
            shares[prog] = layer_share(r, argv, rargs, finish)
    finally:
        xvfb.terminate()
        shutil.rmtree(tmp, ignore_errors=True)

    native = {}
    for i, (prog, name, _, rargs, _) in enumerate(cfgs):
        if rargs is None:
            native[prog] = statistics.median(x[0] for x in results[i])

    def shown(i):
        """Median styled frames/s of configuration i over min(native fps, 60),
        or None where restyle showed no styled frames (native, passthrough)."""
        styled = [x[2] for x in results[i] if x[2] is not None]
        if not styled:
            return None
        return statistics.median(styled) / min(native[cfgs[i][0]], DISPLAY_HZ)

    print("| program | configuration | **styled frames shown ÷ min(native fps, 60)** | styled frames/s | latency ms | "
          "fps (median) | fps ratio to native | CPU ms/frame | runs (fps) |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for i, (prog, name, _, rargs, _) in enumerate(cfgs):
        fps = statistics.median(x[0] for x in results[i])
        cpu = statistics.median(x[1] for x in results[i])
        styled = [x[2] for x in results[i] if x[2] is not None]
        latency = [x[3] for x in results[i] if x[3] is not None]
        headline = shown(i)
        print("| %s | %s | %s | %s | %s | %.1f | %.3f | %.2f | %s |" %
              (prog, name, "**%.2f**" % headline if headline is not None else "-",
               "%.1f" % statistics.median(styled) if styled else "-",
               "%.1f" % statistics.median(latency) if latency else "-", fps, fps / native[prog], cpu,
               ", ".join("%.0f" % x[0] for x in results[i])))

    # The goals, judged on the tables: what a user sees of a restyled
    # program (issue 16), and what passthrough costs (issue 6).
    goals = []
    for i, (prog, name, _, rargs, _) in enumerate(cfgs):
        if name in ("overlay toon", "overlay toon, --skip-app-draws"):
            v = shown(i)
            if v is None:
                goals.append("%s, %s: no styled frames shown (goal: styled frames shown ÷ min(native fps, 60) "
                             "at least 1): not met" % (prog, name))
                continue
            styled = statistics.median(x[2] for x in results[i] if x[2] is not None)
            goals.append("%s, %s: %.1f styled frames shown per second against min(%.1f native, 60), %.2f× "
                         "(goal: at least 1): %s" %
                         (prog, name, styled, native[prog], v, "met" if v >= 1 else "not met"))
    lo, hi = 1 - PASSTHROUGH_MARGIN, 1 + PASSTHROUGH_MARGIN
    for prog, rs in pairs.items():
        if rs:
            f = statistics.median(x[0] for x in rs)
            c = statistics.median(x[1] for x in rs)
            goals.append("%s under passthrough: fps ratio %.3f, CPU ms/frame ratio %.3f to native (medians of %d "
                         "back-to-back pairs; goal: fps at least %.2f and CPU at most %.2f): %s" %
                         (prog, f, c, len(rs), lo, hi, "met" if f >= lo and c <= hi else "not met"))
        else:
            goals.append("%s under passthrough: fps and CPU ratios to native: not judged (no pairs run)" % prog)
        share = shares.get(prog)
        if share is not None:
            goals.append("%s under passthrough spends %.2f%% of its CPU samples in librestyle.so (goal: at most "
                         "%.0f%%): %s" % (prog, share, 100 * PASSTHROUGH_MARGIN,
                                          "met" if share <= 100 * PASSTHROUGH_MARGIN else "not met"))
        else:
            goals.append("%s under passthrough: librestyle.so's share of the CPU samples: not judged (no perf "
                         "samples: perf missing or not permitted)" % prog)
    if goals:
        print()
        print("Goals (issues 6 and 16):")
        print()
        for g in goals:
            print("- " + g)
    if any(pairs.values()):
        print()
        print("Passthrough against native, %d back-to-back pairs per program (the order alternating); "
              "ratios passthrough / native, median and range over the pairs:" % a.pairs)
        print()
        print("| program | fps ratio (median) | fps ratio range | CPU ms/frame ratio (median) | CPU ratio range | "
              "librestyle.so's share of the CPU samples |")
        print("| --- | ---: | --- | ---: | --- | ---: |")
        for prog, rs in pairs.items():
            if not rs:
                continue
            f = [x[0] for x in rs]
            c = [x[1] for x in rs]
            share = shares.get(prog)
            print("| %s | %.3f | %.3f - %.3f | %.3f | %.3f - %.3f | %s |" %
                  (prog, statistics.median(f), min(f), max(f), statistics.median(c), min(c), max(c),
                   "%.2f%%" % share if share is not None else "not judged (no perf)"))


if __name__ == "__main__":
    main()
