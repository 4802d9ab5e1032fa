#!/usr/bin/env bash
# Runs shipped scenes and prints, per scene, the end-state hash and checksums of the outputs
# that do not carry wall times: a refactor must leave every line unchanged.
#   bash tools/scene-hashes.sh [BUILD_DIR] [SCENE ...]
# Default: the quick scenes and quick grain tests (the paper-scale tests, their components,
# paper/, sweeps/ and calibration/ take minutes to hours or are not scenes). A grain test prints
# one line per component.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build}"
shift || true
scenes=("$@")
if ((${#scenes[@]} == 0)); then
  mapfile -t scenes < <(find scenarios/quick -name '*.toml' -not -path '*/components/*' | sort)
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for scene in "${scenes[@]}"; do
  out="$tmp/$(echo "$scene" | tr '/' '_')"
  "$build/agedem" --log warn run "$scene" --out "$out" >/dev/null
  dirs=("$out")
  [ -d "$out/halfgrain" ] && dirs=("$out/halfgrain" "$out/contact")
  for d in "${dirs[@]}"; do
    hash=$(grep -o '"state_hash": "[0-9a-f]*"' "$d/summary.json" | cut -d'"' -f4)
    sums=$(cd "$d" && md5sum convergence.csv failures.csv | awk '{print substr($1,1,12)}' | tr '\n' ' ')
    printf '%s%s state=%s outputs=%s\n' "$scene" "${d#"$out"}" "$hash" "$sums"
  done
done
