#!/usr/bin/env bash
# compare.sh DIR_A DIR_B: are two pipeline output trees (e.g. two clean `make -f Makefile.examples`
# runs) byte-identical outside the timing files? Files whose names start with `timing` are left
# out (wall-clock figures); every other file must exist in both trees with the same bytes.
# Prints each difference ("only in A: ...", "differs: ...") and a summary line; exit 1 on any.
set -euo pipefail
a=${1:?first folder}; b=${2:?second folder}
list() { (cd "$1" && find . -type f ! -name 'timing*' | LC_ALL=C sort); }
la=$(mktemp); lb=$(mktemp); trap 'rm -f "$la" "$lb"' EXIT
list "$a" > "$la"; list "$b" > "$lb"
bad=0
while read -r f; do echo "only in $a: ${f#./}"; bad=$((bad + 1)); done < <(LC_ALL=C comm -23 "$la" "$lb")
while read -r f; do echo "only in $b: ${f#./}"; bad=$((bad + 1)); done < <(LC_ALL=C comm -13 "$la" "$lb")
n=0
while read -r f; do
  n=$((n + 1))
  cmp -s "$a/$f" "$b/$f" || { echo "differs: ${f#./}"; bad=$((bad + 1)); }
done < <(LC_ALL=C comm -12 "$la" "$lb")
echo "compared $n files (timing* excluded): $bad difference(s)"
[ "$bad" -eq 0 ]
