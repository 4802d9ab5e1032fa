#!/usr/bin/env bash
# Runs shipped scenes and prints, per scene, the end-state hash and checksums of the outputs
# that do not carry wall times: a refactor must leave every line unchanged.
#   bash tools/scene-hashes.sh [BUILD_DIR] [SCENE ...]   (default: every scene but paper/)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build}"
shift || true
scenes=("$@")
if ((${#scenes[@]} == 0)); then
  mapfile -t scenes < <(find scenarios -name '*.toml' -not -path 'scenarios/paper/*' | sort)
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for scene in "${scenes[@]}"; do
  out="$tmp/$(echo "$scene" | tr '/' '_')"
  "$build/agedem" --log warn run "$scene" --out "$out" >/dev/null
  hash=$(grep -o '"state_hash": "[0-9a-f]*"' "$out/summary.json" | cut -d'"' -f4)
  sums=$(cd "$out" && md5sum convergence.csv failures.csv | awk '{print substr($1,1,12)}' | tr '\n' ' ')
  printf '%s state=%s outputs=%s\n' "$scene" "$hash" "$sums"
done
