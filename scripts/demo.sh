#!/usr/bin/env bash
# The main job: set-up, build, then the three services on localhost
# (ocr-service, map-service with a SQLite map under the output folder,
# slam-service) and the simulated demo robot using them: it maps the hotel5
# corridor (slam-service MAPPING session, doorplates read by ocr-service and
# placed on the wall into map-service), finds "room 512" with SearchPlaces,
# localizes on the stored map from another start (LOCALIZATION session) and
# drives to the room on an A* path; then the same on the office's main
# corridor for a person's name ("anna weber"). Then one door-area picture per
# built-in world. Everything is written under ${SIGNMAP_DEMO_OUT:-out/demo}; the
# summary is printed at the end and kept in summary.txt.
#
# Environment: SIGNMAP_BUILD_DIR (build), SIGNMAP_DEMO_OUT (out/demo),
# SIGNMAP_DEMO_SKIP_BUILD=1 (reuse the build, skip set-up and build),
# SIGNMAP_DEMO_RECORD=1 (also record the hotel5 data set with images, as
# `signmap sim drive`; several minutes and ~800 MB), SIGNMAP_DEMO_PORT_BASE
# (ports BASE+2/+3/+4 on 127.0.0.1 for ocr/map/slam, default 50050).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${SIGNMAP_DEMO_SKIP_BUILD:-0}" != 1 ]; then
  scripts/setup.sh
  scripts/build.sh
fi
BIN=${SIGNMAP_BUILD_DIR:-build}/bin
OUT=${SIGNMAP_DEMO_OUT:-out/demo}
BASE=${SIGNMAP_DEMO_PORT_BASE:-50050}
OCR=127.0.0.1:$((BASE + 2)) MAP=127.0.0.1:$((BASE + 3)) SLAM=127.0.0.1:$((BASE + 4))
mkdir -p "$OUT/logs"
t0=$(date +%s)

pids=()
stop_services() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  pids=()
}
trap stop_services EXIT

# Waits until the server at $1 reports SERVING (up to $2 seconds).
wait_healthy() {
  local addr=$1 limit=$2 i
  for ((i = 0; i < limit * 2; i++)); do
    if "$BIN/signmap-health" --addr "$addr" --connect_timeout_ms 500 >/dev/null 2>&1; then return 0; fi
    sleep 0.5
  done
  echo "demo: the service at $addr did not become healthy in ${limit} s (logs in $OUT/logs)" >&2
  return 1
}

echo "== services on 127.0.0.1 (logs in $OUT/logs)"
rm -f "$OUT/map.db" "$OUT/map.db-wal" "$OUT/map.db-shm"
"$BIN/signmap-map-service" --listen_address "$MAP" --db_path "$OUT/map.db" >"$OUT/logs/map-service.log" 2>&1 &
pids+=($!)
wait_healthy "$MAP" 30
"$BIN/signmap-slam-service" --listen_address "$SLAM" --map_service_address "$MAP" \
  >"$OUT/logs/slam-service.log" 2>&1 &
pids+=($!)
"$BIN/signmap-ocr-service" --listen_address "$OCR" --workers 2 >"$OUT/logs/ocr-service.log" 2>&1 &
pids+=($!)
wait_healthy "$SLAM" 30
wait_healthy "$OCR" 120
echo "   ocr-service $OCR, map-service $MAP (SQLite $OUT/map.db), slam-service $SLAM: SERVING"

ROBOT=("$BIN/signmap-demo-robot" --ocr_address "$OCR" --map_address "$MAP" --slam_address "$SLAM" --seed 1)
echo "== demo robot: map hotel5, find room 512, localize near the far end, go there"
"${ROBOT[@]}" --world hotel5 --map_id hotel5 --queries "room 512;room 527" --goal "room 512" \
  --localize_at 38.0,0.3,3.14159 --summary_file "$OUT/summary-hotel5.txt" | tee "$OUT/logs/demo-robot-hotel5.log"
# hotel5's plates carry room numbers only; the office's carry names too.
echo "== demo robot: map the office's main corridor, find Anna Weber, go there"
"${ROBOT[@]}" --world office --map_id office --mapping_to 16,0 --queries "anna weber;john smith" \
  --goal "anna weber" --localize_at 14.0,0.3,3.14159 --summary_file "$OUT/summary-office.txt" \
  | tee "$OUT/logs/demo-robot-office.log"
cat "$OUT/summary-hotel5.txt" "$OUT/summary-office.txt" >"$OUT/summary.txt"
stop_services
robot_s=$(($(date +%s) - t0))

# One door-area view per world: world and door id.
for pair in hotel5:d512 office:d512 loop:d101 scenes:d201; do
  world=${pair%%:*}; door=${pair##*:}
  echo "== $world: in front of door $door"
  "$BIN/signmap" sim render --world "$world" --door "$door" --difficulty easy --out "$OUT/$world-$door"
done
echo "== hotel5: looking down the corridor"
"$BIN/signmap" sim render --world hotel5 --pose 3,0,0 --difficulty medium --out "$OUT/hotel5-corridor"
if [ "${SIGNMAP_DEMO_RECORD:-0}" = 1 ]; then
  echo "== hotel5: drive the corridor and record a data set"
  "$BIN/signmap" sim drive --world hotel5 --out "$OUT/hotel5-drive" --seed 1 --difficulty easy
fi

echo
cat "$OUT/summary.txt"
echo "demo: services + robot ${robot_s} s, total $(($(date +%s) - t0)) s; output in $OUT"
