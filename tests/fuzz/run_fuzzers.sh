#!/usr/bin/env bash
# Fuzzes every reader of the project for a bounded time (not part of the
# default test run): builds build-fuzz/ with clang-14, libFuzzer and the
# address and undefined-behaviour sanitizers (TRYON_FUZZ_TARGETS), gathers a
# seed corpus per reader (tests/fuzz/seeds/<entry>/, plus small real files
# from ../shared/data, Debian's assimp-testmodels and data/), runs each
# target for SECONDS, and keeps what it finds in build-fuzz/findings/<entry>/.
# A finding, once fixed, goes to tests/fuzz/regressions/<entry>/, which the
# default test run replays (tests/fuzz/regression_test.cpp).
#
#   tests/fuzz/run_fuzzers.sh [SECONDS [ENTRY ...]]     (default: 60 s, every entry)
#
# Exit status: 0 nothing found, 1 a target found a crash, a sanitizer report,
# a leak, a timeout (10 s) or an out-of-memory (2 GB) input.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
shift || true
entries=("$@")
if [ ${#entries[@]} -eq 0 ]; then
  entries=(obj ply off stl mtl mhclo bvh json skeleton pipeline_config bind_config mapping measure_definition
           manifest_json manifest_yaml binding skin_weights shape_model)
fi
build=build-fuzz
data=${TRYON_DATA_DIR:-../shared/data}
assimp=/usr/share/assimp/models

command -v clang++-14 >/dev/null || { echo "needs clang++-14 and libclang-rt-14-dev (apt-get install -y clang-14 libclang-rt-14-dev)" >&2; exit 2; }
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTRYON_FUZZ_TARGETS=ON -DTRYON_BUILD_TESTS=OFF -DTRYON_BUILD_BENCHMARKS=OFF >/dev/null
targets=()
for e in "${entries[@]}"; do targets+=("fuzz_$e"); done
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

# Real files as seeds, copied into the build folder (never into the repo),
# only small ones: libFuzzer runs each input many thousand times.
real_seeds() {  # entry, then files
  local entry=$1
  shift
  mkdir -p "$build/real/$entry"
  for f in "$@"; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 262144 ] && cp "$f" "$build/real/$entry/" || true
  done
}
shopt -s nullglob
real_seeds obj "$assimp"/OBJ/*.obj "$data"/makehuman/clothes/*/*.obj
real_seeds ply "$assimp"/PLY/*.ply
real_seeds off "$assimp"/OFF/*
real_seeds stl "$assimp"/STL/*
real_seeds mhclo "$data"/makehuman/clothes/*/*.mhclo
real_seeds bvh "$assimp"/BVH/*.bvh data/examples/*.bvh "$data"/bvh/*.bvh "$data"/makehuman/poses/*.bvh
real_seeds json data/measure/*.json data/skeleton/*.json data/examples/*.json
real_seeds skeleton data/skeleton/*.json
real_seeds measure_definition data/measure/*.json
real_seeds manifest_json data/examples/*.json
real_seeds manifest_yaml data/examples/*.yaml

status=0
for e in "${entries[@]}"; do
  mkdir -p "$build/corpus/$e" "$build/findings/$e" "$build/real/$e"
  dict=()
  [ -f "tests/fuzz/$e.dict" ] && dict=(-dict="tests/fuzz/$e.dict")
  echo "== fuzz_$e: $seconds s"
  if ! "$build/fuzz_targets/fuzz_$e" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -print_final_stats=1 "${dict[@]}" -artifact_prefix="$build/findings/$e/" \
       "$build/corpus/$e" "tests/fuzz/seeds/$e" "$build/real/$e" 2>"$build/findings/$e/log.txt"; then
    status=1
    echo "   FOUND something: $build/findings/$e/ (log.txt)"
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/findings/$e/log.txt" | sed 's/^/   /' || true
done
exit $status
