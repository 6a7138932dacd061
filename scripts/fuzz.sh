#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, -fsanitize=fuzzer,address,undefined; CMake -DFG_FUZZ=ON)
# into build-fuzz/ and runs each for SECONDS (default 60) at nice 19, from a seed corpus made of
# testdata (testdata/malformed and the bundled meshes, clouds, envelopes, CSVs). New corpus entries
# stay in build-fuzz/corpus/<target>/; a crash leaves build-fuzz/findings/<target>/crash-*.
# Prints one summary line per target: seconds, executions, exec/s, coverage (libFuzzer cov:),
# findings. Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER=${1:-60}; shift || true
BUILD=${FG_FUZZ_BUILD_DIR:-build-fuzz}
ALL=(ply_cloud_fuzz ply_mesh_fuzz mesh_fuzz mesh_obj_fuzz mesh_off_fuzz mesh_gltf_fuzz mesh_dae_fuzz
     envelope_json_fuzz trajectory_csv_fuzz sweep_csv_fuzz)
TARGETS=("$@"); [ ${#TARGETS[@]} -gt 0 ] || TARGETS=("${ALL[@]}")
[ -f "$BUILD/CMakeCache.txt" ] ||
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFG_FUZZ=ON >/dev/null
nice -n 19 cmake --build "$BUILD" -j"${FG_JOBS:-2}" --target "${TARGETS[@]}" 2>&1 | grep -E 'error|warning: ' || true
for t in "${TARGETS[@]}"; do [ -x "$BUILD/fuzz/$t" ] || { echo "fuzz.sh: $t did not build" >&2; exit 1; }; done

seed() {  # target -> seed files (copied into the corpus folder once)
  local d=$BUILD/corpus/$1; mkdir -p "$d"
  [ -n "$(ls -A "$d")" ] && return 0
  case $1 in
    ply_cloud_fuzz|ply_mesh_fuzz) cp testdata/malformed/ply/* testdata/formats/*.ply "$d"/ 2>/dev/null || true ;;
    mesh_fuzz)  # first byte: the name's extension (libenvelope/fuzz/mesh_fuzz.cpp), 7: none
      local i=0
      for f in testdata/malformed/mesh/* testdata/malformed/ply/*; do
        case $f in *.stl) p='\x00' ;; *.ply) p='\x01' ;; *.obj) p='\x02' ;; *.off) p='\x03' ;; *.gltf) p='\x04' ;;
          *.glb) p='\x05' ;; *.dae) p='\x06' ;; *) p='\x07' ;; esac
        { printf "$p"; head -c 65536 "$f"; } > "$d/seed$((i++))"
      done
      { printf '\x00'; cat testdata/naca2410_blade.stl; } > "$d/blade_stl"
      # Well-formed files of every format the reader takes, written by python (no tool needed).
      python3 - "$d" <<'PY'
import json, struct, sys
d = sys.argv[1]
v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
t = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
obj = "".join("v %g %g %g\n" % p for p in v) + "vt 0 0\nvn 0 0 1\n" + "".join("f %d/1/1 %d//1 %d\n" % (a + 1, b + 1, c + 1) for a, b, c in t)
off = "OFF\n4 4 0\n" + "".join("%g %g %g\n" % p for p in v) + "".join("3 %d %d %d\n" % f for f in t)
pos = b"".join(struct.pack("<3f", *p) for p in v); idx = b"".join(struct.pack("<3I", *f) for f in t)
js = json.dumps({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
                 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                               {"bufferView": 1, "componentType": 5125, "count": 12, "type": "SCALAR"}],
                 "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 48}],
                 "buffers": [{"byteLength": 96}]}).encode()
js += b" " * (-len(js) % 4)
glb = b"glTF" + struct.pack("<III", 2, 28 + len(js) + 96, len(js)) + b"JSON" + js + struct.pack("<I", 96) + b"BIN\0" + pos + idx
dae = ('<?xml version="1.0"?>\n<COLLADA version="1.4.1"><library_geometries><geometry id="g"><mesh><source id="p">'
       '<float_array id="a" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array></source></mesh></geometry></library_geometries></COLLADA>\n')
for name, prefix, data in (("obj", 2, obj.encode()), ("off", 3, off.encode()), ("gltf", 4, js), ("glb", 5, glb), ("dae", 6, dae.encode())):
    open(f"{d}/valid_{name}", "wb").write(bytes([prefix]) + data)
PY
      ;;
    mesh_obj_fuzz|mesh_off_fuzz|mesh_gltf_fuzz|mesh_dae_fuzz)  # one reader each: mesh_fuzz's seeds of its
      # format (without the first byte) and the corpus files with its extension
      local pre exts
      case $1 in mesh_obj_fuzz) pre=02; exts=obj ;; mesh_off_fuzz) pre=03; exts=off ;;
        mesh_gltf_fuzz) pre='0[45]'; exts='gltf glb' ;; mesh_dae_fuzz) pre=06; exts=dae ;; esac
      seed mesh_fuzz
      local f i=0
      for f in "$BUILD/corpus/mesh_fuzz"/*; do
        [[ $(head -c 1 "$f" | od -An -tx1 | tr -d ' ') =~ ^$pre$ ]] && tail -c +2 "$f" > "$d/m$((i++))"
      done
      for e in $exts; do for f in testdata/malformed/mesh/*."$e"; do [ -f "$f" ] && cp "$f" "$d/"; done; done
      ;;
    envelope_json_fuzz) cp testdata/malformed/envelope/* testdata/formats/*.json testdata/filter/*.json "$d"/ 2>/dev/null || true ;;
    trajectory_csv_fuzz) cp testdata/malformed/csv/* testdata/formats/*.csv testdata/filter/*.csv "$d"/ 2>/dev/null || true ;;
    sweep_csv_fuzz) cp testdata/malformed/sweep/* "$d"/ 2>/dev/null || true
      printf 'mesh,method,k,total_volume\nblade,fg,1,1e-5\nblade,fg,2,8e-6\nblade,obb,1,2e-5\n' > "$d/table.csv" ;;
  esac
}

mkdir -p "$BUILD/findings" "$BUILD/logs"
for t in "${TARGETS[@]}"; do
  seed "$t"
  mkdir -p "$BUILD/findings/$t"
  log=$BUILD/logs/$t.log
  # Inputs up to 64 KiB (envelopes 16 KiB: each is parsed, written and read back); the readers'
  # size limits are tested by tools/tests/limits.sh, not here.
  max_len=65536; [ "$t" = envelope_json_fuzz ] && max_len=16384
  # -timeout (FG_FUZZ_TIMEOUT, default 30 s): a hang is a finding. 10 s fired falsely on a starved
  # nice-19 process at load 18, and 30 s did at load 5-6 (units that replay in 5-12 ms): on a
  # shared machine use 300. Replay a finding with `build-fuzz/fuzz/<target> <file>`.
  start=$(date +%s)
  ( cd "$BUILD/findings/$t" && exec nice -n 19 "../../fuzz/$t" -max_total_time="$SECONDS_PER" -timeout="${FG_FUZZ_TIMEOUT:-30}" \
      -rss_limit_mb=2048 -max_len=$max_len -print_final_stats=1 "../../corpus/$t" ) > "$log" 2>&1 || true
  took=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  eps=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  finds=$(ls "$BUILD/findings/$t" | grep -c -E '^(crash|timeout|oom|leak)-' || true)
  echo "$t: $took s (of $SECONDS_PER), $execs runs, $eps exec/s, cov $cov, findings $finds"
done
