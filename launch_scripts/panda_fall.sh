#!/usr/bin/env bash
# Simulate the real Franka Panda (../shared/urdf/panda) falling from its ready pose for 1 s and
# compare with Pinocchio's reference trajectory. Usage: launch_scripts/panda_fall.sh [OUT.csv]
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=${SHARED:-../shared}
out=${1:-panda_fall.csv}
cargo run --release --quiet -- simulate \
  --urdf "$SHARED/urdf/panda/panda.urdf" --package-path "$SHARED/urdf" --no-joint-damping \
  --dt 1e-4 --duration 1 \
  --q0 panda_joint2=-0.785398163397,panda_joint4=-2.35619449019,panda_joint6=1.57079632679,panda_joint7=0.785398163397,panda_finger_joint1=0.02,panda_finger_joint2=0.02 \
  --csv "$out"
cargo run --release --quiet -- compare "$out" "$SHARED/refs/panda_gravity.csv"
