#!/usr/bin/env bash
# Runs every benchmark and rewrites docs/performance.md with the figures and
# the command that produced each. Called by ./x bench after a release build.
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/performance.md
tmp=$(mktemp)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
echo "==> glxgears passthrough overhead (about 4 minutes)" >&2
gears=$(python3 bench/glxgears_overhead.py build)
cat > "$tmp" <<DOC
# Performance

Measured by \`./x bench\` (bench/run.sh), which rewrites this file. These
machines are shared and noisy, so every benchmark runs its variants side by
side in one invocation and reports ratios; absolute numbers vary from run to
run.

Last run: $(date -u +%Y-%m-%d), $(nproc) cores, ${cpu}, Mesa $(dpkg-query -W -f='${Version}' libgl1-mesa-dri 2>/dev/null || echo '?') (llvmpipe), Xvfb.

## Layer overhead on glxgears

Command: \`python3 bench/glxgears_overhead.py build\` (3 alternating rounds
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
DOC
mv "$tmp" "$out"
echo "==> wrote $out" >&2
