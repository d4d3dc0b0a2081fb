#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# `somkb prolog` behaves like `swipl -q`: output, error text and exit status.
# The expected values are what swipl 9.0.4 gives for the same command lines.
# Usage: prolog_cli_test.sh SOMKB_EXE
set -u
exe="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

# check NAME EXPECTED_RC EXPECTED_STDOUT STDERR_SUBSTRING -- ARGS...
check() {
  local name="$1" want_rc="$2" want_out="$3" want_err="$4"
  shift 5
  local out err rc
  out="$("$exe" prolog "$@" 2>"$tmp/err" </dev/null)"
  rc=$?
  err="$(cat "$tmp/err")"
  if [[ "$rc" != "$want_rc" ]]; then
    echo "FAIL $name: exit status $rc, expected $want_rc (stderr: $err)"; fails=$((fails + 1))
  fi
  if [[ "$out" != "$want_out" ]]; then
    echo "FAIL $name: stdout '$out', expected '$want_out'"; fails=$((fails + 1))
  fi
  if [[ -n "$want_err" && "$err" != *"$want_err"* ]]; then
    echo "FAIL $name: stderr '$err' lacks '$want_err'"; fails=$((fails + 1))
  fi
  if [[ -z "$want_err" && -n "$err" ]]; then
    echo "FAIL $name: unexpected stderr '$err'"; fails=$((fails + 1))
  fi
}

printf 'p(1).\np(2 .\np(3).\n' > "$tmp/e.pl"
printf 'double(X, Y) :- Y is 2 * X.\n' > "$tmp/d.pl"

check goal_output      0 "hi"  ""  -- -g "write(hi), nl" -t halt
check goal_fails       1 ""    ""  -- -g fail -t halt
check goal_raises      2 ""    "ERROR: -g throw(x): Unknown message: x" -- -g "throw(x)" -t halt
check arith_error      2 ""    "Arithmetic: evaluation error: \`zero_divisor'" -- -g "X is 1/0" -t halt
check halt_code        3 ""    ""  -- -g "halt(3)"
check toplevel_halt    5 ""    ""  -- -g true -t "halt(5)"
check toplevel_fails   1 ""    ""  -- -t fail
check later_goal_stops 1 "a"   ""  -- -g "write(a), nl" -g fail -g "write(b), nl" -t halt
# A syntax error is reported with file:line:column and loading goes on.
check syntax_error     0 $'1\n3' "e.pl:2:" -- -g "forall(p(X), (write(X), nl))" -t halt "$tmp/e.pl"
check consult_c        0 "42"  ""  -- -c "$tmp/d.pl" -g "double(21, Y), write(Y), nl" -t halt
check missing_file     1 ""    "source_sink \`'$tmp/none.pl'' does not exist" -- -g "write(x)" -t halt "$tmp/none.pl"
# Cyclic terms (issue 13): written in SWI's cycle notation, never a crash.
check cyclic_write     0 "@(S_1,[S_1=f(S_1)])" "" -- -g "X = f(X), write(X), nl" -t halt
check cyclic_equal     0 "eq"  ""  -- -g "X = f(X), Y = f(Y), X == Y, write(eq), nl" -t halt
# Goals from standard input when no -t is given; halt ends with its code.
out="$(printf 'X = 1.\nhalt(4).\n' | "$exe" prolog 2>/dev/null)"; rc=$?
if [[ "$rc" != 4 || "$out" != "X = 1." ]]; then
  echo "FAIL stdin_toplevel: exit $rc, stdout '$out'"; fails=$((fails + 1))
fi

if (( fails > 0 )); then echo "$fails check(s) failed"; exit 1; fi
echo "prolog_cli_test: all checks passed"
