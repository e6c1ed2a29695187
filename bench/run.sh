#!/usr/bin/env bash
# Runs the benchmarks and rewrites docs/performance.md and its plots
# (docs/plots/*.png) with the figures and the command that produced each.
# Called by ./x bench after a release build; bench/README.md describes each
# benchmark.
#
#   bench/run.sh                    every section; rewrites the whole file
#   bench/run.sh --only weld,render only those sections: each replaces its
#                                   own "## " section of the current file
#                                   (appended when missing), the rest is
#                                   kept byte for byte
#   bench/run.sh --quick            every section with the smallest sizes and
#                                   repetitions (a smoke test of the script
#                                   and the benchmarks, not for numbers)
#   bench/run.sh --list             the section names, in order
#   --out FILE, --plots DIR         write elsewhere than docs/performance.md
#                                   and docs/plots (for trying it out)
# RESTYLE_BENCH_BUILD=DIR takes the binaries from DIR instead of build/.
#
# Adding a benchmark: write one function section_NAME that prints its whole
# section on stdout, starting with its "## " heading (the --only splice goes
# by that line), the command that produced the numbers and a short
# explanation of what is measured; put its plots under "$plots"; add NAME to
# SECTIONS below with the minutes it takes. A section that fails still
# prints what it has, with the exit status, and the others run.
set -euo pipefail
cd "$(dirname "$0")/.."

# In running order, with the expected minutes of the full run (the whole
# run is meant to take 12-16 minutes on a 2-core machine).
SECTIONS=(overhead reconstruct render weld silhouette stability needs fov capture vector)
declare -A MINUTES=([overhead]=8 [reconstruct]=2.5 [render]=1.5 [weld]=0.3 [silhouette]=1.5 [stability]=0.2 [needs]=0.3 [fov]=0.1 [capture]=3 [vector]=0.3)

out=docs/performance.md
plots=docs/plots
only=""
quick=0
usage() { echo "usage: bench/run.sh [--only NAME[,NAME...]] [--quick] [--list] [--out FILE] [--plots DIR]" >&2; exit 2; }
while (($#)); do
  case "$1" in
    --only) only=${2:-}; [[ -n "$only" ]] || usage; shift 2 ;;
    --quick) quick=1; shift ;;
    --list) printf '%s\n' "${SECTIONS[@]}"; exit 0 ;;
    --out) out=${2:-}; [[ -n "$out" ]] || usage; shift 2 ;;
    --plots) plots=${2:-}; [[ -n "$plots" ]] || usage; shift 2 ;;
    *) usage ;;
  esac
done
run=("${SECTIONS[@]}")
[[ -n "$only" ]] && IFS=, read -r -a run <<< "$only"

build=${RESTYLE_BENCH_BUILD:-build}
bin=$build/bin
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
mesa=$(dpkg-query -W -f='${Version}' libgl1-mesa-dri 2>/dev/null || echo '?')
today=$(date -u +%Y-%m-%d)
mkdir -p "$plots" "$(dirname "$out")"
# The plots' paths as the document links them (relative to the document).
plots_rel=$(python3 -c 'import os,sys; print(os.path.relpath(sys.argv[1], os.path.dirname(os.path.abspath(sys.argv[2]))))' \
            "$plots" "$out")
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/restyle-runtime.XXXXXX)}
chmod 700 "$XDG_RUNTIME_DIR"

# Runs a benchmark command; its stdout, or its stdout and a line with the
# exit status when it fails (a failed check still prints its tables).
measure() {
  local text status=0
  text=$("$@") || status=$?
  printf '%s\n' "$text"
  if ((status)); then
    printf '\n**The benchmark exited with status %d: some check failed (see above and its stderr).**\n' "$status"
  fi
}

# Whether a binary was built; else a line saying so, and false.
built() {
  [[ -x "$bin/$1" ]] && return 0
  echo "Not run: $bin/$1 was not built${2:+ ($2)}."
  return 1
}

# ---------------------------------------------------------------------------
# Sections. Each prints its whole section on stdout.

section_overhead() {
  local args="--rounds 3 --seconds 2 --pairs 3"
  ((quick)) && args="--rounds 1 --seconds 1 --warmup 0.5 --sizes 640x480 --only glxgears"
  cat <<DOC
## Overhead on real programs

Command: \`python3 bench/overhead.py $build $args\` (bench/overhead.py;
bench/swapcount.c counts the frames). Run: ${today}, $(nproc) cores, ${cpu},
Mesa ${mesa}. Each program runs natively and under
\`restyle run\` in every configuration once per round, in an order rotated
from round to round, under one Xvfb with \`vblank_mode=0\`. Each run is
measured for 2 s after 1.5 s of warm-up (start-up, Vulkan set-up, the first
frames, and the 30 frames before \`--skip-app-draws\` engages): *fps* is the
program's own frame rate (frames counted at its glXSwapBuffers,
eglSwapBuffers or, for the OSMesa demo, glFinish), *styled frames/s* the
frames restyle drew and showed over the same window (its \`--stats\` lines),
*CPU ms/frame* the process's CPU time over the window (all threads:
program, llvmpipe, lavapipe, restyle) per program frame. Cells are medians of
the rounds; the ratio is the median over the same program's native median.
Both llvmpipe (the program) and lavapipe (restyle) run on the same cores.

The headline column is what a user gets: *styled frames shown ÷ min(native
fps, 60)*, the styled frames restyle showed per second over the most the
program itself could show on a 60 Hz display. "Restyled at least as fast as
native" is judged on it for overlay toon, with and without
\`--skip-app-draws\` (goal: at least 1); the program's own fps under
\`--skip-app-draws\` says nothing of it, since the overlay is a mailbox.
Passthrough's "within 3% of native" is judged twice: on the paired fps and
CPU ms/frame ratios (fps at least 0.97, CPU at most 1.03, the medians of the
pairs), which count what the layer costs in libGL and Mesa too, and on
librestyle.so's share of the CPU samples under \`perf record\` (at most 3%;
"not judged" where perf is missing or records nothing).

- *passthrough*: \`--present passthrough\`: every GL call goes through the
  layer's entry points and is forwarded; nothing is recorded.
- *overlay STYLE*: each frame recorded and handed to restyle's worker
  thread, which rebuilds it, draws it with Vulkan and shows it in the
  overlay window while the program goes on. The overlay is a mailbox (as
  \`VK_PRESENT_MODE_MAILBOX_KHR\`): the program never waits for restyle, and
  a frame restyle had no time for is replaced by the program's next one. So
  *fps* is the program's pace and *styled frames/s* the frames restyle
  showed; *latency* is the median time from the program's end of a frame to
  its styled image shown (the stats lines' \`render_ms.latency\`).
- *--skip-app-draws*: the program's own draws into its window run under
  \`GL_RASTERIZER_DISCARD\` (intercept/skip.h).
- restyle-demo (OSMesa): *inplace*, since OSMesa has no window for an
  overlay; inplace draws on the program's thread.
- es2gears_x11 (mesa-utils, GLES 2 through EGL, GLSL programs): its draws
  are captured after their vertex shader (intercept/glsl/) and its EGL
  window gets the overlay, with toon without and with --skip-app-draws.
- glmark2 (GLSL programs, two scenes at 640x480): it reaches its swap
  through a loader bench/swapcount.c does not see, so each run is one scene
  for 2 s (glmark2's own \`duration\`, no warm-up cut), its *fps* the one
  glmark2 reports, *styled frames/s* restyle's \`--stats\` lines over those
  2 s, *CPU ms/frame* the CPU time of the processes run. Its whole default
  list is measured by bench/glmark2.py (docs/glsl-programs.md).

DOC
  # shellcheck disable=SC2086
  measure python3 bench/overhead.py "$build" $args
}

section_reconstruct() {
  local sizes=10000,100000,1000000 reps=7
  ((quick)) && sizes=10000 reps=1
  local cmd="$bin/restyle_bench_reconstruct --sizes $sizes --reps $reps"
  cat <<DOC
## Reconstruction against meshoptimizer

Command: \`${cmd}\` (bench/reconstruct.cpp).

Unindexed triangle soups of a closed torus (each triangle's three corners
written out, so shared corners are exact duplicates; the *perturbed* soup
moves every corner by up to 1e-7 of the extent, a tenth of the weld
tolerance) in one display-list batch. Side by side in one run:
meshoptimizer's \`meshopt_generateVertexRemap\` (weld alone) and the weld
followed by \`meshopt_remapVertexBuffer\`, \`meshopt_remapIndexBuffer\` and
\`meshopt_generateAdjacencyIndexBuffer\`; restyle's \`buildFrame\` with needs
edges, silhouettes and creases, without a cache (b) and with a FrameCache
that already holds the unchanged list (c); and, for context, needs locations
only and all needs. The benchmark checks that the outputs agree before it
reports (counts against meshoptimizer and a brute-force reference).

The goals of issue 3: restyle's weld + edges + flags for all 1M triangles in
less time than meshoptimizer's weld alone, and the cached path for unchanged
geometry at least 20× faster than a rebuild. Whether this run met them is
computed from its own numbers, at the end of its output below.

DOC
  built restyle_bench_reconstruct "libmeshoptimizer-dev missing?" && measure $cmd
}

section_render() {
  local reps=15
  ((quick)) && reps=2
  local cmd="$bin/restyle_bench_render --reps $reps --fidelity-plot $plots/fidelity.png"
  cat <<DOC
## Rendering with the built-in styles

Command: \`${cmd}\` (bench/render.cpp; it needs \`$bin/restyle\`,
\`$bin/restyle-demo\` and \`$build/lib/librestyle.so\` for the capture).
Run: ${today}, $(nproc) cores, ${cpu}, Mesa ${mesa}, Vulkan on
lavapipe, headless (offscreen targets); the machine was shared with other
work, so compare within this run, by the ratios.

The time per frame of \`Restyler::render\`, what \`restyle render\` and the
layer's headless presenter run for every frame: the scene build (only the
steps the style needs, through the Restyler's FrameCache), the GPU buffers,
the upload into the ring, the style's passes and the readback of the pixels.
Every (frame, size, style) has its own Restyler, warmed up by two frames, so
each is measured in its steady state (scene cache, ring buffers, target and
pipelines warm, as in a frame loop where the style does not change); the
repetitions are interleaved, every size and style drawing one frame per
repetition in a rotated order, so machine noise hits all alike. *ratio* is
the style's median over passthrough's median on the same frame and size.
*edges drawn* is \`RenderStats::edges_drawn\` (the edges sent to the edge
passes, all passes together); *scene steps computed* is \`Frame::computed\`
(what the style's needs asked the scene builder for, closed).

The benchmark sets \`mallopt(M_TRIM_THRESHOLD, INT_MAX)\` and
\`mallopt(M_MMAP_MAX, 0)\` when it starts (the in-process form of
\`GLIBC_TUNABLES=glibc.malloc.trim_threshold=4294967295\`, as PLATFORM.md
advises: memory given back to the kernel is faulted in again at ~10 µs a
page, thousands of pages a frame in lavapipe and in the scene builder);
\`--malloc default\` measures glibc's defaults instead.

The passthrough error (its last table) is the fidelity of passthrough
against the program's own image, at MSAA 1 and 4 (the only sample counts
lavapipe has), against the time per frame; the same as a plot:

![passthrough fidelity against time per frame](${plots_rel}/fidelity.png)

DOC
  built restyle_bench_render && measure $cmd
}

section_weld() {
  local reps=5 extra=""
  ((quick)) && reps=1 extra=" --quick"
  local cmd="$bin/restyle_bench_weld --reps $reps --plots $plots$extra"
  cat <<DOC
## Welding tolerance: false merges and false splits

Command: \`${cmd}\` (bench/weld.cpp). Run: ${today}, $(nproc) cores,
${cpu}; the counts do not depend on the machine, the times do.

Scenes of known topology written as triangle soups, with every copy of a
location after the first moved by a known distance, welded by
\`buildFrame\` at several tolerances (\`BuildOptions::weld_tolerance\`,
relative to the extent of the points welded). Each corner's frame location
is compared with its true location: a *false merge* is a true location
that lost its identity to another, a *false split* an extra frame location
for one true location (it opens the mesh: boundary edges appear). The first
sweep puts the perturbations and gaps at multiples of the tolerance in force
(below 1× a copy must weld and a gap must close, above it must not); the
second is a noisy program at fixed distances with the tolerance swept, with
the time per build.

![perturbations and gaps against the tolerance](${plots_rel}/weld-perturbation.png)

![errors and time against the tolerance](${plots_rel}/weld-tolerance.png)

DOC
  built restyle_bench_weld && measure $cmd
}

section_silhouette() {
  local reps=9 extra=""
  ((quick)) && reps=1 extra=" --quick --warmup 1"
  local cmd="$bin/restyle_bench_silhouette --reps $reps --plots $plots$extra"
  cat <<DOC
## Silhouettes: error against run time

Command: \`${cmd}\` (bench/silhouette.cpp; the styles are
bench/styles/silhouette-*.toml).

Every silhouette method restyle has, drawing only silhouettes (black 1 px
lines on white, 640×480): mesh-edge silhouettes flagged on the CPU
(\`classify = "cpu"\`) and decided in the geometry shader
(\`classify = "gpu"\`), smooth silhouettes interpolated inside triangles
from n·v at the vertices (Hertzmann & Zorin 2000, \`silhouettes = "smooth"\`)
and image-space edges from the depth and normal jumps of a G-buffer
(\`target = "gbuffer"\` + image_edges.frag; its time includes the G-buffer
pass). A sphere and a torus tessellated at 8×6 up to 256×192 segments, with
exact vertex normals, under one perspective camera; each image is compared
with the true silhouette of the smooth shape (the sphere's tangent circle;
the torus's n·v = 0 solved densely on the exact torus, kept where a ray from
the eye reaches it first): distance from each drawn pixel to it (mean and
95th percentile) and the share of it within 1.5 px of a drawn pixel. Times
are medians of Restyler::render per frame, all methods side by side, the
pose turned a little every other frame.

![mean distance against time per frame](${plots_rel}/silhouette-error.png)

![coverage against resolution](${plots_rel}/silhouette-coverage.png)

DOC
  built restyle_bench_silhouette && measure $cmd
}

section_stability() {
  local cmd="$bin/restyle_bench_stability"
  cat <<DOC
## Numerical stability, end to end

Command: \`${cmd}\` (bench/stability.cpp; also the ctest test
\`restyle_stability\`, with the validation layer on). Run: ${today}, Mesa ${mesa}, lavapipe.

The stiff and extreme cases of the scene builder's tests
(tests/unit/frame_stability_test.cpp) drawn through \`Restyler::render\`,
each against a reference that must look the same: the same eye-space scene
in tame numbers, or without the primitives that must be dropped.

DOC
  built restyle_bench_stability && measure $cmd
}

section_needs() {
  local reps=15
  ((quick)) && reps=2
  local cmd="$bin/restyle_bench_needs --reps $reps"
  cat <<DOC
## What is left out: the scene steps each style needs

Command: \`${cmd}\` (bench/needs.cpp). Run: ${today}, $(nproc) cores,
${cpu}; compare within the run, by the ratios.

For every built-in style, the scene steps its passes need (closed:
\`Frame::computed\`) and those it skips, and the time of \`buildFrame\` with
those needs against building everything (needs = all), on the demo's
captured frame and on a 100k-triangle frame, with the view turning every
frame (so the view-dependent steps are redone; the meshes come from the
FrameCache, as in a running program).

DOC
  built restyle_bench_needs && measure $cmd
}

section_fov() {
  local cmd="$bin/restyle_bench_fov"
  cat <<DOC
## Eye space of captured draws: error against an assumed field of view

A draw captured after a GLSL vertex shader whose projection is not among
the program's uniforms gets near and far fitted to its clip positions and
an assumed field of view (\`RESTYLE_FOV\`, 60 degrees; intercept/glsl/camera.h).
bench/fov.cpp measures what the assumption costs.

DOC
  built restyle_bench_fov && measure $cmd
}

section_capture() {
  local runs=7
  ((quick)) && runs=1
  local cmd="$bin/restyle_bench_capture --runs $runs --frames 12"
  ((quick)) && cmd="$cmd --sizes 20000"
  cat <<DOC
## Capture of GLSL draws after their vertex stage

Command: \`${cmd}\` (bench/capture.cpp).

A program of the benchmark's own (OSMesa, OpenGL 4.5 compatibility,
640x480) draws one indexed sphere of 100k or 1M vertices through a GLSL
program every frame (a model-view-projection uniform, a colour output),
natively, under the layer passing through (nothing captured), and
recording (\`RESTYLE_RECORD=1\`: every draw captured after its vertex stage
and recorded into the Stream, nothing drawn), the three back to back in
each run. \`moving\`: the sphere turns every frame, so every draw is
captured again (its shadow drawn into transform feedback, the clip
positions read back); \`still\`: nothing changes, and a draw whose inputs
are those of the frame before is recorded from what was kept
(intercept/glsl/capture.h). Frame time: the program's wall time per frame
with its glFinish; the costs are the medians over the runs of each run's
ratio to its native run (their range in brackets). The goal: capture and
readback at most 15% of the program's own frame time.

DOC
  built restyle_bench_capture && measure $cmd
}

section_vector() {
  local reps=5
  ((quick)) && reps=1
  local cmd="$bin/restyle_bench_vector --reps $reps --out $build/bench-vector-out"
  cat <<DOC
## Vector art against gl2ps

Command: \`${cmd}\` (bench/vector_vs_gl2ps.cpp; docs/vector-art.md shows the pictures).

The demo's and glxgears' captured frames written as SVG and PDF by
\`restyle export --style wireframe-features|toon\` and by gl2ps (GL feedback
in an OSMesa context, the triangles filled flat and drawn again as
GL_LINE polygons): file size, time of the whole export (median of the
repetitions) and the straight line segments stroked in the SVG. gl2ps
strokes every triangle edge (BSP sort splits them further); restyle only
the visible feature lines.

DOC
  built restyle_bench_vector && measure $cmd
}

# ---------------------------------------------------------------------------

for s in "${run[@]}"; do
  declare -F "section_$s" >/dev/null || { echo "bench/run.sh: no section '$s' (bench/run.sh --list)" >&2; exit 2; }
done
total=0
for s in "${run[@]}"; do total=$(python3 -c "print($total + ${MINUTES[$s]:-1})"); done
((quick)) && echo "==> --quick: smallest sizes and repetitions; the numbers mean nothing" >&2
echo "==> ${#run[@]} sections, about $total minutes for a full run: ${run[*]}" >&2

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
declare -A took
for s in "${run[@]}"; do
  echo "==> $s (about ${MINUTES[$s]:-?} minutes)" >&2
  t0=$(date +%s.%N)
  "section_$s" > "$work/$s.md" || echo "**The section failed (status $?).**" >> "$work/$s.md"
  took[$s]=$(python3 -c "import sys; print('%.1f' % ($(date +%s.%N) - $t0))")
  echo "==> $s took ${took[$s]} s" >&2
done

echo "==> section times (s):" >&2
for s in "${run[@]}"; do printf '    %-12s %8s\n' "$s" "${took[$s]}" >&2; done

times_section() {
  echo "## Section times"
  echo
  local how="$(nproc) cores"
  ((quick)) && how="--quick, $how"
  echo "The wall time of each section of this run (bench/run.sh, $how):"
  echo
  echo "| section | seconds |"
  echo "| --- | ---: |"
  local sum=0
  for s in "${run[@]}"; do
    echo "| $s | ${took[$s]} |"
    sum=$(python3 -c "print('%.1f' % ($sum + ${took[$s]}))")
  done
  echo "| all | $sum |"
}

if [[ -z "$only" ]]; then
  {
    cat <<DOC
# Performance

Measured by \`./x bench\` (bench/run.sh), which rewrites this file and the
plots in docs/plots/ (bench/README.md says what each benchmark measures and
how to run one alone). These machines are shared and noisy, so every
benchmark runs its variants side by side in one invocation and reports
ratios; absolute numbers vary from run to run.

Last run: ${today}, $(nproc) cores, ${cpu}, Mesa ${mesa} (llvmpipe), Xvfb.

DOC
    for s in "${run[@]}"; do
      cat "$work/$s.md"
      echo
    done
    times_section
  } > "$work/doc.md"
  mv "$work/doc.md" "$out"
  echo "==> wrote $out" >&2
  exit 0
fi

# --only: each section replaces the one with its heading (its first line),
# from that line to the next "## " heading or the end; missing ones are
# appended before the section times (or at the end).
python3 - "$out" "$work" "${run[@]}" <<'PY'
import os, sys
doc_path, work, names = sys.argv[1], sys.argv[2], sys.argv[3:]
try:
    lines = open(doc_path, encoding="utf-8").read().splitlines(keepends=True)
except FileNotFoundError:
    lines = ["# Performance\n", "\n"]
for name in names:
    section = open(os.path.join(work, name + ".md"), encoding="utf-8").read().rstrip("\n") + "\n"
    heading = section.splitlines()[0].rstrip("\n")
    start = next((i for i, l in enumerate(lines) if l.rstrip("\n") == heading), None)
    if start is None:
        at = next((i for i, l in enumerate(lines) if l.rstrip("\n") == "## Section times"), len(lines))
        before, after = lines[:at], lines[at:]
        while before and before[-1].strip() == "":
            before.pop()
        if before and not before[-1].endswith("\n"):
            before[-1] += "\n"
        new = before + ["\n"] + section.splitlines(keepends=True) + (["\n"] if after else []) + after
    else:
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
        body = section.splitlines(keepends=True) + (["\n"] if end < len(lines) else [])
        new = lines[:start] + body + lines[end:]
    lines = new
open(doc_path + ".tmp", "w", encoding="utf-8").write("".join(lines))
os.replace(doc_path + ".tmp", doc_path)
PY
echo "==> replaced the sections ${run[*]} of $out" >&2
