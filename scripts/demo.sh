#!/usr/bin/env bash
# The main job, for now: set-up, build, then render every built-in world in
# front of a doorplate (camera + laser pictures) and drive the simulated robot
# along the hotel5 corridor, recording a TUM-style data set with ground truth.
# Everything is written under ${SIGNMAP_DEMO_OUT:-out/demo}.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
BIN=${SIGNMAP_BUILD_DIR:-build}/bin
OUT=${SIGNMAP_DEMO_OUT:-out/demo}
mkdir -p "$OUT"

echo "== built-in worlds"
"$BIN/signmap" sim list

# One door-area view per world: world and door id.
for pair in hotel5:d512 office:d512 loop:d101 scenes:d201; do
  world=${pair%%:*}; door=${pair##*:}
  echo "== $world: in front of door $door"
  "$BIN/signmap" sim render --world "$world" --door "$door" --difficulty easy --out "$OUT/$world-$door"
done
echo "== hotel5: looking down the corridor"
"$BIN/signmap" sim render --world hotel5 --pose 3,0,0 --difficulty medium --out "$OUT/hotel5-corridor"

echo "== hotel5: drive the corridor and record a data set"
"$BIN/signmap" sim drive --world hotel5 --out "$OUT/hotel5-drive" --seed 1 --difficulty easy

echo "demo: pictures and data set in $OUT"
ls -1 "$OUT"
