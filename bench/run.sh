#!/usr/bin/env bash
# Runs every benchmark and rewrites docs/performance.md with the figures and
# the command that produced each. Called by ./x bench after a release build.
#
#   bench/run.sh                 every benchmark; rewrites the whole file
#   bench/run.sh --only render   only the rendering benchmark: replaces the
#                                section "## Rendering with the built-in
#                                styles" of the current file (appended when
#                                missing) and leaves the other sections as
#                                they are
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/performance.md
tmp=$(mktemp)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
mesa=$(dpkg-query -W -f='${Version}' libgl1-mesa-dri 2>/dev/null || echo '?')
only=""
case "${1:-}" in
  "") ;;
  --only)
    only=${2:-}
    [[ "$only" == render ]] || { echo "usage: bench/run.sh [--only render]" >&2; exit 2; }
    ;;
  *) echo "usage: bench/run.sh [--only render]" >&2; exit 2 ;;
esac

# The section of bench/render.cpp (rendering with every built-in style), on
# stdout. Both modes use it.
render_section() {
  local cmd="build/bin/restyle_bench_render --reps 15" text
  echo "==> rendering with every built-in style (about 2 minutes)" >&2
  if [[ -x build/bin/restyle_bench_render ]]; then
    # A failed check makes it exit 1; its tables and the failures still print.
    text=$($cmd) || text="${text}

**The benchmark exited with status $?: some check failed (see above).**"
  else
    text="Not run: build/bin/restyle_bench_render was not built."
  fi
  cat <<DOC
## Rendering with the built-in styles

Command: \`${cmd}\` (bench/render.cpp; it needs \`build/bin/restyle\`,
\`build/bin/restyle-demo\` and \`build/lib/librestyle.so\` for the capture).
Run: $(date -u +%Y-%m-%d), $(nproc) cores, ${cpu}, Mesa ${mesa}, Vulkan on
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

${text}
DOC
}

if [[ "$only" == render ]]; then
  section=$(mktemp)
  render_section > "$section"
  # Replace the section, from its heading to the next "## " heading (or the
  # end), keeping everything else byte for byte.
  python3 - "$out" "$section" "$tmp" <<'PY'
import sys
doc_path, section_path, tmp_path = sys.argv[1:4]
heading = "## Rendering with the built-in styles"
try:
    lines = open(doc_path, encoding="utf-8").read().splitlines(keepends=True)
except FileNotFoundError:
    lines = ["# Performance\n"]
section = open(section_path, encoding="utf-8").read().rstrip("\n") + "\n"
start = next((i for i, l in enumerate(lines) if l.rstrip("\n") == heading), None)
if start is None:
    before, after = lines, []
    while before and before[-1].strip() == "":
        before.pop()
    if before and not before[-1].endswith("\n"):
        before[-1] += "\n"
    before.append("\n")
else:
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    before, after = lines[:start], lines[end:]
    section += "\n" if after else ""
open(tmp_path, "w", encoding="utf-8").write("".join(before) + section + "".join(after))
PY
  rm -f "$section"
  mv "$tmp" "$out"
  echo "==> replaced the rendering section of $out" >&2
  exit 0
fi
echo "==> glxgears passthrough overhead (about 7 minutes)" >&2
gears=$(python3 bench/glxgears_overhead.py build --rounds 5)
echo "==> reconstruction against meshoptimizer (a few minutes)" >&2
recon_cmd="build/bin/restyle_bench_reconstruct --sizes 10000,100000,1000000 --reps 7"
if [[ -x build/bin/restyle_bench_reconstruct ]]; then
  # A failed output check makes it exit 1; its tables and the failures are
  # still printed and go into the document.
  recon=$($recon_cmd) || recon="${recon}

**The benchmark exited with status $?: some output check failed (see above).**"
else
  recon="Not run: build/bin/restyle_bench_reconstruct was not built (libmeshoptimizer-dev missing?)."
fi
render=$(render_section)
cat > "$tmp" <<DOC
# Performance

Measured by \`./x bench\` (bench/run.sh), which rewrites this file. These
machines are shared and noisy, so every benchmark runs its variants side by
side in one invocation and reports ratios; absolute numbers vary from run to
run.

Last run: $(date -u +%Y-%m-%d), $(nproc) cores, ${cpu}, Mesa ${mesa} (llvmpipe), Xvfb.

## Layer overhead on glxgears

Command: \`python3 bench/glxgears_overhead.py build --rounds 5\` (5 alternating rounds
of 11 s per configuration and window size; the fps of glxgears' last 5-second
report of each run; the median of the rounds).

- *native*: glxgears alone.
- *layer, passthrough*: \`LD_PRELOAD=build/lib/librestyle.so\` with no style
  and no capture: every GL call goes through the layer's entry points and is
  forwarded, nothing is recorded (what \`restyle run\` does in this build).
- *layer, recording Streams*: the same with \`RESTYLE_RECORD=1\`: the state
  mirror follows every call and builds each frame's Stream (display lists
  replayed, matrices and state tracked), and the Stream is dropped at the
  swap. This is the cost a capture or a style adds before any rendering.

${gears}

## Reconstruction against meshoptimizer

Command: \`${recon_cmd}\` (bench/reconstruct.cpp).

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

${recon}

${render}
DOC
mv "$tmp" "$out"
echo "==> wrote $out" >&2
