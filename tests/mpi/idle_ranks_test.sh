#!/usr/bin/env bash
# Render ranks waiting for rank 0's next camera must not spin (OpenMPI's blocking
# receives busy-poll by default). cluster-app renders one frame, then rank 0 waits
# IDLE seconds for its next line on stdin; the CPU time (utime + stime from
# /proc/PID/stat) each render rank uses over that wait must stay under 5 % of a core.
set -euo pipefail
app=$1 mpiexec=$2 work=$3
idle=${IDLE:-4}
rm -rf "$work" && mkdir -p "$work"
camera='{"azimuth": 30, "width": 96, "height": 64}'
# Rank 0's stdin is a FIFO this script writes to: the second camera comes only after the
# measured wait, however long the start took.
mkfifo "$work/cameras"
"$mpiexec" --oversubscribe --bind-to none -np 3 "$app" 1x2 20000 < "$work/cameras" > "$work/out.jsonl" 2> "$work/err.txt" &
job=$!
exec 3> "$work/cameras"
echo "$camera" >&3
for _ in $(seq 600); do [ -s "$work/out.jsonl" ] && break; sleep 0.1; done
[ -s "$work/out.jsonl" ] || { echo "no first frame"; cat "$work/err.txt"; exit 1; }
sleep 1  # the first frame's tail (reports) is over
exe=$(readlink -f "$app")
pids=$(for p in $(pgrep -f "$app 1x2 20000"); do [ "$(readlink -f "/proc/$p/exe" 2> /dev/null)" = "$exe" ] && echo "$p"; done)
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
declare -A before
for p in $pids; do before[$p]=$(ticks "$p"); done
sleep "$idle"
hz=$(getconf CLK_TCK)
status=0
for p in $pids; do
  used=$(( $(ticks "$p") - before[$p] ))
  share=$(awk -v t="$used" -v hz="$hz" -v s="$idle" 'BEGIN {printf "%.2f", 100 * t / hz / s}')
  echo "pid $p: ${share} % of a core over ${idle} s of waiting"
  awk -v s="$share" 'BEGIN {exit !(s < 5)}' || status=1
done
[ "$(echo "$pids" | wc -w)" -eq 3 ] || { echo "expected 3 ranks, found: $pids"; status=1; }
echo "$camera" >&3
exec 3>&-
wait "$job" || { echo "cluster-app failed"; cat "$work/err.txt"; status=1; }
[ "$(wc -l < "$work/out.jsonl")" -eq 2 ] || { echo "expected 2 frames"; status=1; }
exit $status
