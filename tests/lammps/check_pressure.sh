#!/usr/bin/env bash
# Cross-check with LAMMPS (Debian package 'lammps', binary lmp): the pressure
# that `packwave info` reports for a dense packing read from a LAMMPS data file
# must equal the virial pressure LAMMPS computes for the same file with
# pair_style granular hertz/material (no damping, no tangential force: the
# grains are at rest), to 1e-6 relative. Exit 77 (skipped) without lmp.
set -eu
PW="$1"
command -v lmp > /dev/null || { echo "lmp not installed: skipped"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A dense frictional packing at 1 MPa (D procedure, small), exported to LAMMPS
# with the velocities left out so that both programs see grains at rest.
"$PW" prepare --protocol D --grains 200 --seed 4 --pressure 1e6 --output "$tmp/p" > /dev/null 2>&1 || true
"$PW" convert "$tmp/p/state.pwstate" "$tmp/full.data" > /dev/null
awk '/^Velocities/{exit} {print}' "$tmp/full.data" > "$tmp/packing.data"
ours=$("$PW" info "$tmp/packing.data" --json | awk -F': ' '/"pressure"/{gsub(/,/,"",$2); print $2}')
cat > "$tmp/in.check" <<'LMP'
units si
atom_style sphere
boundary p p p
comm_modify vel yes
read_data packing.data
pair_style granular
pair_coeff * * hertz/material 70e9 0.0 0.3 tangential linear_nohistory 0.0 0.0
compute pv all pressure NULL virial
thermo_style custom step c_pv
thermo_modify format float %.17g
run 0
LMP
(cd "$tmp" && lmp -in in.check -log none -echo none -screen lammps.out > /dev/null)
theirs=$(awk '/^ *Step/{getline; print $2; exit}' "$tmp/lammps.out")
echo "packwave pressure $ours Pa, LAMMPS virial pressure $theirs Pa"
awk -v a="$ours" -v b="$theirs" 'BEGIN{ r = (a - b) / b; if (r < 0) r = -r; printf "relative difference %.3g (bound 1e-6)\n", r; exit !(r < 1e-6 && b > 0) }'
