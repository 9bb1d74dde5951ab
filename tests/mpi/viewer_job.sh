# Shared by the MPI failure tests that run the viewer in the background (sourced).

# The newest viewer rank process whose command line matches PATTERN (not the launcher,
# whose command line matches too).
newest_viewer_rank() {
  local victim=""
  for pid in $(pgrep -f "$1"); do
    [ "$(cat /proc/"$pid"/comm 2> /dev/null)" = "sortboth-viewer" ] && victim=$pid
  done
  echo "$victim"
}

# Waits up to SECONDS for process PID to end; fails if it still runs.
wait_for_job_end() {
  local pid=$1 seconds=$2
  for _ in $(seq 1 $((seconds * 2))); do kill -0 "$pid" 2> /dev/null || return 0; sleep 0.5; done
  ! kill -0 "$pid" 2> /dev/null
}
