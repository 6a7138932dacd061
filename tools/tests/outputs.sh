#!/usr/bin/env bash
# Every tool's outputs (formats/io.hpp OutputSet), run as binaries: device nodes made here with
# mknod (never the real /dev ones) are written through and stay devices, a full device is a
# write error (exit 2), FIFOs are written through, symbolic links are followed (the link stays),
# a replaced file keeps its mode and a new one gets the umask's, an output that is an input
# (also through stdin) or another output is refused with nothing written, and a run whose
# second output fails leaves its first one unwritten.
. "$(dirname "$0")/lib.bash" outputs
B=$FG_BIN
ENV_PLATE=$FG_SOURCE_DIR/testdata/filter/plate.json
REF=$FG_SOURCE_DIR/testdata/filter/ref_through.csv
MESH=$(blade rotor37_blade.stl)

# Inputs for the chain, made once.
"$B/fg-sample" -q "$MESH" --mesh-vertices --max-edge 0.01 -o "$T/cloud.ply" &&
  "$B/fg-cluster" -q -k 2 --alpha 0 "$T/cloud.ply" -o "$T/lab.ply" &&
  "$B/fg-fit" -q "$T/lab.ply" -o "$T/env.json" || { bad "set-up chain"; exit 1; }

# run_tool TOOL TARGET: the tool writing its main output to TARGET.
run_tool() {
  case $1 in
    fg-sample) "$B/fg-sample" -q "$MESH" --points 300 --seed 1 -o "$2" ;;
    fg-cluster) "$B/fg-cluster" -q -k 2 --alpha 0 "$T/cloud.ply" -o "$2" ;;
    fg-fit) "$B/fg-fit" -q "$T/lab.ply" -o "$2" ;;
    fg-verify) "$B/fg-verify" -q --mesh "$MESH" --envelope "$T/env.json" --volume-resolution 16 -r "$2" ;;
    fg-filter) "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$2" ;;
    fg-plot) "$B/fg-plot" -q envelope --cloud "$T/lab.ply" --envelope "$T/env.json" --width 600 --height 450 -o "$2" ;;
    fg-scene) "$B/fg-scene" -q --chord-points 8 --span-stations 4 --format stlb -o "$2" ;;
  esac
}
TOOLS="fg-sample fg-cluster fg-fit fg-verify fg-filter fg-plot fg-scene"

have_mknod=1
mknod "$T/probe" c 1 3 2>/dev/null || have_mknod=0
rm -f "$T/probe"
[ $have_mknod = 1 ] || echo "skip device cases: mknod not permitted"

for tool in $TOOLS; do
  D="$T/$tool"; mkdir -p "$D"
  ext=out; [ $tool = fg-scene ] && ext=stl
  # Regular file, new: mode from the umask; no temporary left.
  (umask 027; run_tool $tool "$D/new.$ext") && [ "$(stat -c %a "$D/new.$ext")" = 640 ] &&
    ok "$tool: new file gets the umask's mode" || bad "$tool: new file mode $(stat -c %a "$D/new.$ext" 2>&1)"
  # Replaced file keeps its mode.
  echo old > "$D/keep.$ext"; chmod 600 "$D/keep.$ext"
  run_tool $tool "$D/keep.$ext" && [ "$(stat -c %a "$D/keep.$ext")" = 600 ] && ! grep -qx old "$D/keep.$ext" &&
    ok "$tool: replaced file keeps mode 600" || bad "$tool: replaced mode $(stat -c %a "$D/keep.$ext")"
  # Symbolic link followed, link kept.
  echo old > "$D/real.$ext"; ln -s "real.$ext" "$D/link.$ext"
  run_tool $tool "$D/link.$ext" && [ -L "$D/link.$ext" ] && ! grep -qx old "$D/real.$ext" &&
    ok "$tool: symlink followed, link kept" || bad "$tool: symlink"
  # FIFO written through.
  mkfifo "$D/fifo"
  (timeout 120 cat "$D/fifo" > "$D/from_fifo") &
  reader=$!
  run_tool $tool "$D/fifo"; rc=$?
  wait $reader
  # (fg-verify's report holds its run time: compared by size class only)
  [ $rc = 0 ] && [ -p "$D/fifo" ] && { [ $tool = fg-verify ] && [ -s "$D/from_fifo" ] || cmp -s "$D/from_fifo" "$D/new.$ext"; } &&
    ok "$tool: FIFO written through" || bad "$tool: FIFO (exit $rc)"
  if [ $have_mknod = 1 ]; then
    mknod "$D/null" c 1 3; mknod "$D/full" c 1 7
    run_tool $tool "$D/null" 2> "$D/err" && [ -c "$D/null" ] &&
      ok "$tool: null device written, still a device" || bad "$tool: null device: $(cat "$D/err")"
    run_tool $tool "$D/full" 2> "$D/err"; rc=$?
    [ $rc = 2 ] && [ -c "$D/full" ] && grep -q "^fg-[a-z]*: error: .*full: write failed: No space left on device" "$D/err" &&
      [ "$(wc -l < "$D/err")" = 1 ] && ok "$tool: full device: exit 2, one line, still a device" ||
      bad "$tool: full device: exit $rc, $(cat "$D/err")"
  fi
  left=$(ls -A "$D" | grep -c '\.tmp' || true)
  [ "$left" = 0 ] && ok "$tool: no temporary left" || bad "$tool: temporaries left: $(ls -A "$D")"
done

# Outputs that are inputs, or two outputs on one file: exit 2, nothing touched.
expect_refused() {  # name, file that must stay, command...
  local name=$1 keep=$2; shift 2
  local before; before=$(md5sum < "$keep")
  "$@" 2> "$T/err"; local rc=$?
  [ $rc = 2 ] && grep -q "^fg-[a-z]*: error: .*refusing" "$T/err" && [ "$(wc -l < "$T/err")" = 1 ] &&
    [ "$before" = "$(md5sum < "$keep")" ] && ok "$name" || bad "$name: exit $rc, $(cat "$T/err")"
}
cp "$T/cloud.ply" "$T/in.ply"
expect_refused "fg-cluster: stdin is the target" "$T/in.ply" "$B/fg-cluster" -q -k 2 - -o "$T/in.ply" < "$T/in.ply"
expect_refused "fg-cluster: input is the target" "$T/in.ply" "$B/fg-cluster" -q -k 2 "$T/in.ply" -o "$T/in.ply"
cp "$MESH" "$T/blade.stl"
expect_refused "fg-verify: --export-envelope over --mesh" "$T/blade.stl" \
  "$B/fg-verify" -q --mesh "$T/blade.stl" --envelope "$T/env.json" --volume-resolution 16 --export-envelope "$T/blade.stl" -r "$T/r.json"
[ ! -e "$T/r.json" ] && ok "fg-verify: report not written either" || bad "fg-verify: report written"
echo keep > "$T/two.csv"
expect_refused "fg-filter: -o and --report on one file" "$T/two.csv" \
  "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$T/two.csv" --report "$T/two.csv"
expect_refused "fg-filter: --timing on the output" "$T/two.csv" \
  "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$T/two.csv" --timing "$T/./two.csv"
ln -s two.csv "$T/alias.csv"
expect_refused "fg-filter: report through a symlink to the output" "$T/two.csv" \
  "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$T/two.csv" --report "$T/alias.csv"

# A failing second output leaves the first unwritten.
all_or_nothing() {  # name, first output, command...
  local name=$1 first=$2; shift 2
  rm -f "$first"
  "$@" 2> "$T/err"; local rc=$?
  [ $rc = 2 ] && [ ! -e "$first" ] && [ "$(wc -l < "$T/err")" = 1 ] && ok "$name" || bad "$name: exit $rc, $(ls "$first" 2>&1), $(cat "$T/err")"
}
all_or_nothing "fg-filter: bad --report path" "$T/o.csv" \
  "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$T/o.csv" --report "$T/missing/r.json"
all_or_nothing "fg-fit: bad --timing path" "$T/o.json" "$B/fg-fit" -q "$T/lab.ply" -o "$T/o.json" --timing "$T/missing/t.json"
all_or_nothing "fg-verify: bad --timing path" "$T/o.json" \
  "$B/fg-verify" -q --mesh "$MESH" --envelope "$T/env.json" --volume-resolution 16 -r "$T/o.json" --timing "$T/missing/t.json"
all_or_nothing "fg-filter: report onto a directory" "$T/o.csv" \
  "$B/fg-filter" -q --robot point --envelope "$ENV_PLATE" "$REF" -o "$T/o.csv" --report "$T"
exit $fail
