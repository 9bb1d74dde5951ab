#!/usr/bin/env bash
# Faults on real links (scripts/netlab, 2x2 at the 2004 rates):
# - 5 % packet loss on the link of rank 2: the frames stay bit-identical to the
#   single-process render, only slower;
# - a 200 ms delay each way on the link of rank 1 (a userspace delay line): the frames
#   stay bit-identical, each one slower by the delay's round trips, and response feedback
#   moves most of the frame away from rank 1's cluster;
# - rank 3's link cut mid-run: the job ends within seconds of the rank timeout, a message
#   names rank 3, and no partial frame is left.
# Skips (77) where namespaces are not available.
# Usage: faults_over_netlab_test.sh NETLAB VIEWER COMPARE WORK_DIR
set -euo pipefail
netlab=$1 viewer=$2 compare=$3 work=$4
# shellcheck source=netlab_test_setup.sh
source "$(dirname "$0")/netlab_test_setup.sh" nlf
command -v clang > /dev/null || { echo "SKIP: clang (for the loss classifier) is missing"; exit 77; }
"$netlab" up 4 --layout 2x2 --preset 2004
now() { date +%s.%N; }
seconds() { awk "BEGIN { printf \"%.1f\", $2 - $1 }"; }

common=(--triangles 60000 --group-size 1024 --size 161x121 --frames 3)
"$viewer" "${common[@]}" --out "$work/ref_%04d.exr" > /dev/null
# The viewer over the netlab into $work/NAME_%04d.exr, with any further ARGS; prints the
# seconds it took.
timed_run() {
  local start name=$1
  shift
  start=$(now)
  timeout 300 "$netlab" run -- "$viewer" "${common[@]}" --layout 2x2 --out "$work/${name}_%04d.exr" "$@" > "$work/$name.log" 2>&1 ||
    { cat "$work/$name.log" >&2; exit 1; }
  seconds "$start" "$(now)"
}
clean=$(timed_run clean)
"$netlab" loss 2 5
lossy=$(timed_run lossy)
"$netlab" loss 2 0
for f in 0000 0001 0002; do "$compare" "$work/ref_$f.exr" "$work/lossy_$f.exr"; done
echo "netlab: 5 % loss on rank 2: frames equal the single render; run ${clean} s clean, ${lossy} s lossy"

"$netlab" delay 1 200
late=$(timed_run late --response-feedback on --stats "$work/late.jsonl")
"$netlab" delay 1 0
for f in 0000 0001 0002; do "$compare" "$work/ref_$f.exr" "$work/late_$f.exr"; done
# Three frames, each with at least a command to rank 1 and its answer: 4 x 200 ms late, at least.
awk "BEGIN { exit !($late - $clean >= 1.2) }" || { echo "FAIL: a 200 ms delay made the run only $late s against $clean s"; exit 1; }
# Rank 1 heads cluster 0 (ranks 1 and 2): its share of the triangles drawn, frame by frame.
shares=$(python3 -c '
import json, sys
for line in open(sys.argv[1]):
    t = json.loads(line)["node_triangles"]
    print("%.3f" % ((t[0] + t[1]) / max(sum(t), 1)))' "$work/late.jsonl" | tr "\n" " ")
read -r -a share <<< "$shares"
awk "BEGIN { exit !(${share[2]} < 0.2) }" ||
  { echo "FAIL: response feedback left rank 1's cluster ${share[2]} of the last frame (frames: $shares)"; exit 1; }
echo "netlab: 200 ms each way on rank 1: frames equal the single render; run ${clean} s clean, ${late} s late;" \
  "its cluster's share of the triangles by frame: $shares"

mkdir "$work/cut"
"$netlab" run -- "$viewer" --triangles 60000 --size 161x121 --frames 100000 --layout 2x2 --rank-timeout 3 \
  --out "$work/cut/f_%06d.exr" > "$work/cut.log" 2>&1 &
job=$!
for _ in $(seq 1 600); do [[ -f $work/cut/f_000005.exr ]] && break; sleep 0.1; done  # frames are flowing
[[ -f $work/cut/f_000005.exr ]] || { cat "$work/cut.log" >&2; echo "FAIL: no frames within 60 s"; exit 1; }
"$netlab" cut 3
cut=$(now)
for _ in $(seq 1 600); do kill -0 "$job" 2> /dev/null || break; sleep 0.1; done
if kill -0 "$job" 2> /dev/null; then
  kill -9 "$job"
  echo "FAIL: the job still ran 60 s after rank 3's link was cut"; exit 1
fi
ended=$(seconds "$cut" "$(now)")
"$netlab" down > /dev/null  # also ends the daemon behind the cut link
left=$(pgrep -fc "orted.*$NETLAB_DIR" || true)
[[ $left -eq 0 ]] || { echo "FAIL: $left daemons left after down"; exit 1; }
if wait "$job"; then echo "FAIL: the job exited 0 after a cut link"; exit 1; fi
grep -q "rank 3 did not answer\|10.77.0.4" "$work/cut.log" || { cat "$work/cut.log" >&2; echo "FAIL: no message names rank 3"; exit 1; }
stray=$(find "$work/cut" -type f ! -regex '.*/f_[0-9]+\.exr' | wc -l)
[[ $stray -eq 0 ]] || { find "$work/cut" -type f ! -regex '.*/f_[0-9]+\.exr' >&2; echo "FAIL: a partial frame was left"; exit 1; }
echo "netlab: rank 3's link cut: the job ended ${ended} s later (rank timeout 3 s), naming rank 3; no partial frame"
tr "\r" "\n" < "$work/cut.log" | grep -m1 -o "sortboth-viewer: rank [0-9]* did not answer.*\|lost communication.*" || true
