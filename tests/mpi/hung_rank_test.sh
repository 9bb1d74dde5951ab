#!/usr/bin/env bash
# A render rank that stops answering (SIGSTOP) mid-run: with --rank-timeout 5 the job
# must end within 40 s with a non-zero exit, rank 0 must name the stopped rank, and no
# partial frame may be left behind.
set -u
viewer=$1 mpiexec=$2 work=$3
source "$(dirname "$0")/viewer_job.sh"
rm -rf "$work" && mkdir -p "$work"
"$mpiexec" --oversubscribe --bind-to none --tag-output -np 5 "$viewer" --triangles 100000 --layout 2x2 --frames 100000 --rank-timeout 5 \
  --size 320x240 --out "$work/f_%06d.exr" > "$work/log.txt" 2>&1 &
launcher=$!
for _ in $(seq 1 120); do ls "$work"/f_000002.exr > /dev/null 2>&1 && break; sleep 0.5; done
victim=$(newest_viewer_rank "sortboth-viewer.*rank-timeout 5")
[ -n "$victim" ] || { echo "FAIL: viewer not running"; cat "$work/log.txt"; exit 1; }
victim_rank=$(tr '\0' '\n' < /proc/"$victim"/environ | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')
kill -STOP "$victim"
start=$(date +%s)
if ! wait_for_job_end "$launcher" 40; then
  echo "FAIL: the job still runs 40 s after a rank stopped answering"
  pkill -9 -f "sortboth-viewer.*rank-timeout 5"
  exit 1
fi
wait "$launcher"
status=$?
kill -9 "$victim" 2> /dev/null
[ "$status" -ne 0 ] || { echo "FAIL: exit status 0 with a stopped rank"; exit 1; }
grep -q "^\[1,0\]<stderr>:.*rank $victim_rank did not answer" "$work/log.txt" ||
  { echo "FAIL: rank 0 did not name rank $victim_rank as not answering"; cat "$work/log.txt"; exit 1; }
if ls -a "$work" | grep -q "tmp"; then echo "FAIL: a partial frame was left behind"; ls -a "$work"; exit 1; fi
echo "ok: exit $status after $(( $(date +%s) - start )) s, rank 0: $(grep -o "rank $victim_rank did not answer rank [0-9]*" "$work/log.txt" | head -1)"
