#!/usr/bin/env bash
# Bad input through the command line: each case must exit non-zero with one
# clear message naming the file and what was expected, and leave no output.
set -u
PW="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect <expected exit code> <message fragment> -- command...
  local code="$1" frag="$2"
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" != "$code" ] || ! grep -qF -- "$frag" <<<"$out"; then
    echo "FAIL: $* -> exit $rc, expected $code with '$frag'; got:"
    echo "$out" | head -5
    fail=1
  else
    echo "ok: $*"
  fi
}

printf '[material]\ndiameter = -3e-4\n' > "$tmp/neg.toml"
expect 2 "neg.toml:2: key 'material.diameter' expects a number > 0.0 [m]" -- "$PW" config --check "$tmp/neg.toml"
printf '[contact]\nfriction = "high"\n' > "$tmp/type.toml"
expect 2 "type.toml:2: key 'contact.friction' expects a number" -- "$PW" info "$tmp/type.toml" --config "$tmp/type.toml"
printf 'not a state\n' > "$tmp/junk.pwstate"
expect 2 "junk.pwstate" -- "$PW" info "$tmp/junk.pwstate"

# A real state, then damaged copies of it.
"$PW" prepare --protocol D --grains 60 --output "$tmp/ok" > /dev/null 2>&1
state="$tmp/ok/state.pwstate"
[ -f "$state" ] || { echo "FAIL: prepare wrote no state"; exit 1; }
head -c 2000 "$state" > "$tmp/cut.pwstate"
expect 2 "truncated" -- "$PW" info "$tmp/cut.pwstate"
cp "$state" "$tmp/flip.pwstate"
printf '\x55' | dd of="$tmp/flip.pwstate" bs=1 seek=3000 conv=notrunc status=none
expect 2 "checksum" -- "$PW" info "$tmp/flip.pwstate"

# LAMMPS data with overlapping grains and with a negative diameter.
cat > "$tmp/overlap.data" <<'DATA'
overlapping grains

2 atoms
1 atom types

0 0.002 xlo xhi
0 0.002 ylo yhi
0 0.002 zlo zhi

Atoms # sphere

1 1 3.5e-4 2500 0.001 0.001 0.001
2 1 3.5e-4 2500 0.00105 0.001 0.001
DATA
expect 2 "grains 0 and 1 overlap" -- "$PW" info "$tmp/overlap.data"
sed 's/^2 1 3.5e-4/2 1 -3.5e-4/' "$tmp/overlap.data" > "$tmp/negd.data"
expect 2 "negd.data:13: diameter must be positive" -- "$PW" info "$tmp/negd.data"

# A failing run changes no output file.
cp "$state" "$tmp/out.pwstate"
before=$(md5sum < "$tmp/out.pwstate")
expect 2 "truncated" -- "$PW" run "$tmp/cut.pwstate" --steps 10 --output "$tmp/out.pwstate"
[ "$before" = "$(md5sum < "$tmp/out.pwstate")" ] || { echo "FAIL: output changed"; fail=1; }
expect 2 "unknown output extension" -- "$PW" run "$state" --steps 1 --output "$tmp/out.txt"
[ ! -e "$tmp/out.txt" ] || { echo "FAIL: out.txt written"; fail=1; }
expect 2 "--axis-control" -- "$PW" run "$state" --steps 1 --output "$tmp/o.pwstate" --axis-control stress:1e4,bogus:1
expect 105 "--steps" -- "$PW" run "$state" --steps -5 --output "$tmp/o.pwstate"
exit $fail
