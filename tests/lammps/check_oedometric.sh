#!/usr/bin/env bash
# Cross-check with LAMMPS on a loading path (issue 37, item 3): the 1000-grain
# A state (mu = 0 at rest), friction 0.3 switched on, loaded along z at a
# constant strain rate of 0.1/s with x and y fixed, 25 000 steps, in both
# programs with the same law (Hertz-Mindlin, Coulomb, the tangential spring
# rescaled when K_T falls, normal damping, no tangential damping). The three
# normal stresses agree to 0.1 % (measured: 1.3e-4 at 25 000 and 2.3e-4 at 50 000
# steps; the trajectories of two programs drift apart only by rounding, and a
# frictional packing's avalanches would amplify it on longer paths).
#
# LAMMPS must give the grains the affine velocity of the deformation (velocity
# ramp, fix deform ... remap v), as packwave's contact law sees it (the
# relative velocity includes L r, docs/physics.md): with `remap x` the grains
# are moved affinely but the tangential springs see none of that motion, and
# K0 comes out 5-7 % higher (docs/physics.md, "K0 against LAMMPS").
# Exit 77 (skipped) without lmp.
set -eu
PW="$1"
command -v lmp > /dev/null || { echo "lmp not installed: skipped"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$PW" prepare --protocol A --grains 1000 --seed 1 --output "$tmp/A" > /dev/null 2>&1
"$PW" convert "$tmp/A/state.pwstate" "$tmp/A.data" > /dev/null
"$PW" info "$tmp/A/state.pwstate" --json > "$tmp/info.json"
read -r dt skin lz < <(/usr/bin/python3 -c "
import json; d = json.load(open('$tmp/info.json')); print(repr(d['time_step']), repr(d['skin']), repr(d['cell'][2][2]))")
cat > "$tmp/in.oed" <<LMP
units si
atom_style sphere
boundary p p p
comm_modify vel yes
newton on
read_data A.data
pair_style granular
pair_coeff * * hertz/material 70e9 0.01 0.3 tangential mindlin_rescale/force NULL 0.0 0.3 damping tsuji
neighbor $skin bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve/sphere
timestep $dt
velocity all ramp vz 0.0 $(/usr/bin/python3 -c "print(-0.1 * $lz)") z 0.0 $lz sum yes units box
fix 3 all deform 1 z erate -0.1 remap v
thermo_style custom step pxx pyy pzz
thermo_modify format float %.10g
thermo 25000
run 25000
LMP
(cd "$tmp" && lmp -in in.oed -log none -echo none > lmp.out 2>&1) || { echo "FAIL: LAMMPS"; tail -5 "$tmp/lmp.out"; exit 1; }
"$PW" run "$tmp/A/state.pwstate" --steps 25000 --friction 0.3 --axis-control strain:0,strain:0,strain:-0.1 \
  --output "$tmp/after.pwstate" > /dev/null
"$PW" info "$tmp/after.pwstate" --json > "$tmp/after.json"
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
rows = [l.split() for l in open(t + "/lmp.out") if l.split()[:1] == ["25000"]]
assert rows, "no LAMMPS row at step 25000"
lmp = [float(v) for v in rows[-1][1:4]]
s = json.load(open(t + "/after.json"))["stress"]
ours = [s[0][0], s[1][1], s[2][2]]
print("LAMMPS", lmp, "packwave", ours)
assert ours[2] > 4 * 1e4, ours  # loaded well past the initial 10 kPa
for a, b in zip(ours, lmp):
    assert abs(a / b - 1) < 1e-3, (ours, lmp)
PY
echo "oedometric path: packwave and LAMMPS agree"
