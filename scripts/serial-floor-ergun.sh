#!/usr/bin/env bash
# ErgunTestMPI: tandem serial against its floor, LIGGGHTS alone + OpenFOAM alone on the same
# inputs (issue 9's "serial <= 1.05x" target), one run after the other on this machine.
# - LIGGGHTS alone: the coupled run script with the couple/cfd fixes, what reads them (computes,
#   variables, the print fix, the dump) removed and `run 0` made `run 10000` (200 coupling
#   steps x 50 DEM steps), from the same init pour;
# - OpenFOAM alone: tandemPisoFoam without a channel on the case's mesh (eps = 1, no particles),
#   200 steps of 5e-4 s;
# - tandem: `tandem run` of the imported case (as scripts/side-by-side-ergun.sh), coupled part.
# Usage: scripts/serial-floor-ergun.sh [WORK_DIR] [SETS]   (needs an idle machine)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
case_src=${CFDEM_CASES:-$repo/../shared/cfdem-cases}/ErgunTestMPI
work=${1:-/tmp/serial-floor-ergun}
sets=${2:-2}
tandem=$repo/target/release/tandem
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
rm -rf "$work" && mkdir -p "$work"
secs() { python3 -c "import time; print(f'{time.time():.3f}')"; }

# One pour (LIGGGHTS of this machine, serial, the tutorial's init script).
cp -r "$case_src" "$work/case" && mkdir -p "$work/case/DEM/post/restart"
sed -i "s/^processors .*/processors      1 1 1/" "$work/case/DEM/in.liggghts_run"
(cd "$work/case/DEM" && liggghts -in in.liggghts_init > log.init)
python3 - "$work/case/DEM/in.liggghts_run" "$work/case/DEM/in.alone" <<'PY'
import sys
out = []
for l in open(sys.argv[1]).read().splitlines():
    t = l.strip()
    w = t.split()
    if (t.startswith('fix') and 'couple/cfd' in t) or (t.startswith('compute') and 'explDrag' in t) \
            or (t.startswith('variable') and len(w) > 1 and 'Drag' in w[1]) or (t.startswith('fix') and ' print ' in t) \
            or t.startswith('dump'):
        continue
    if t.startswith('thermo_style'):
        l = 'thermo_style    custom step atoms ke c_rke vol c_centerOfMass[3]'
    if t.startswith('run'):
        l = 'run 10000'
    out.append(l)
open(sys.argv[2], 'w').write('\n'.join(out) + '\n')
PY
(cd "$work/case/CFD" && blockMesh > log.blockMesh)
"$tandem" import-cfdem "$work/case" --out "$work/case.toml" > /dev/null
sed -i '/^init_script\s*=/d' "$work/case.toml"

for s in $(seq 1 "$sets"); do
    # Beside DEM/: the script's paths are ../DEM/...
    mkdir -p "$work/case/alone$s"
    t0=$(secs); (cd "$work/case/alone$s" && liggghts -in ../DEM/in.alone > log.alone); t1=$(secs)
    rm -rf "$work/f$s" && cp -r "$work/case/CFD" "$work/f$s"
    t2=$(secs); (cd "$work/f$s" && "$repo/build/bin/tandemPisoFoam" > log.alone); t3=$(secs)
    "$tandem" run "$work/case.toml" --out "$work/t$s" --plain > "$work/t$s.log" 2>&1
    python3 - "$work/t$s/run.json" "$t0" "$t1" "$t2" "$t3" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
w = r["wall_seconds"]
l, f = float(sys.argv[3]) - float(sys.argv[2]), float(sys.argv[5]) - float(sys.argv[4])
coupled = w["total"] - w["setup"]
print(f"LIGGGHTS alone {l:.1f} s + OpenFOAM alone {f:.1f} s = {l + f:.1f} s; tandem serial coupled part {coupled:.1f} s (dem {w['dem']:.1f}, cfd {w['cfd']:.1f}, coupling {w['coupling']:.2f}, exchange {w['exchange']:.2f}) = {coupled / (l + f):.3f}x")
PY
done
