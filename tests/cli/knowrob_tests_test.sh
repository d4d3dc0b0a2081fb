#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# knowrob_tests_test.sh SOMKB SOURCE_DIR: KnowRob hydro's own plunit suites
# run on somkb through tools/knowrob-tests, on ../shared/knowrob-prolog.
# Exit 77 (skipped) when the corpus is absent. Asserts the figure reached
# (all 68 run; see README) so that a regression shows.
set -u
SOMKB=$1
SRC=$2
CORPUS="$SRC/../shared/knowrob-prolog"
if [ ! -d "$CORPUS" ]; then
  echo "skipped: $CORPUS is absent (KnowRob hydro's Prolog corpus)"
  exit 77
fi
out=$(SOMKB="$SOMKB" "$SRC/tools/knowrob-tests" "$CORPUS" 2>&1)
echo "$out" | grep -v '^PASS'
last=$(echo "$out" | tail -1)
passed=$(echo "$last" | sed -n 's/^\([0-9]*\) passed, \([0-9]*\) failed$/\1/p')
failed=$(echo "$last" | sed -n 's/^\([0-9]*\) passed, \([0-9]*\) failed$/\2/p')
[ -n "$passed" ] || { echo "FAIL: last line is not 'N passed, M failed': $last"; exit 1; }
[ "$passed" -ge 68 ] || { echo "FAIL: $passed passed (expected 68)"; exit 1; }
[ $((passed + failed)) -eq 68 ] || { echo "FAIL: $((passed + failed)) tests run (expected 68)"; exit 1; }
# The suites' own comp_spatial relations, through KnowRob's rdfs_computable.
echo "$out" | grep -q '^PASS comp_spatial:on_physical1$' || { echo "FAIL: on_physical1 did not pass"; exit 1; }
# An explicitly typed xsd:string label read back as literal(type(xsd:string, L)).
echo "$out" | grep -q '^PASS semantic_map_utils:map_object_label$' || { echo "FAIL: map_object_label did not pass"; exit 1; }
echo "ok: $last"
