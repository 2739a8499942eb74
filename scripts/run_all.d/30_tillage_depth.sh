#!/bin/bash
# Tillage check through yade-batch: shaft torque and power at two working depths (seed 001 scene,
# one shaft, soil only). The Box-Behnken study is the next step (40_tillage_study.sh).
set -euo pipefail
profile="$1"; jobs="$2"
/usr/bin/python3 -m paddydem.batch tillage "data/designs/tillage_depth_$profile.table" \
  --study "tillage_depth_$profile" -j "$jobs"
/usr/bin/python3 - "$profile" <<'PY'
import sys, pandas as pd
from paddydem import paths
df = pd.read_csv(paths.OUT / f"tillage_depth_{sys.argv[1]}" / "responses.csv")
for _, r in df.iterrows():
    print(f"   {r['description']}: depth {r['p.depth']*1000:.0f} mm, power {r['r.power_total_W']:.0f} W "
          f"(slice), {r['r.power_total_0.9m_kW']:.1f} kW scaled to 0.9 m")
PY
