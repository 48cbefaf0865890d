#!/usr/bin/env bash
# Speed continuation of a regular gait: CMA-ES (`mjbound calibrate`) from the previous
# step's result toward the next target speed, so the search follows one family of
# regular gaits up in speed instead of jumping between basins.
#   bash scripts/tools/continue_gait.sh START.json OUTDIR 0.8 1.0 1.2 1.4 1.5
# Writes OUTDIR/gait_<speed>.json (a config) and OUTDIR/report_<speed>.json per target;
# each step is a 12 x 12 CMA-ES on 20 s runs.
set -euo pipefail
usage="usage: continue_gait.sh START.json OUTDIR SPEED [SPEED ...]"
if [[ $# -ge 1 && ( $1 == -h || $1 == --help ) ]]; then
  echo "$usage"
  echo "Speed continuation of a regular gait: mjbound calibrate from each result toward the next target speed (m/s)."
  exit 0
fi
if [[ $# -lt 3 ]]; then
  echo "$usage" >&2
  exit 2
fi
start=$1; out=$2; shift 2
mkdir -p "$out"
prev=$start
for v in "$@"; do
  mjbound calibrate --config "$prev" --duration 20 --target-speed "$v" --samples 12 \
      --rounds 12 --seed 7 --sigma 0.06 --double-stance-weight 10 --bound-weight 4 \
      --write "$out/gait_$v.json" --json > "$out/report_$v.json"
  python - "$out/report_$v.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); s = r["best_summary"]
print(f"target {r['target_speed']}: {s['status']} {s['mean_speed_mps']:.3f} m/s, "
      f"double stance {s['double_stance_fraction']:.3f}, bound {s['bound_cycle_fraction']:.3f}, "
      f"score {r['best_score']:.3f}")
PY
  prev="$out/gait_$v.json"
done
