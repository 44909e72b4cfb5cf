#!/usr/bin/env bash
# Install what is needed, build, and run the main job on the built-in default
# models (models/normal.yaml, models/flexible-ankle.yaml, models/sach.yaml).
# Results go to out/ (override with OUT=dir).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
out=${OUT:-out}
mkdir -p "$out"
for m in normal flexible-ankle sach; do
  ./build/gait generate "models/$m.yaml" -o "$out/generated"
done
echo "main job done: results in $out/"
