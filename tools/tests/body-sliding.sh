#!/usr/bin/env bash
# The whole-body rows under a closest point that slides along the endoscope's shaft
# (testdata/filter/sliding_*: hocbf sweeps the shaft past a plate's edge at about 0.25 m/s).
# Default (--body-sliding on): the QP is feasible at every step and the verdict finds no body in
# its grown set, and the independent checker (scripts/check_trajectory.py, its own forward
# kinematics from the q columns) agrees. --body-sliding off holds the closest point as a point
# fixed to its link: on this scene the shaft then sinks into its grown set with the QP feasible at
# every step, the inconsistency the default removes (so the scene does exercise the sliding).
. "$(dirname "$0")/lib.bash" body-sliding
PY=/usr/bin/python3  # numpy (python3-numpy, scripts/deps.sh)
if ! "$PY" -c "import numpy" 2> /dev/null; then bad "$PY has no numpy (scripts/deps.sh installs python3-numpy)"; exit 1; fi
ENV=$FG_SOURCE_DIR/testdata/filter/sliding_env.json
REF=$FG_SOURCE_DIR/testdata/filter/sliding_ref.csv
run() {  # name [fg-filter options]: its exit status in $T/NAME.rc
  local n=$1; shift
  "$FG_BIN/fg-filter" --envelope "$ENV" --method hocbf "$REF" -o "$T/$n.csv" --report "$T/$n.json" -q "$@" \
    2> "$T/$n.err"
  echo $? > "$T/$n.rc"
}
run on
run off --body-sliding off
summary() {  # name: feasible-everywhere, collision_free, tool's inside samples
  "$PY" -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['qp']['infeasible_steps'], r['collision_free'], r['bodies']['tool']['inside_samples'])" "$T/$1.json"
}
read -r inf_on free_on in_on < <(summary on)
read -r inf_off free_off in_off < <(summary off)
[ "$(cat "$T/on.rc")" = 1 ] && grep -q 'task not done' "$T/on.err" && ! grep -q unsafe "$T/on.err" &&
  ok "on: exit 1 for the unfinished task only" || bad "on: exit $(cat "$T/on.rc"): $(cat "$T/on.err")"
[ "$inf_on $free_on $in_on" = "0 True 0" ] && ok "on: feasible at every step, collision free, tool never in its grown set" ||
  bad "on: infeasible steps, collision_free, tool inside samples = $inf_on $free_on $in_on"
[ "$inf_off" = 0 ] && [ "$free_off" = False ] && [ "$in_off" -gt 0 ] &&
  ok "off: feasible at every step and still the tool in its grown set ($in_off samples): the scene slides" ||
  bad "off: infeasible steps, collision_free, tool inside samples = $inf_off $free_off $in_off"
"$PY" "$FG_SOURCE_DIR/scripts/check_trajectory.py" "$T/on.csv" --envelope "$ENV" -o "$T/on.check.json" 2> "$T/ck.err" &&
  ok "on: the independent check passes" || bad "on: check_trajectory.py: $(tail -3 "$T/ck.err")"
"$PY" -c "
import json, sys
c = json.load(open(sys.argv[1]))['checks']['shaft']
sys.exit(0 if c['clearance_m'] >= 1e-3 else 1)" "$T/on.check.json" &&
  ok "on: the shaft's surface >= 1 mm outside the envelope (checker)" || bad "on: shaft clearance below 1 mm"
exit $fail
