#!/usr/bin/env bash
# The on-axis pulse's resolution study of docs/coupling.md: the 32.5-g type-200 at its 420 J, on the
# axis (axisymmetric mode), at 16, 24, 32, 48 and 64 cells across the radius, each at three offsets of
# the lattice along the axis (0, 1/3 and 2/3 of a cell: the staircase meets the focal ring
# differently), with the source kernel's default width (docs/coupling.md#the-source-model). Writes
# OUT/o_<cells>_<offset>/summary.json; prints the table of the docs.
#   scripts/pulse-resolution-study.sh [OUT]    (a few minutes of one core; the 64-cell runs are most of it)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-pulse-resolution-study}"
mkdir -p "$out"
cd "$out"
for r in 16 24 32 48 64; do
  for f in 0 1 2; do
    aft=$(python3 -c "print(1.5 + $f / 3.0 / $r)")
    echo "{\"vehicle\": \"type200\", \"resolution\": $r, \"domain\": {\"aft\": $aft}}" > "c_${r}_$f.json"
    [ -f "o_${r}_$f/summary.json" ] || "$here/build/beamride" pulse "c_${r}_$f.json" --out "o_${r}_$f" > "l_${r}_$f.log"
  done
done
python3 - <<'PY'
import glob, json, statistics
rows = {}
for d in sorted(glob.glob('o_*')):
    _, n, _ = d.split('_')
    rows.setdefault(int(n), []).append(json.load(open(d + '/summary.json')))
print('cells/radius  cells  steps  dU_x at 3 offsets (m/s)  mean  k_b mean  kernel over solids (J)  dt_b 1% (us)  dt_b 10% (us)')
for n, r in sorted(rows.items()):
    du = [s['dU_mps'][0] for s in r]
    print(n, r[0]['cells'], r[0]['steps'], ' '.join(f'{x:.3f}' for x in du), f'{statistics.mean(du):.3f}',
          f"{statistics.mean(s['kb_NsJ'] for s in r):.3g}", ' '.join(f"{s['source_in_solid_J']:.1f}" for s in r),
          ' '.join(f"{s['interaction_time_s']*1e6:.0f}" for s in r), ' '.join(f"{s['interaction_time_90_s']*1e6:.0f}" for s in r))
PY
