#!/usr/bin/env bash
# Re-renders every golden image (tests/golden/<scene>/<style>.png) from the
# captured scenes in tests/golden/scenes with the current build, so a change
# in a style's look can be approved. Look at the images (git diff shows
# which changed) before committing them.
#
#   tests/golden/approve.sh [BUILD_DIR] [GTEST_FILTER]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
filter=${2:-'Styles/Golden.*'}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/restyle-runtime.XXXXXX)}
RESTYLE_GOLDEN_UPDATE=1 "$build/bin/restyle_render_tests" --gtest_filter="$filter" | grep -E "approved|FAILED|PASSED" || true
git status --short tests/golden
