#!/usr/bin/env bash
# scripts/check-docs passes on the repository as committed, and fails, naming the place,
# on a planted stale figure: a number changed in a generated block, in docs/results.md,
# a results file that went missing, an option the tools do not have, a broken link.
# Usage: check_docs_test.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -u
source_dir=$1 build=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fresh() {
  rm -rf "$work/repo" && mkdir -p "$work/repo"
  cp -r "$source_dir/README.md" "$source_dir/docs" "$source_dir/results" "$source_dir/scripts" "$source_dir/CHANGELOG.md" "$work/repo/"
}
check() { /usr/bin/python3 "$work/repo/scripts/check-docs" --root "$work/repo" --build "$build" > "$work/out.txt" 2>&1; }
fresh
check || { echo "FAIL: check-docs fails on the committed docs:"; cat "$work/out.txt"; exit 1; }
echo "ok: clean: $(tail -1 "$work/out.txt")"
# expect_failure WHAT TEXT: check-docs must exit 1 and print TEXT.
expect_failure() {
  if check; then echo "FAIL: check-docs passed with $1"; exit 1; fi
  grep -q -- "$2" "$work/out.txt" || { echo "FAIL: $1: no '$2' in:"; cat "$work/out.txt"; exit 1; }
  echo "ok: $1: $(grep -m1 -- "$2" "$work/out.txt")"
  fresh
}
sed -i '/<!-- generated: headline -->/,/<!-- end generated -->/ s/reaches a speedup of [0-9.]*/reaches a speedup of 33.4/' "$work/repo/README.md"
expect_failure "a stale headline speedup" "README.md:[0-9]*: block 'headline' differs"
sed -i '0,/| 2004 | 64 |/ s/| 2004 | 64 | \([0-9.]*\)/| 2004 | 64 | 99.9/' "$work/repo/docs/results.md"
expect_failure "a hand-edited docs/results.md" "docs/results.md: .*differs"
rm "$work/repo/results/icet_baseline.json"
expect_failure "a missing results file" "block .icet-comparison.: cannot read .*icet_baseline.json"
echo 'Run `sortboth-viewer --no-such-option`.' >> "$work/repo/docs/netlab.md"
expect_failure "an option no tool has" "--no-such-option is not in the --help of sortboth-viewer"
echo 'See [the design](architecture.md#no-such-heading).' >> "$work/repo/docs/netlab.md"
expect_failure "a broken anchor" "no heading #no-such-heading"
