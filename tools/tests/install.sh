#!/usr/bin/env bash
# `cmake --install` into an empty prefix (install only, no rebuild), then every installed tool
# run from another directory with nothing of the build on PATH: --version, and a short chain
# (scene, mesh cloud, cluster, fit, verify, the Franka filter) that needs no file of the tree.
. "$(dirname "$0")/lib.bash" install
: "${FG_BUILD_DIR:?}"
P="$T/prefix"
if cmake --install "$FG_BUILD_DIR" --prefix "$P" > "$T/install.log" 2>&1; then ok "cmake --install"
else bad "cmake --install: $(tail -3 "$T/install.log")"; exit 1; fi

tools="fg-sample fg-cluster fg-fit fg-verify fg-filter fg-plot fg-scene"
for t in $tools; do
  [ -x "$P/bin/$t" ] || { bad "$t not installed"; continue; }
  v=$(cd "$T" && env -i PATH=/usr/bin:/bin "$P/bin/$t" --version 2>&1)
  if [[ "$v" =~ ^$t\ \(fghocbf\)\ [0-9]+\.[0-9]+\.[0-9]+$ ]]; then ok "$t --version: $v"
  else bad "$t --version: '$v'"; fi
done
extra=$(cd "$P" && find . -type f | sed 's|^\./||' | grep -v '^bin/fg-' || true)
[ -z "$extra" ] && ok "only the seven tools installed" || bad "also installed: $extra"

# The chain from the prefix, in a directory of its own.
W="$T/work"; mkdir -p "$W"; cd "$W"
printf 't,x,y,z\n0,0.4,0.1,0.35\n1,0.45,0.1,0.35\n' > ref.csv
run() { env -i PATH=/usr/bin:/bin "$P/bin/$1" "${@:2}"; }
if run fg-scene --chord 0.05 --span 0.05 -o blade.stl &&
   run fg-sample -q blade.stl --max-edge 0.01 | run fg-cluster -q -k 2 --alpha 0 | run fg-fit -q -o env.json &&
   run fg-verify -q --mesh blade.stl --envelope env.json --require-coverage 1 -r verify.json &&
   run fg-filter -q --envelope env.json ref.csv -o safe.csv --allow-unfinished; then
  ok "chain from the installed prefix"
else bad "chain from the installed prefix"; fi
exit $fail
