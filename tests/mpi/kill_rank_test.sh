#!/usr/bin/env bash
# A render rank killed mid-run: the job must end (no hang) with a non-zero exit, the
# output must name the lost rank, and no partial frame (temporary file) may be left.
set -u
viewer=$1
mpiexec=$2
work=$3
source "$(dirname "$0")/viewer_job.sh"
rm -rf "$work" && mkdir -p "$work"
"$mpiexec" --oversubscribe --bind-to none -np 5 "$viewer" --triangles 100000 --layout 2x2 --frames 100000 \
  --size 320x240 --out "$work/f_%06d.exr" > "$work/log.txt" 2>&1 &
launcher=$!
# Wait until frames are being written, then kill one render rank.
for _ in $(seq 1 120); do
  if ls "$work"/f_000002.exr > /dev/null 2>&1; then break; fi
  sleep 0.5
done
victim=$(newest_viewer_rank "sortboth-viewer.*frames 100000")
if [ -z "$victim" ]; then echo "FAIL: viewer not running"; cat "$work/log.txt"; exit 1; fi
kill -9 "$victim"
if ! wait_for_job_end "$launcher" 30; then
  echo "FAIL: the job still runs 30 s after a rank was killed"
  pkill -9 -f "sortboth-viewer.*frames 100000"
  exit 1
fi
wait "$launcher"
status=$?
[ "$status" -ne 0 ] || { echo "FAIL: exit status 0 after losing a rank"; exit 1; }
grep -q "rank [0-9]" "$work/log.txt" || { echo "FAIL: the lost rank is not named"; cat "$work/log.txt"; exit 1; }
if ls -a "$work" | grep -q "tmp"; then echo "FAIL: a partial frame was left behind"; ls -a "$work"; exit 1; fi
echo "ok: exit $status, lost rank named, $(ls "$work"/*.exr | wc -l) complete frames, no partial frame"
