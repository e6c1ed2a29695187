#!/usr/bin/env python3
"""glmark2's default benchmark list under restyle (GLSL programs, issue 13).

For every entry of glmark2's default list, under a private Xvfb:
  - capture cost: glmark2's own frame time natively and with the layer
    recording (LD_PRELOAD, RESTYLE_RECORD=1: every draw captured after its
    vertex stage, nothing drawn), in back-to-back runs of the same length;
  - what restyle sees: `restyle run --present headless --style toon` on a
    few frames past the first: the triangles the program drew and restyle
    captured (the Stream's), the scene's triangles after welding, the draws
    not captured, how each batch's eye space was found, silhouettes;
  - the styled image of the last frame, tiled into a contact sheet.

Writes the table (Markdown) to --doc and the sheet to --sheet; prints a
summary. Usage:
  bench/glmark2.py --build build --doc docs/glsl-programs.md --sheet docs/glsl-glmark2-toon.png [--seconds 2]
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

# glmark2 2023.01's default benchmark list (its src/default-benchmarks.h).
DEFAULT = [
    "build:use-vbo=false", "build:use-vbo=true",
    "texture:texture-filter=nearest", "texture:texture-filter=linear", "texture:texture-filter=mipmap",
    "shading:shading=gouraud", "shading:shading=blinn-phong-inf", "shading:shading=phong", "shading:shading=cel",
    "bump:bump-render=high-poly", "bump:bump-render=normals", "bump:bump-render=height",
    "effect2d:kernel=0,1,0;1,-4,1;0,1,0;", "effect2d:kernel=1,1,1,1,1;1,1,1,1,1;1,1,1,1,1;",
    "pulsar:light=false:quads=5:texture=false",
    "desktop:blur-radius=5:effect=blur:passes=1:separable=true:windows=4",
    "desktop:effect=shadow:windows=4",
    "buffer:columns=200:interleave=false:update-dispersion=0.9:update-fraction=0.5:update-method=map",
    "buffer:columns=200:interleave=false:update-dispersion=0.9:update-fraction=0.5:update-method=subdata",
    "buffer:columns=200:interleave=true:update-dispersion=0.9:update-fraction=0.5:update-method=map",
    "ideas:speed=duration", "jellyfish", "terrain", "shadow", "refract",
    "conditionals:fragment-steps=0:vertex-steps=0", "conditionals:fragment-steps=5:vertex-steps=0",
    "conditionals:fragment-steps=0:vertex-steps=5",
    "function:fragment-complexity=low:fragment-steps=5", "function:fragment-complexity=medium:fragment-steps=5",
    "loop:fragment-loop=false:fragment-steps=5:vertex-steps=5",
    "loop:fragment-steps=5:fragment-uniform=false:vertex-steps=5",
    "loop:fragment-steps=5:fragment-uniform=true:vertex-steps=5",
]
SIZE = "400x300"

# What the scenes draw, from glmark2's sources: 2D passes and FBO passes
# are reported as such, not as failures.
NOTES = {
    "effect2d": "2D: a full-screen quad filtered by its fragment shader (the image is the program's texture)",
    "pulsar": "2D quads turning in 3D",
    "desktop": "2D: window quads, blurred or shadowed through FBOs",
    "terrain": "renders into FBOs (the terrain's height and normal maps, a blur)",
    "shadow": "draws the horse into a shadow map (an FBO) first: both passes are drawn as scene until passes are followed",
    "refract": "renders into an FBO first (the refracted background)",
    "buffer": "a grid whose vertices the program updates every frame",
    "ideas": "3D; the floor's colour output is black (its fragment shader lights it), so the styled floor is black",
    "conditionals": "a full-window grid (a 2D layer)",
    "function": "a full-window grid (a 2D layer)",
    "loop": "a full-window grid (a 2D layer)",
}


def glmark2_fps(out):
    m = re.search(r"FPS:\s*([0-9.]+)\s+FrameTime:\s*([0-9.]+)\s*ms", out)
    return (float(m.group(1)), float(m.group(2))) if m else (None, None)


def run_glmark2(entry, seconds, env):
    cmd = ["glmark2", "-b", "%s:duration=%g" % (entry, seconds), "-s", SIZE]
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    return glmark2_fps(r.stdout)


def styled(restyle, entry, work, env):
    out = os.path.join(work, "img")
    stats = os.path.join(work, "stats.jsonl")
    shutil.rmtree(out, ignore_errors=True)
    if os.path.exists(stats):
        os.remove(stats)
    cmd = [restyle, "run", "--present", "headless", "--style", "toon", "--frames", "3", "--skip", "10", "--out", out,
           "--stats", stats, "--", "glmark2", "-b", "%s:duration=60" % entry, "-s", SIZE]
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=180)
    lines = [json.loads(l) for l in open(stats)] if os.path.exists(stats) else []
    image = None
    if lines and lines[-1].get("image"):
        image = os.path.join(out, lines[-1]["image"])
    return (lines[-1] if lines else None), image, r.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--doc", default="docs/glsl-programs.md")
    ap.add_argument("--sheet", default="docs/glsl-glmark2-toon.png")
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--only", default="", help="comma-separated scene names (build,shading,...)")
    args = ap.parse_args()
    restyle = os.path.abspath(os.path.join(args.build, "bin", "restyle"))
    layer = os.path.abspath(os.path.join(args.build, "lib", "librestyle.so"))
    if not shutil.which("glmark2"):
        print("glmark2 is not installed (glmark2-x11)", file=sys.stderr)
        return 1
    work = tempfile.mkdtemp(prefix="restyle-glmark2-")
    xvfb = subprocess.Popen(["Xvfb", ":93", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.5)
    env = dict(os.environ, DISPLAY=":93", XDG_RUNTIME_DIR=work, GLIBC_TUNABLES="glibc.malloc.trim_threshold=4294967295")
    env.pop("LD_PRELOAD", None)
    recording = dict(env, LD_PRELOAD=layer, RESTYLE_RECORD="1")
    rows, tiles = [], []
    only = set(filter(None, args.only.split(",")))
    try:
        for i, entry in enumerate(DEFAULT):
            scene = entry.split(":")[0]
            if only and scene not in only:
                continue
            native_fps, native_ms = run_glmark2(entry, args.seconds, env)
            rec_fps, rec_ms = run_glmark2(entry, args.seconds, recording)
            stats, image, err = styled(restyle, entry, os.path.join(work, "s%d" % i), env)
            row = {"n": i + 1, "entry": entry, "scene": scene, "native_ms": native_ms, "recording_ms": rec_ms, "stats": stats,
                   "err": [l for l in err.splitlines() if "not captured" in l or "passing" in l][:2]}
            rows.append(row)
            if image:
                keep = os.path.join(work, "tile-%02d.png" % i)
                shutil.copy(image, keep)
                tiles.append("%s=%d %s" % (keep, i + 1, scene))
            s = stats or {}
            print("%-40s native %6s ms  recording %6s ms  triangles %s/%s  not captured %s  eye %s" % (
                entry[:40], native_ms, rec_ms, (s.get("primitives") or {}).get("triangles"), s.get("triangles"),
                s.get("draws_not_captured"), s.get("eye_space")), flush=True)
    finally:
        xvfb.terminate()
    if tiles:
        subprocess.run([restyle, "sheet", "-o", args.sheet, "--columns", "6", "--width", "200"] + tiles, check=False)
    write_doc(args, rows)
    shutil.rmtree(work, ignore_errors=True)
    return 0


def write_doc(args, rows):
    cmd = "bench/glmark2.py --build %s --doc %s --sheet %s --seconds %g" % (args.build, args.doc, args.sheet, args.seconds)
    lines = ["# GLSL programs: glmark2's default list under restyle", "",
             "Produced by `%s` on %s (glmark2 %s at %s under Xvfb, llvmpipe; lavapipe for restyle)." % (
                 cmd, time.strftime("%Y-%m-%d"), "2023.01", SIZE), "",
             "Every draw of these programs runs through a GLSL program: restyle captures it after its vertex",
             "stage (intercept/glsl/). Columns:", "",
             "- **drawn / scene**: triangles the program drew and restyle captured (the Stream's), and the",
             "  scene's triangles after welding (degenerate ones dropped);",
             "- **not captured**: draws restyle could not capture (they are drawn by the program; a frame",
             "  with nothing else is not shown over it);",
             "- **eye space**: how each batch's eye space was found (`uniform`: the projection among the",
             "  program's mat4 uniforms or uniform-block members, checked on the positions; `fit`: near and",
             "  far fitted, the field of view assumed);",
             "- **capture cost**: glmark2's own frame time with the layer recording every frame (each draw",
             "  captured, nothing drawn) against its frame time without the layer, in back-to-back runs of",
             "  %g s on this shared 2-core machine (a few percent is noise)." % args.seconds, "",
             "| # | entry | drawn / scene triangles | silhouettes | not captured | eye space | native ms | recording ms | capture cost | what the scene draws |",
             "| ---: | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | --- |"]
    for r in rows:
        s = r["stats"] or {}
        eye = ", ".join("%s %d" % kv for kv in sorted((s.get("eye_space") or {}).items()))
        cost = ("%+.0f%%" % (100.0 * (r["recording_ms"] / r["native_ms"] - 1))) if r["native_ms"] and r["recording_ms"] else "-"
        tri = (s.get("primitives") or {}).get("triangles")
        lines.append("| %d | `%s` | %s / %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["n"], r["entry"].replace("|", "\\|"), tri, s.get("triangles"), s.get("silhouettes"), s.get("draws_not_captured"),
            eye or "-", r["native_ms"], r["recording_ms"], cost, NOTES.get(r["scene"], "3D")))
    lines += ["", "The styled frames (toon), one per entry, numbered as in the table:", "",
              "![glmark2 in toon](%s)" % os.path.basename(args.sheet), "",
              "What the sheet shows, and what it does not do yet:", "",
              "- The 3D scenes (build, shading, bump, jellyfish, refract, ideas) are captured whole, with their",
              "  outlines and creases; where the vertex shader passes a colour on (`v_color`, `Color`), it is the",
              "  surfaces' colour, else the style's material.",
              "- `shadow` draws its horse twice: the shadow-map pass into an FBO is drawn as scene (passes that",
              "  do not reach the window are not told apart yet). `terrain` draws into FBOs and composites: its",
              "  scene pass is captured (131k triangles) but lands elsewhere, and the styled image is empty.",
              "- The 2D entries (effect2d, desktop, the full-window grids of conditionals, function and loop)",
              "  are captured as geometry; their look is the program's textures and fragment shaders, which a",
              "  style does not reproduce (the program's own pixels as a style input is a later step).",
              "- The capture cost is the second run of every vertex shader over the draw's vertex range into",
              "  transform feedback (llvmpipe's draw module runs it on the CPU here, with its stream-output",
              "  path), read back once at the frame's end; these scenes move every frame, so no draw is taken",
              "  from the frame before. It is large for small frames (1-4 ms) and for vertex-heavy scenes at",
              "  this small window size, where the program's own fragment work is small; the layer's own code",
              "  is under 10% of the samples (perf on `build`: toEye, findCamera, the Stream). Scenes of many",
              "  small draws pay about 25 us a draw in Mesa for the switch to the shadow program and its",
              "  transform-feedback draw (`ideas`: 180 draws a frame). bench/capture.cpp (docs/performance.md)",
              "  measures the capture at 100k and 1M vertices, moving and still.",
              ""]
    with open(args.doc, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
