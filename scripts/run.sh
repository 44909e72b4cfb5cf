#!/usr/bin/env bash
# Install what is needed, build, and run the main job on the built-in default
# models (models/normal.yaml, models/flexible-ankle.yaml, models/sach.yaml):
#   1. regenerate each walker's equations of motion       -> out/generated/
#   2. simulate each walker for 10 s: walking verdict, muscle fatigue and Phi
#                                                          -> out/simulate/<model>/
#   3. the study: each walker's gait optimised (pattern search, every
#      processor), then the figures, tables and report.html of thesis
#      Chapter 7 (about 3.2 minutes on 2 cores; QUICK=1: initial gaits, short
#      runs, seconds)                                      -> out/study/
# Results go to out/ (override with OUT=dir).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
out=${OUT:-out}
mkdir -p "$out/generated" "$out/simulate"
for m in normal flexible-ankle sach; do
  ./build/gait generate "models/$m.yaml" -o "$out/generated"
done
for m in normal flexible-ankle sach; do
  echo "== gait simulate --model models/$m.yaml"
  # exit 1 means the run finished but the walker did not pass the walking verdict
  ./build/gait simulate --model "models/$m.yaml" --out "$out/simulate/$m" || [ $? -eq 1 ]
done
if [ "${QUICK:-0}" = 1 ]; then
  echo "== gait study --quick"
  ./build/gait study --quick --out "$out/study"
else
  echo "== gait study (optimises the three walkers first)"
  ./build/gait study --out "$out/study"
fi
echo "main job done: results in $out/ (open $out/study/report.html)"
