#!/usr/bin/env bash
# The CI gate on envelope volume, coverage and time (scripts/regress.py), and proof that it can
# fail: the same chain with every semi-axis of the fitted envelope inflated by 1% must fail it.
set -uo pipefail
cd "$FG_SOURCE_DIR"
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

out=$(python3 scripts/regress.py check --bin "$FG_BIN" 2>&1); rc=$?
echo "$out"
[ $rc -eq 0 ] && ok "gate passes on the current code" || bad "gate fails on the current code (exit $rc)"

# (on the first two cases: showing that the gate can fail needs no more)
out=$(python3 scripts/regress.py check --bin "$FG_BIN" --inflate 1.01 --repeat 1 --cases 2 2>&1); rc=$?
echo "$out"
[ $rc -eq 1 ] && ok "a 1% looser envelope fails the gate" || bad "a looser envelope did not fail (exit $rc)"
echo "$out" | grep -q "total volume .* over the baseline" && ok "the failure names the volume" || bad "no volume message"

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
