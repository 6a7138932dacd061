#!/usr/bin/env bash
# The CI gate on envelope volume, coverage and time (scripts/regress.py), and proof that it can
# fail: the same chain with every semi-axis of the fitted envelope inflated by 1% must fail it,
# and so must a chain whose measured CPU time is 4x.
set -uo pipefail
cd "$FG_SOURCE_DIR"
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

# Under the sanitizers (scripts/sanitize.sh sets FG_SANITIZED) times mean nothing: the gate
# checks volumes and coverage only there, one run per case.
T=()
[ "${FG_SANITIZED:-0}" = 1 ] && T=(--no-time --repeat 1) && echo "sanitizer build: no time ratios"
out=$(python3 scripts/regress.py check --bin "$FG_BIN" "${T[@]}" 2>&1); rc=$?
echo "$out"
[ $rc -eq 0 ] && ok "gate passes on the current code" || bad "gate fails on the current code (exit $rc)"

# (on the first two cases: showing that the gate can fail needs no more)
out=$(python3 scripts/regress.py check --bin "$FG_BIN" "${T[@]}" --inflate 1.01 --repeat 1 --cases 2 2>&1); rc=$?
echo "$out"
[ $rc -eq 1 ] && ok "a 1% looser envelope fails the gate" || bad "a looser envelope did not fail (exit $rc)"
echo "$out" | grep -q "total volume .* over the baseline" && ok "the failure names the volume" || bad "no volume message"

# A chain 4x slower (its measured CPU times scaled by 4) must fail on time, naming the reference.
if [ "${FG_SANITIZED:-0}" != 1 ]; then
  out=$(python3 scripts/regress.py check --bin "$FG_BIN" --burden 4 --repeat 1 --cases 2 2>&1); rc=$?
  echo "$out"
  [ $rc -eq 1 ] && ok "a 4x slower chain fails the gate" || bad "a slower chain did not fail (exit $rc)"
  echo "$out" | grep -q "time ratio to the reference (mvse-chain) .* over 2x the baseline" && ok "the failure names the time and its reference" || bad "no time message"
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
