#!/bin/sh
# bench_quick_csv: `gait bench --quick --out` writes bench.csv as RFC 4180
# (engine and setting names hold commas, so those fields are quoted): every
# record has the header's six fields, and every engine's work-precision rows
# are there, their force counts included.
# usage: bench_quick_csv.sh BENCH_PEER_RUN TEST_CSV_FIELDS
bench=$1 fields=$2
rm -rf out
"$bench" --quick --no-pendulum --out out > log.txt
rc=$?
[ $rc -eq 77 ] && exit 77 # a build without the peers
[ $rc -eq 0 ] || { echo "bench exited $rc"; tail -20 log.txt; exit 1; }
"$fields" out/bench.csv 150 || exit 1
for want in \
  '^work_precision,"ours BDF (analytic, dense)",rtol 1e-07,force_evals,[1-9]' \
  '^work_precision,Simbody RK3,accuracy 1e-06,error,' \
  '^work_precision,Simbody semi-expl. Euler,dt 2e-04,steps,1000,1$' \
  '^reach_1e-6,"ours BDF (analytic, KLU)",rtol 1e-07,wall,'; do
  grep -q "$want" out/bench.csv || { echo "bench.csv: no row matching $want"; exit 1; }
done
echo "bench.csv: quoted fields and every engine's rows"
