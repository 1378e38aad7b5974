#!/usr/bin/env bash
# The soft_skin node with the launch file's defaults, without ROS installed.
# Usage: launch_scripts/soft_skin_node.sh [SCENE] [extra node arguments…]
#   e.g. launch_scripts/soft_skin_node.sh urdf/panda_push.scene.toml --duration 5 --record run.mcap
# Environment: SOFT_SKIN_BIN (the binary; default target/release/soft_skin, built if missing),
# REALTIME_FACTOR (1.0), PUBLISH_RATE_HZ (100.0), COMMAND_TIMEOUT_S (0.5), NODE_NAME (soft_skin),
# ROS_NAMESPACE (/), ROS_DOMAIN_ID (0).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${SOFT_SKIN_BIN:-$here/target/release/soft_skin}"
if [ ! -x "$bin" ]; then
  (cd "$here" && cargo build --release --quiet)
fi
scene="${1:-$here/urdf/panda_push.scene.toml}"
shift || true
args=("$@")
# Node options go before --ros-args (everything after it is ROS arguments).
exec "$bin" node --scene "$scene" "${args[@]}" --ros-args \
  -r "__node:=${NODE_NAME:-soft_skin}" -r "__ns:=${ROS_NAMESPACE:-/}" \
  -p "realtime_factor:=${REALTIME_FACTOR:-1.0}" \
  -p "publish_rate_hz:=${PUBLISH_RATE_HZ:-100.0}" \
  -p "command_timeout_s:=${COMMAND_TIMEOUT_S:-0.5}"
