#!/usr/bin/env bash
# Every long option a tool lists in --help-all (each fg-plot subcommand's in its --help) is named
# on the tool's page, docs/tools/<tool>.md.
. "$(dirname "$0")/lib.bash" docs-options
long_options() { grep -oE '^ +(-[a-zA-Z],)?--[a-z0-9-]+(,--[a-z0-9-]+)*' | grep -oE -- '--[a-z0-9-]+' | sort -u; }
page_check() {  # tool, page, options on stdin (not a pipe: bad must set this shell's fail)
  local missing="" o
  while read -r o; do grep -qF -- "\`$o" "$2" || grep -qF -- " $o" "$2" || missing+="$o "; done
  [ -z "$missing" ] && ok "$1: every option on its page" || bad "$1: not on $2: $missing"
}
for t in fg-sample fg-cluster fg-fit fg-verify fg-filter fg-scene; do
  page_check "$t" "$FG_SOURCE_DIR/docs/tools/$t.md" < <("$FG_BIN/$t" --help-all | long_options)
done
for s in envelope trajectories sweep endoscope arm; do
  page_check "fg-plot $s" "$FG_SOURCE_DIR/docs/tools/fg-plot.md" < <("$FG_BIN/fg-plot" $s --help | long_options)
done
# fg-filter's --help stays short: at most 30 options (the positional included).
n=$("$FG_BIN/fg-filter" --help | grep -cE '^ +(-|[a-z])')
[ "$n" -le 30 ] && ok "fg-filter --help: $n options" || bad "fg-filter --help: $n options (more than 30)"
exit $fail
