#!/usr/bin/env bash
# packwave study over MPI ranks (mpirun -n 3 --oversubscribe) gives the table
# of the one-process study, apart from timings, and says that it ran over
# ranks; a study whose worker rank is killed stops (mpirun stops the other
# ranks, the children die with their ranks) and, run again with another
# number of ranks, finishes the remaining samples only, with the same table.
# Skipped (77) without mpirun or in a build without MPI. The tables only
# (--no-report): the report is the one-process study's (tests/cli/study.sh).
set -u
PW=$(realpath "$1")
HERE=$(dirname "$0")
command -v mpirun > /dev/null || { echo "no mpirun: skipped"; exit 77; }
MPIRUN="mpirun --allow-run-as-root --oversubscribe"
TMP=$(mktemp -d)
trap 'pkill -KILL -f "$TMP" 2> /dev/null; rm -rf "$TMP"' EXIT
cat > "$TMP/tiny.toml" <<'TOML'
[preparation]
grains = 60
[study]
procedures = ["C", "D"]
samples = 2
pressures = [1e4, 1e5]
TOML
fail=0
"$PW" study "$TMP/tiny.toml" --output "$TMP/one" --no-report --parallel 1 > "$TMP/one.log" 2>&1 || { echo "FAIL: one-process study"; exit 1; }
$MPIRUN -n 3 "$PW" study "$TMP/tiny.toml" --output "$TMP/ranks" --no-report > "$TMP/ranks.log" 2>&1
rc=$?
if grep -q "this build has no MPI" "$TMP/ranks.log"; then echo "built without MPI: skipped"; exit 77; fi
[ $rc = 0 ] || { echo "FAIL: mpirun -n 3 exited $rc"; cat "$TMP/ranks.log"; exit 1; }
grep -q "over 3 MPI rank(s)" "$TMP/ranks.log" && echo "ok: the log says it ran over 3 ranks" || { echo "FAIL: no ranks in the log"; fail=1; }
grep -q "started on rank [12]" "$TMP/ranks.log" && echo "ok: ranks 1-2 ran samples" || { echo "FAIL: no sample ran on another rank"; fail=1; }
/usr/bin/python3 "$HERE/same_table.py" "$TMP/one/table.csv" "$TMP/ranks/table.csv" || fail=1

# Kill rank 1 while it runs a sample, then resume with 2 ranks.
cat > "$TMP/longer.toml" <<'TOML'
[preparation]
grains = 150
[study]
procedures = ["D"]
samples = 4
pressures = [1e4, 1e5, 1e6]
TOML
"$PW" study "$TMP/longer.toml" --output "$TMP/ref" --no-report --parallel 2 > "$TMP/ref.log" 2>&1 || { echo "FAIL: reference study"; exit 1; }
$MPIRUN -n 3 "$PW" study "$TMP/longer.toml" --output "$TMP/killed" --no-report > "$TMP/killed.log" 2>&1 &
runner=$!
rank1=""
for _ in $(seq 1 200); do
  # Once a sample is finished (so that the resume has something to keep).
  if grep -q "compression path done" "$TMP/killed.log" 2> /dev/null; then
    for p in $(pgrep -f "packwave study $TMP/longer.toml"); do
      grep -qz "^OMPI_COMM_WORLD_RANK=1$" "/proc/$p/environ" 2> /dev/null && rank1=$p
    done
    [ -n "$rank1" ] && break
  fi
  sleep 0.05
done
[ -n "$rank1" ] || { echo "FAIL: no sample finished, or no rank 1"; cat "$TMP/killed.log"; exit 1; }
kill -KILL "$rank1"
wait $runner
rc=$?
[ $rc != 0 ] && echo "ok: the study stopped when rank 1 was killed (mpirun exit $rc)" || { echo "FAIL: the study went on"; fail=1; }
sleep 0.5
left=$(pgrep -f "$TMP/killed/" | wc -l)
[ "$left" = 0 ] && echo "ok: no packwave child left running" || { echo "FAIL: $left children left"; fail=1; }
before=$(grep -c "finished before, kept" "$TMP/killed.log")
$MPIRUN -n 2 "$PW" study "$TMP/longer.toml" --output "$TMP/killed" --no-report > "$TMP/resumed.log" 2>&1 || { echo "FAIL: resume"; cat "$TMP/resumed.log"; fail=1; }
kept=$(grep -c "finished before, kept" "$TMP/resumed.log")
[ "$kept" -ge 1 ] && echo "ok: resumed with 2 ranks, $kept sample(s) kept from the killed run" || { echo "FAIL: nothing kept"; fail=1; }
grep -q "over 2 MPI rank(s)" "$TMP/resumed.log" || { echo "FAIL: the resume did not run over 2 ranks"; fail=1; }
/usr/bin/python3 "$HERE/same_table.py" "$TMP/ref/table.csv" "$TMP/killed/table.csv" || fail=1
exit $fail
