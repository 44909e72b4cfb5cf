#!/usr/bin/env bash
# The project's test command: builds and runs the whole CTest suite twice,
# optimised and under AddressSanitizer + UndefinedBehaviorSanitizer, then runs
# the model-file fuzzer for a bounded time.
#   scripts/test.sh            everything
#   scripts/test.sh --fast     the optimised build's tests only
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"
[ "${1:-}" = "--fast" ] && exit 0

cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan -j "$jobs" -LE no-sanitize

if command -v clang >/dev/null && [ -f generator/fuzz_model.c ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "$jobs" --target fuzz_model
  mkdir -p build-fuzz/corpus
  cp models/*.yaml tests/models/*.yaml build-fuzz/corpus/ 2>/dev/null || true
  ./build-fuzz/generator/fuzz_model -max_total_time="${GAIT_FUZZ_SECONDS:-60}" \
      -max_len=16384 -timeout=10 build-fuzz/corpus
fi
