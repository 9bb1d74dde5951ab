#!/usr/bin/env bash
# The viewer over shaped TCP between network namespaces (scripts/netlab, 2x2 at the 2004
# rates) renders frames bit-identical to the single-process render, and `down` leaves no
# namespace, veth or qdisc behind. Skips (77) where namespaces are not available.
# Usage: viewer_over_netlab_test.sh NETLAB VIEWER COMPARE WORK_DIR
set -euo pipefail
netlab=$1 viewer=$2 compare=$3 work=$4
# shellcheck source=netlab_test_setup.sh
source "$(dirname "$0")/netlab_test_setup.sh" nlv
"$netlab" up 4 --layout 2x2 --preset 2004
common=(--triangles 60000 --group-size 1024 --size 161x121 --frames 2)
"$viewer" "${common[@]}" --out "$work/ref_%04d.exr" > /dev/null
timeout 300 "$netlab" run -- "$viewer" "${common[@]}" --layout 2x2 --out "$work/net_%04d.exr" --stats "$work/stats.jsonl" \
  > "$work/run.log" 2>&1 || { cat "$work/run.log" >&2; exit 1; }
for f in 0000 0001; do "$compare" "$work/ref_$f.exr" "$work/net_$f.exr"; done
grep -q '"bytes_to_display"' "$work/stats.jsonl"
"$netlab" down
left=$(ip netns list | grep -c "^$NETLAB_PREFIX-" || true)
[[ $left -eq 0 ]] || { echo "FAIL: $left namespaces left after down"; exit 1; }
ip link | grep -q "$NETLAB_PREFIX-" && { echo "FAIL: a veth is left in the root namespace"; exit 1; }
echo "netlab: frames equal the single render; down left nothing"
