#!/usr/bin/env bash
# The one entry script. Each command installs the Debian packages restyle
# needs when some are missing (deps/debian-packages.txt), configures and
# builds incrementally, then does its job.
#
#   ./x build [PRESET]   build (default preset: release, into build/)
#   ./x test [PRESET]    build and run the tests (release; or asan, dev)
#   ./x demo             run the bundled demo under the layer and draw it in every built-in style
#   ./x bench [ARGS]     run the benchmarks and rewrite docs/performance.md (bench/run.sh ARGS: --only, --quick)
#   ./x fuzz [SECONDS]   build the libFuzzer targets (clang) and fuzz each for SECONDS (60)
#   ./x fuzz replay      build them and run each corpus once through its fuzzer (CI)
set -euo pipefail
cd "$(dirname "$0")"
root=$(pwd)

say() { printf '==> %s\n' "$*" >&2; }

deps() {
  local missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < deps/debian-packages.txt
  if ((${#missing[@]})); then
    say "installing Debian packages: ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

dir_of() {
  case "$1" in
    release) echo build ;;
    *) echo "build-$1" ;;
  esac
}

# build PRESET [TARGET...]: every target, or only those named.
build() {
  local preset=${1:-release}
  shift || true
  deps
  local dir; dir=$(dir_of "$preset")
  if [[ ! -f "$dir/CMakeCache.txt" ]]; then
    say "configuring ($preset)"
    cmake --preset "$preset" >/dev/null
  fi
  say "building ($preset${1:+: $*})"
  if ! cmake --build "$dir" -j "$(nproc)" ${1:+--target "$@"} > "$dir/build.log" 2>&1; then
    grep -E -B2 -A6 'error|Error' "$dir/build.log" | head -80 >&2 || tail -60 "$dir/build.log" >&2
    say "build failed ($preset); full log: $dir/build.log"
    exit 1
  fi
}

cmd=${1:-help}
shift || true
case "$cmd" in
  build)
    build "${1:-release}"
    ;;
  test)
    preset=${1:-release}
    build "$preset"
    export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/restyle-runtime.XXXXXX)}
    chmod 700 "$XDG_RUNTIME_DIR"
    say "testing ($preset)"
    # ctest's summary line is the last thing printed.
    ctest --test-dir "$(dir_of "$preset")" -j "$(nproc)" --output-on-failure --timeout 300
    ;;
  demo)
    build release
    # The Vulkan loader warns about Wayland without a runtime directory.
    export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/restyle-runtime.XXXXXX)}
    exec build/bin/restyle demo --out demo-out "$@"
    ;;
  bench)
    build release
    exec bench/run.sh "$@"
    ;;
  fuzz)
    # Each fuzzer X_fuzz is built from tests/fuzz/X_fuzz.cpp, its corpus is
    # tests/fuzz/corpus/X; only the fuzzers are built, not the whole tree.
    arg=${1:-60}
    # (libFuzzer takes -max_total_time=0 as no limit.)
    if [[ "$arg" != replay && ! "$arg" =~ ^[1-9][0-9]*$ ]]; then
      echo "x: fuzz takes SECONDS (at least 1) or 'replay', not '$arg'" >&2
      exit 2
    fi
    fuzzers=()
    for src in tests/fuzz/*_fuzz.cpp; do fuzzers+=("$(basename "$src" .cpp)"); done
    build fuzz "${fuzzers[@]}"
    for name in "${fuzzers[@]}"; do
      corpus="tests/fuzz/corpus/${name%_fuzz}"
      if [[ "$arg" == replay ]]; then
        # Every input once, as files: libFuzzer runs each and writes nothing.
        inputs=("$corpus"/*)
        say "replaying $corpus through $name (${#inputs[@]} inputs)"
        build-fuzz/bin/"$name" "${inputs[@]}" > "build-fuzz/$name-replay.log" 2>&1 || {
          tail -40 "build-fuzz/$name-replay.log" >&2
          say "$name failed on its corpus; full log: build-fuzz/$name-replay.log"
          exit 1
        }
      else
        work=$(mktemp -d)
        say "fuzzing $name for ${arg}s (corpus $corpus, new inputs in $work)"
        build-fuzz/bin/"$name" -max_total_time="$arg" -print_final_stats=1 "$work" "$corpus"
      fi
    done
    ;;
  help|-h|--help)
    sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
    ;;
  *)
    echo "x: unknown command '$cmd' (try ./x help)" >&2
    exit 2
    ;;
esac
