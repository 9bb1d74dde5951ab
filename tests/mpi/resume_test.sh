#!/usr/bin/env bash
# --resume: a run killed after a few frames, resumed, gives every frame of the sequence,
# each equal to the single-process render of its camera; frames already on disk are kept.
set -u
viewer=$1 mpiexec=$2 compare=$3 work=$4
frames=60
rm -rf "$work" && mkdir -p "$work/ref" "$work/run"
common=(--triangles 200000 --size 480x360 --frames $frames)
"$viewer" "${common[@]}" --out "$work/ref/f_%04d.exr" > /dev/null 2>&1 || { echo "FAIL: reference run"; exit 1; }
"$mpiexec" --oversubscribe --bind-to none -np 5 "$viewer" "${common[@]}" --layout 2x2 --out "$work/run/f_%04d.exr" > "$work/first.txt" 2>&1 &
launcher=$!
for _ in $(seq 1 240); do ls "$work"/run/f_0003.exr > /dev/null 2>&1 && break; sleep 0.25; done
kill -TERM "$launcher" 2> /dev/null
wait "$launcher" 2> /dev/null
written=$(ls "$work"/run/f_*.exr 2> /dev/null | wc -l)
[ "$written" -ge 4 ] || { echo "FAIL: only $written frames before the kill"; cat "$work/first.txt"; exit 1; }
[ "$written" -lt $frames ] || echo "note: the first run finished before the kill"
before=$(stat -c %Y "$work/run/f_0000.exr")
sleep 1.1  # a rewritten frame would get a newer modification time
"$mpiexec" --oversubscribe --bind-to none -np 5 "$viewer" "${common[@]}" --layout 2x2 --out "$work/run/f_%04d.exr" --resume \
  > "$work/resumed.txt" 2>&1 || { echo "FAIL: the resumed run failed"; cat "$work/resumed.txt"; exit 1; }
grep -q "resume skipped" "$work/resumed.txt" || { echo "FAIL: nothing was skipped"; cat "$work/resumed.txt"; exit 1; }
[ "$(stat -c %Y "$work/run/f_0000.exr")" = "$before" ] || { echo "FAIL: frame 0 was rendered again"; exit 1; }
ls -a "$work/run" | grep -q tmp && { echo "FAIL: a partial frame was left behind"; exit 1; }
for f in $(seq -f %04g 0 $((frames - 1))); do
  "$compare" "$work/ref/f_$f.exr" "$work/run/f_$f.exr" > /dev/null 2>&1 || { echo "FAIL: frame $f differs from the single render"; exit 1; }
done
echo "ok: killed after $written frames, resumed, all $frames frames equal the single-process render"
