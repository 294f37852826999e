#!/bin/sh
# slithers-paper --lookahead: a bad value exits 2 (a usage error) naming the flag, as does --dt 0; N > 1 with an NLopt
# algorithm exits 2 saying why; a run states its lookahead in the header and, above 1, the
# horizon range per case (it shrinks over each path's last steps).
#   paper_lookahead.sh PATH/TO/slithers-paper
set -u
paper=$1
fail() {
  echo "FAIL: $*"
  exit 1
}
for bad in 0 101 -1 abc; do
  out=$("$paper" --lookahead "$bad" 2>&1)
  rc=$?
  [ "$rc" -eq 2 ] || fail "--lookahead $bad: exit $rc, want 2: $out"
  echo "$out" | grep -q -- "--lookahead" || fail "--lookahead $bad: the message does not name the flag: $out"
done
out=$("$paper" --dt 0 2>&1)
rc=$?
[ "$rc" -eq 2 ] || fail "--dt 0: exit $rc, want 2: $out"
echo "$out" | grep -q -- "--dt" || fail "--dt 0: the message does not name the flag: $out"
"$paper" --help > /dev/null 2>&1 || fail "--help exited $?"
out=$("$paper" --lookahead 3 --algorithm slsqp 2>&1)
rc=$?
[ "$rc" -eq 2 ] || fail "--lookahead 3 --algorithm slsqp: exit $rc, want 2: $out"
echo "$out" | grep -q -- "--lookahead: lookahead 3 needs --algorithm newton, got slsqp" || fail "message: $out"
out=$("$paper" --dt 0.2 2>&1) || fail "--dt 0.2 exited $?: $out"
echo "$out" | grep -q "lookahead 1 (greedy))" || fail "the header does not state lookahead 1: $out"
if echo "$out" | grep -q "Horizon per step"; then fail "a greedy run prints a horizon line: $out"; fi
out=$("$paper" --dt 0.2 --lookahead 3 2>&1) || fail "--lookahead 3 exited $?: $out"
echo "$out" | grep -q "lookahead 3)" || fail "the header does not state lookahead 3: $out"
line=$(echo "$out" | grep "Horizon per step (steps, min - max)") || fail "no horizon line: $out"
[ "$(echo "$line" | grep -o "1 - 3" | wc -l)" -eq 6 ] || fail "horizon 1 - 3 not in all six cases: $line"
echo "ok"
