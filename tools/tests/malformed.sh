#!/usr/bin/env bash
# The malformed-input corpus (testdata/malformed/MANIFEST): every case against every tool
# that reads its format, as a path and (for the main input) on stdin: the expected exit code, one
# stderr line `error: ...` containing the expected text, nothing on stdout, no output file, within
# 10 s (a hang is a failure).
. "$(dirname "$0")/lib.bash" malformed
B=$FG_BIN
M=$FG_SOURCE_DIR/testdata/malformed
small_inputs

run() {  # label, code, substring, stdin file or "", command...
  local label=$1 code=$2 want=$3 in=$4; shift 4
  [ -n "$in" ] && [ "$want" = "empty file" ] && want="<stdin>: empty input"  # stdin's own wording
  rm -f "$T/out"
  if [ -n "$in" ]; then timeout 10 "$@" < "$in" > "$T/stdout" 2> "$T/err"; else timeout 10 "$@" < /dev/null > "$T/stdout" 2> "$T/err"; fi
  local rc=$?
  if [ $rc = "$code" ] && [ "$(wc -l < "$T/err")" = 1 ] && grep -qF -- "$want" "$T/err" && grep -q '^fg-[a-z]*: error: ' "$T/err" &&
     [ ! -e "$T/out" ] && [ ! -s "$T/stdout" ]; then ok "$label"
  else bad "$label: exit $rc (want $code), stderr: $(head -c 300 "$T/err")"; fi
}

cases=0
while IFS=$'\t' read -r fmt file code want; do
  case $fmt in ''|'#'*) continue ;; esac
  f=$M/$file; cases=$((cases + 1))
  case $fmt in
    ply)
      run "fg-cluster $file" "$code" "$want" "" "$B/fg-cluster" -k 2 "$f" -o "$T/out"
      run "fg-cluster - < $file" "$code" "$want" "$f" "$B/fg-cluster" -k 2 - -o "$T/out"
      run "fg-fit $file" "$code" "$want" "" "$B/fg-fit" "$f" -o "$T/out"
      run "fg-fit - < $file" "$code" "$want" "$f" "$B/fg-fit" - -o "$T/out"
      run "fg-plot envelope --cloud $file" "$code" "$want" "" "$B/fg-plot" envelope --cloud "$f" -o "$T/out" ;;
    meta)
      run "fg-cluster $file" "$code" "$want" "" "$B/fg-cluster" -k 2 "$f" -o "$T/out"
      run "fg-fit $file" "$code" "$want" "" "$B/fg-fit" "$f" -o "$T/out"
      run "fg-fit - < $file" "$code" "$want" "$f" "$B/fg-fit" - -o "$T/out" ;;
    mesh)
      run "fg-sample $file" "$code" "$want" "" "$B/fg-sample" "$f" --mesh-vertices -o "$T/out"
      run "fg-verify --mesh $file" "$code" "$want" "" "$B/fg-verify" --mesh "$f" --envelope "$T/env.json" -r "$T/out"
      run "fg-plot envelope --mesh $file" "$code" "$want" "" "$B/fg-plot" envelope --cloud "$T/lab.ply" --mesh "$f" -o "$T/out" ;;
    envelope)
      run "fg-verify --envelope $file" "$code" "$want" "" "$B/fg-verify" --mesh "$MESH" --envelope "$f" -r "$T/out"
      run "fg-filter --envelope $file" "$code" "$want" "" "$B/fg-filter" --robot point --envelope "$f" "$REF" -o "$T/out"
      run "fg-plot envelope --envelope $file" "$code" "$want" "" "$B/fg-plot" envelope --cloud "$T/lab.ply" --envelope "$f" -o "$T/out"
      run "fg-plot trajectories --envelope $file" "$code" "$want" "" "$B/fg-plot" trajectories --ref "$REF" --safe "$T/safe.csv" --envelope "$f" -o "$T/out" ;;
    csv)
      run "fg-filter $file" "$code" "$want" "" "$B/fg-filter" --robot point --envelope "$PLATE" "$f" -o "$T/out"
      run "fg-filter - < $file" "$code" "$want" "$f" "$B/fg-filter" --robot point --envelope "$PLATE" - -o "$T/out"
      run "fg-plot trajectories --ref $file" "$code" "$want" "" "$B/fg-plot" trajectories --ref "$f" --safe "$T/safe.csv" -o "$T/out" ;;
    sweep)
      run "fg-plot sweep --table $file" "$code" "$want" "" "$B/fg-plot" sweep --table "$f" -o "$T/out" ;;
    *) bad "MANIFEST: unknown format '$fmt'" ;;
  esac
done < "$M/MANIFEST"
[ $cases -ge 50 ] || bad "MANIFEST: only $cases cases"
exit $fail
