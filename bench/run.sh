#!/usr/bin/env bash
# Runs every benchmark and rewrites docs/performance.md with the figures and
# the command that produced each. Called by ./x bench after a release build.
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/performance.md
tmp=$(mktemp)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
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
cat > "$tmp" <<DOC
# Performance

Measured by \`./x bench\` (bench/run.sh), which rewrites this file. These
machines are shared and noisy, so every benchmark runs its variants side by
side in one invocation and reports ratios; absolute numbers vary from run to
run.

Last run: $(date -u +%Y-%m-%d), $(nproc) cores, ${cpu}, Mesa $(dpkg-query -W -f='${Version}' libgl1-mesa-dri 2>/dev/null || echo '?') (llvmpipe), Xvfb.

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
DOC
mv "$tmp" "$out"
echo "==> wrote $out" >&2
