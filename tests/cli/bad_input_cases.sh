#!/usr/bin/env bash
# The directory of bad-input cases, tests/bad_input/<case>/:
#   args     the packwave arguments (one line); $D is the case directory, $OUT a
#            scratch directory, $STATE a valid state file (a 60-grain D packing)
#   expect   line 1: the exit code; line 2: a fragment the message must contain
#   setup    optional: bash run first (makes damaged inputs from $STATE, or
#            copies $UNRELAXED, a laboratory sample whose oedometer stopped
#            short of equilibrium, made once from bad_input_unrelaxed_lab.toml)
#   other files: the inputs
# Each case must exit with its code, print the fragment in a first line of at
# most 200 characters, and change nothing in $OUT (which holds a sentinel file,
# and whatever setup put there).
set -u
# Byte lengths for the message bound (the C locale: bash counts bytes).
export LC_ALL=C
PW=$(realpath "$1")
CASES=$(dirname "$0")/../bad_input
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$PW" prepare --protocol D --grains 60 --output "$TMP/ok" > /dev/null 2>&1
STATE="$TMP/ok/state.pwstate"
[ -f "$STATE" ] || { echo "FAIL: could not prepare the valid state"; exit 1; }
UNRELAXED="$TMP/unrelaxed"
"$PW" laboratory --config "$(dirname "$0")/bad_input_unrelaxed_lab.toml" --output "$UNRELAXED" > /dev/null 2>&1
[ -f "$UNRELAXED/step_01.pwstate" ] || { echo "FAIL: could not make the unrelaxed laboratory sample"; exit 1; }
fail=0
n=0
for dir in "$CASES"/*/; do
  name=$(basename "$dir")
  D=$(realpath "$dir")
  OUT="$TMP/out_$name"
  mkdir -p "$OUT"
  cp "$STATE" "$OUT/sentinel.pwstate"
  export D OUT STATE PW UNRELAXED
  [ -f "$D/setup" ] && bash "$D/setup"
  # Few processes per case (a hundred cases, a fork is milliseconds): bash's own
  # reads and pattern tests, one find for the directory's checksums.
  before=$(find "$OUT" -type f -exec md5sum {} + | sort)
  { read -r code; read -r frag; } < "$D/expect"
  args=$(envsubst '$D $OUT $STATE' < "$D/args")
  # shellcheck disable=SC2086
  out=$("$PW" $args 2>&1)
  rc=$?
  after=$(find "$OUT" -type f -exec md5sum {} + | sort)
  first=${out%%$'\n'*}
  n=$((n + 1))
  if [ "$rc" != "$code" ]; then
    echo "FAIL $name: exit $rc, expected $code"; echo "$out" | head -3; fail=1
  elif [[ "$out" != *"$frag"* ]]; then
    echo "FAIL $name: message lacks '$frag'"; echo "$out" | head -3; fail=1
  elif [ "${#first}" -ge 200 ]; then
    echo "FAIL $name: message of $((${#first} + 1)) characters (at most 200)"; fail=1
  elif [ "$before" != "$after" ]; then
    echo "FAIL $name: files in the output directory changed"; fail=1
  else
    echo "ok   $name: ${first:0:150}"
  fi
done
echo "$n bad-input cases, $([ $fail = 0 ] && echo all passed || echo some FAILED)"
exit $fail
