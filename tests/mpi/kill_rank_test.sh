#!/usr/bin/env bash
# A render rank killed mid-run (SIGKILL): the job must end (no hang) with a non-zero exit,
# and no partial frame (temporary file) may be left. Twice:
# 1. plain mpirun, which ends the job itself once a rank dies: a non-zero exit;
# 2. mpirun --enable-recovery, which lets the other ranks run on: the library must notice
#    (--rank-timeout 5) and rank 0's message must name the killed rank. (OpenMPI 4.1
#    exits 0 after MPI_Abort in this mode, so the exit status is checked in run 1.)
set -u
viewer=$1
mpiexec=$2
work=$3
source "$(dirname "$0")/viewer_job.sh"

# Runs the viewer in the background with mpirun OPTIONS, kills one render rank once frames
# are written; sets victim_rank and status. Fails when the job outlives the kill by 30 s.
run_and_kill() {
  rm -rf "$work" && mkdir -p "$work"
  "$mpiexec" --oversubscribe --bind-to none --tag-output "$@" -np 5 "$viewer" --triangles 100000 --layout 2x2 --frames 100000 \
    --rank-timeout 5 --size 320x240 --out "$work/f_%06d.exr" > "$work/log.txt" 2>&1 &
  local launcher=$!
  for _ in $(seq 1 120); do ls "$work"/f_000002.exr > /dev/null 2>&1 && break; sleep 0.5; done
  local victim
  victim=$(newest_viewer_rank "sortboth-viewer.*frames 100000")
  [ -n "$victim" ] || { echo "FAIL: viewer not running"; cat "$work/log.txt"; exit 1; }
  victim_rank=$(tr '\0' '\n' < /proc/"$victim"/environ | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')
  kill -9 "$victim"
  if ! wait_for_job_end "$launcher" 30; then
    echo "FAIL: the job still runs 30 s after rank $victim_rank was killed ($*)"
    pkill -9 -f "sortboth-viewer.*frames 100000"
    exit 1
  fi
  wait "$launcher"
  status=$?
  if ls -a "$work" | grep -q "tmp"; then echo "FAIL: a partial frame was left behind ($*)"; ls -a "$work"; exit 1; fi
}

run_and_kill
[ "$status" -ne 0 ] || { echo "FAIL: exit status 0 after losing rank $victim_rank"; exit 1; }
frames=$(ls "$work"/*.exr | wc -l)

run_and_kill --enable-recovery
# Rank 0's own line (not mpirun's notice) must name the lost rank.
named=$(tr '\r' '\n' < "$work/log.txt" | grep -o "^\[1,0\]<stderr>:sortboth-viewer: .*rank $victim_rank did not answer.*" | head -1)
[ -n "$named" ] || { echo "FAIL: rank 0's message does not name the killed rank $victim_rank"; tr '\r' '\n' < "$work/log.txt" | grep -v "frame [0-9]"; exit 1; }
echo "ok: plain mpirun exit $status, $frames complete frames, no partial frame; with recovery rank 0 said: ${named#*<stderr>:}"
