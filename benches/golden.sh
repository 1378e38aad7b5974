#!/usr/bin/env bash
# The golden check: a change meant to leave behaviour alone leaves every output alone.
#
#   benches/golden.sh [BASE_REV]    outputs of BASE_REV (default HEAD) against the work tree's
#   benches/golden.sh --make DIR    only writes the work tree's outputs into DIR
#   benches/golden.sh --outputs BIN DIR   BIN's outputs into DIR (no build)
#
# The outputs: for every bundled scene (urdf/*.scene.toml) `simulate --scene` with its CSV,
# summary and MCAP recording; `simulate --urdf` (the skeleton alone) and `coat --json`; a replay
# of commands written by an independent MCAP writer (tests/py/write_commands.py: joint commands,
# effort arrays, collision objects); the node's recording of a scripted run (unpaced,
# loopback, no peer); and small sweeps of `chart`, `stability` and `bench scaling`. Compared: CSVs and MCAPs byte for byte, summaries less `wall_s` and
# `realtime_factor`, sweep CSVs less their CPU-time columns, the node's recording message by message per topic (its recorder thread
# interleaves the physics and skin threads' writes by timing, so chunk bytes may differ between
# two runs of one build; /skin is compared where both runs drew the same time, as the skin
# thread drops a snapshot while busy). BASE_REV is built once in target/golden/ (a worktree
# with its own target dir) and its outputs are kept there by commit.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

# The test venv (independent MCAP reader and writer), as .ci/run makes it.
py() {
  local env=$ROOT/target/pyenv
  if [ ! -x "$env/bin/python" ] || ! cmp -s "$ROOT/tests/py/requirements.txt" "$env/ready"; then
    python3 -m venv --clear "$env"
    "$env/bin/pip" install --quiet -r "$ROOT/tests/py/requirements.txt"
    cp "$ROOT/tests/py/requirements.txt" "$env/ready"
  fi
  "$env/bin/python" "$@"
}

# make_outputs BIN DIR: every output of BIN into DIR (run from the repo root of the tree being
# checked, so that bundled paths resolve the same way).
make_outputs() {
  local bin=$1 out=$2
  rm -rf "$out"
  mkdir -p "$out"
  for scene in urdf/*.scene.toml; do
    local name
    name=$(basename "$scene" .scene.toml)
    # The 10 s Panda scenes are cut to 3 s (their skins make 18 MB per simulated second).
    local dur=()
    case $name in panda_demo|panda_demo_auto|panda_push) dur=(--duration 3) ;; esac
    "$bin" simulate --scene "$scene" "${dur[@]}" --csv "$out/$name.csv" \
      --summary "$out/$name.json" --record "$out/$name.mcap" > "$out/$name.stdout" 2> "$out/$name.stderr" \
      || echo "exit $?" >> "$out/$name.stderr"
  done
  "$bin" simulate --urdf urdf/panda.urdf --duration 0.5 --gravity-compensation \
    --torque panda_joint1=0.5 --csv "$out/panda_urdf.csv" > /dev/null 2>&1
  "$bin" simulate --urdf urdf/double_pendulum.urdf --integrator euler --duration 1 \
    --q0 joint1=0.3 --csv "$out/double_pendulum_euler.csv" > /dev/null 2>&1
  "$bin" coat --urdf urdf/panda.urdf --json > "$out/coat_panda.json" 2> "$out/coat_panda.stderr"
  "$bin" coat --urdf urdf/panda.urdf --coating urdf/panda_auto.coating.toml --json \
    > "$out/coat_panda_auto.json" 2> "$out/coat_panda_auto.stderr"
  # Replay: commands from an independent writer on two scenes.
  cat > "$out/cmds.json" <<'EOF'
[{"t": 0.0, "topic": "/joint_commands", "name": ["joint1"], "effort": [0.5]},
 {"t": 0.1, "topic": "/effort_controller/commands", "data": [0.2, -0.1]},
 {"t": 0.2, "topic": "/collision_object", "id": "probe", "frame": "link2", "operation": 0,
  "boxes": [[0.02, 0.2, 0.2, 0.025, 0.0, -0.25]]},
 {"t": 0.25, "topic": "/collision_object", "id": "bad", "frame": "world", "operation": 0,
  "boxes": [[0.02, -0.2, 0.2, 3.0, 0.0, 0.0]]},
 {"t": 0.4, "topic": "/collision_object", "id": "probe", "frame": "world", "operation": 3,
  "pose": [5.0, 5.0, 5.0]},
 {"t": 0.45, "topic": "/collision_object", "id": "probe", "frame": "world", "operation": 3,
  "pose": [5.01, 5.0, 5.0]},
 {"t": 0.6, "topic": "/collision_object", "id": "probe", "frame": "", "operation": 1},
 {"t": 0.65, "topic": "/joint_commands", "name": ["joint2"], "effort": [-0.3]}]
EOF
  py "$ROOT/tests/py/write_commands.py" "$out/cmds.mcap" "$out/cmds.json"
  "$bin" replay --input "$out/cmds.mcap" --urdf urdf/double_pendulum.urdf --duration 0.8 \
    --output "$out/replay_pendulum.mcap" > /dev/null 2> "$out/replay_pendulum.stderr"
  cat > "$out/push_cmds.json" <<'EOF'
[{"t": 0.0, "topic": "/joint_commands", "name": ["panda_joint1", "panda_joint2"], "effort": [2.0, -1.0]},
 {"t": 0.3, "topic": "/collision_object", "id": "wall", "frame": "world", "operation": 0,
  "boxes": [[0.05, 0.6, 0.6, 0.55, 0.0, 0.5]]},
 {"t": 0.6, "topic": "/joint_commands", "name": ["panda_joint1"], "effort": [-3.0]}]
EOF
  py "$ROOT/tests/py/write_commands.py" "$out/push_cmds.mcap" "$out/push_cmds.json"
  "$bin" replay --input "$out/push_cmds.mcap" --scene urdf/panda_push.scene.toml --duration 1.0 \
    --output "$out/replay_push.mcap" > /dev/null 2> "$out/replay_push.stderr"
  # The node, unpaced, on a domain of its own.
  ROS_DOMAIN_ID=${GOLDEN_DOMAIN:-77} "$bin" node --scene urdf/blocks_collide.scene.toml --loopback \
    --duration 1.0 --record "$out/node_blocks.mcap" --ros-args -p realtime_factor:=0 \
    > /dev/null 2> "$out/node_blocks.stderr"
  ROS_DOMAIN_ID=${GOLDEN_DOMAIN:-77} "$bin" node --scene urdf/panda_push.scene.toml --loopback \
    --duration 1.0 --record "$out/node_push.mcap" --ros-args -p realtime_factor:=0 \
    > /dev/null 2> "$out/node_push.stderr"
  # Small sweeps of the chart, the stability map and the scaling bench (their accuracy columns;
  # CPU time and what depends on it are not compared).
  "$bin" chart --scene urdf/panda_demo.scene.toml --dt 1e-2,5e-3 --duration 0.2 \
    --contact-dt 2e-3,1e-3 --resolution 4x8,6x12 --flesh-dt 1e-2,1e-3 --out "$out/chart" > /dev/null 2>&1
  "$bin" stability --stiffness 1e3,1e5 --dt 1e-4,1e-3 --speed 1,5 --out "$out/stability" > /dev/null 2>&1
  "$bin" bench scaling --max-samples 1000 --max-obstacles 10 --max-bodies 2 \
    --csv "$out/scaling.csv" > /dev/null 2>&1
  for f in "$out"/chart/*.csv "$out"/stability/*.csv; do
    mv "$f" "$out/$(basename "$(dirname "$f")")_$(basename "$f")"
  done
  rm -rf "$out/chart" "$out/stability"
  # The node's recordings as per-topic message digests.
  for n in node_blocks node_push; do
    py "$ROOT/benches/golden_mcap.py" "$out/$n.mcap" > "$out/$n.digest"
    rm "$out/$n.mcap"
  done
}

if [ "${1:-}" = "--outputs" ]; then
  # --outputs BIN DIR: BIN's outputs into DIR, run from this tree (no build).
  make_outputs "$2" "$3"
  exit 0
fi
if [ "${1:-}" = "--make" ]; then
  cargo build --release --quiet
  make_outputs "$ROOT/target/release/soft_skin" "$2"
  exit 0
fi

BASE=$(git rev-parse "${1:-HEAD}")
G=target/golden
BASE_OUT=$G/out-$BASE
if [ ! -f "$BASE_OUT/done" ]; then
  mkdir -p $G
  rm -rf "$G/src-base"
  git worktree prune
  git worktree add --detach "$G/src-base" "$BASE" > /dev/null
  (cd "$G/src-base" && CARGO_TARGET_DIR="$ROOT/$G/target-base" cargo build --release --quiet)
  # Run from the base tree, so that its own bundled files are the ones used.
  (cd "$G/src-base" && make_outputs "$ROOT/$G/target-base/release/soft_skin" "$ROOT/$BASE_OUT")
  touch "$BASE_OUT/done"
  git worktree remove --force "$G/src-base"
fi
cargo build --release --quiet
HEAD_OUT=$G/out-worktree
make_outputs "$ROOT/target/release/soft_skin" "$HEAD_OUT"
py "$ROOT/benches/golden_compare.py" "$BASE_OUT" "$HEAD_OUT"
