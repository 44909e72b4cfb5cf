#!/bin/sh
# cli_signals: a file size limit (ulimit -f) is a write error the command
# reports (exit 1, the file named: simulate, generate, fit, muscles), not a
# kill; SIGTERM (as Ctrl-C) ends a run by the signal with a note; neither
# leaves a temporary file (*.tmp.*) behind, and `gait generate` never leaves a
# new header beside an old source.  gait fit from a directory without ./data
# takes the source tree's.
# usage: cli_signals.sh GAIT SOURCE_DIR WORK_DIR
gait=$1 src=$2 work=$3
model=$src/models/normal.yaml
rm -rf "$work" && mkdir -p "$work" || exit 1
cd "$work" || exit 1
fail=0
no_tmp() { # DIR WHAT
  left=$(find "$1" -name '*.tmp.*' 2>/dev/null)
  [ -z "$left" ] || { echo "$2: temporaries left: $left"; fail=1; }
}
# 1. simulate under a 50 KB limit (samples.csv is about 1 MB)
(ulimit -f 50; "$gait" simulate --model "$model" --time 2 --out sim --quiet > sim.out 2> sim.err)
rc=$?
[ $rc -eq 1 ] || { echo "simulate, ulimit -f 50: exit $rc, 1 expected"; fail=1; }
grep -q 'sim/samples.csv: File too large' sim.err ||
  { echo "simulate, ulimit -f 50: no message naming the file"; cat sim.err; fail=1; }
no_tmp sim "simulate, ulimit -f 50"
# 2. generate under a 20 KB limit (the source is larger): the old pair stays whole
mkdir gen && printf 'old header\n' > gen/normal.h && printf 'old source\n' > gen/normal.c
(ulimit -f 20; "$gait" generate "$model" -o gen > gen.out 2> gen.err)
rc=$?
[ $rc -ne 0 ] || { echo "generate, ulimit -f 20: exit 0"; fail=1; }
grep -q 'File too large' gen.err || { echo "generate: no 'File too large'"; cat gen.err; fail=1; }
grep -q '^old header$' gen/normal.h && grep -q '^old source$' gen/normal.c ||
  { echo "generate, ulimit -f 20: the old pair was replaced in part"; fail=1; }
no_tmp gen "generate, ulimit -f 20"
# 2b. fit and muscles under a limit: exit 1 (a write failure, not bad usage), the file named
(ulimit -f 1; "$gait" fit --data "$src/data/winter2009_appendixA_joint_angles_grf.csv" \
  --harmonics 8 --out fit.csv > fit.out 2> fit.err)
rc=$?
[ $rc -eq 1 ] || { echo "fit, ulimit -f 1: exit $rc, 1 expected"; cat fit.err; fail=1; }
grep -q 'fit.csv: write failed: File too large' fit.err || { echo "fit: no message"; fail=1; }
no_tmp . "fit, ulimit -f 1"
"$gait" simulate --model "$model" --time 2 --no-muscles --quiet --out tq > /dev/null 2>&1
(ulimit -f 20; "$gait" muscles --torques tq/samples.csv --model "$model" --out m.csv \
  > mus.out 2> mus.err)
rc=$?
[ $rc -eq 1 ] || { echo "muscles, ulimit -f 20: exit $rc, 1 expected"; cat mus.err; fail=1; }
grep -q 'gait muscles: m.csv: cannot write: File too large' mus.err ||
  { echo "muscles: no message"; cat mus.err; fail=1; }
no_tmp . "muscles, ulimit -f 20"
# 2c. fit from a directory without ./data and without GAIT_DATA_DIR: the
#     source tree's data, said on stderr
mkdir fresh && (cd fresh && env -u GAIT_DATA_DIR "$gait" fit --out f.csv > out.txt 2> err.txt)
rc=$?
[ $rc -eq 0 ] && [ -s fresh/f.csv ] &&
  grep -q 'no ./data here: the built-in data in /' fresh/err.txt ||
  { echo "fit from a fresh directory: exit $rc"; cat fresh/err.txt; fail=1; }
# 3. SIGTERM 1.5 s into a 1000 s simulation (about 4 s in all here; SIGINT is
#    what Ctrl-C sends, but a shell starts a background job with it ignored)
"$gait" simulate --model "$model" --time 1000 --out int --quiet > int.out 2> int.err &
pid=$!
sleep 1.5
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 143 ] || { echo "simulate, SIGTERM: exit $rc, 143 expected"; fail=1; }
grep -q 'gait simulate: interrupted: no output file was left half-written' int.err ||
  { echo "simulate, SIGTERM: no note"; cat int.err; fail=1; }
no_tmp int "simulate, SIGTERM"
[ $fail -eq 0 ] && echo "cli_signals: all checks passed"
exit $fail
