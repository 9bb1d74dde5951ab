# Sourced by the benchmark scripts whose output the docs quote. `save_stdout FILE "$0" "$@"`
# runs the calling script again with SB_SAVING=1, prints its stdout as usual, and once it
# succeeds writes FILE (under results/): a line naming the command, the machine's cores
# and the date, then the output as a text block. The docs include FILE verbatim
# (scripts/check-docs checks they still match). Returns at once inside the re-run.
save_stdout() {
  local file=$1
  shift
  [ -n "${SB_SAVING:-}" ] && return 0
  local capture status
  capture=$(mktemp)
  SB_SAVING=1 "$@" | tee "$capture" && status=0 || status=$?
  if [ "$status" -eq 0 ]; then
    mkdir -p "$(dirname "$file")"
    {
      echo "\`$*\` on $(nproc) cores, $(date -u +%Y-%m-%d):"
      echo
      echo '```text'
      cat "$capture"
      echo '```'
    } > "$file.tmp"
    mv "$file.tmp" "$file"
    echo "$(basename "$1"): wrote $file" >&2
  fi
  rm -f "$capture"
  exit "$status"
}
