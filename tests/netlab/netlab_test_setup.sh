# Sourced by the netlab tests: skips (exit 77) where netlab cannot run, gives the test a
# netlab of its own (prefix $1 and the shell's pid, so that runs from two checkouts at once
# do not meet; state in $work/state) that is torn down on exit, and reports the failing line.
skip() { echo "SKIP: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "netlab needs root"
command -v ip > /dev/null && command -v tc > /dev/null || skip "ip or tc is missing"
prefix=$1$$
ip netns add "$prefix-probe" 2> /dev/null || skip "network namespaces are not available"
ip netns del "$prefix-probe"
rm -rf "$work" && mkdir -p "$work"
export NETLAB_PREFIX=$prefix NETLAB_DIR=$work/state  # not a user's netlab
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND" >&2' ERR
trap '"$netlab" down > /dev/null 2>&1 || true' EXIT
