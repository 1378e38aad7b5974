#!/usr/bin/env bash
# ABA/RNEA/CRBA per-call time of soft_skin against Pinocchio 4.1.0 on the same machine, in one
# run: Pinocchio (../shared/anchors/pin_bench.sh), then soft_skin at the very same states, then
# Pinocchio again; the ratio is ours / Pinocchio's, against each of its two runs.
# Usage: benches/vs_pinocchio.sh [ROBOT ...]   (panda talos by default; N, R as pin_bench.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
SHARED=${SHARED:-../shared}
robots=${*:-panda talos}
cargo build --release --quiet
W=${PIN_BENCH_DIR:-${TMPDIR:-/tmp}/pin-bench}
before=$("$SHARED/anchors/pin_bench.sh" $robots | grep '^robot=')
ours=""
for r in $robots; do
  case $r in
    panda) u=$SHARED/urdf/panda/panda.urdf; f="" ;;
    talos) u=$SHARED/urdf/talos/talos_reduced.urdf; f=--floating-base ;;
    ur5) u=$SHARED/urdf/ur5/ur5_robot.urdf; f="" ;;
    dpend) u=$SHARED/urdf/double_pendulum/double_pendulum_simple.urdf; f="" ;;
    *) echo "unknown robot $r" >&2; exit 2 ;;
  esac
  ours+=$(./target/release/soft_skin bench dynamics --urdf "$u" $f --pin-state "$W/$r.state.txt" \
          --calls "${N:-100000}" --repeats "${R:-5}" 2>/dev/null | sed "s/^robot=[^ ]*/robot=$r/")$'\n'
done
after=$("$SHARED/anchors/pin_bench.sh" $robots | grep '^robot=')
field() { sed -n "s/.*$1=\([^ ]*\).*/\1/p"; }
echo "# ns per call, thread-CPU median; ratio = soft_skin / Pinocchio (before, after)"
for r in $robots; do
  o=$(grep "^robot=$r " <<<"$ours"); b=$(grep "^robot=$r " <<<"$before"); a=$(grep "^robot=$r " <<<"$after")
  line="robot=$r"
  for k in aba rnea crba; do
    ov=$(field ${k}_ns <<<"$o"); bv=$(field ${k}_ns <<<"$b"); av=$(field ${k}_ns <<<"$a")
    line+=$(awk -v k=$k -v o=$ov -v b=$bv -v a=$av \
      'BEGIN{printf " %s_ns=%.0f pin_%s_ns=%.0f,%.0f %s_ratio=%.2f,%.2f", k, o, k, b, a, k, o/b, o/a}')
  done
  line+=" step_rk4_ns=$(field step_rk4_ns <<<"$o") check_aba=$(field check_aba <<<"$o")"
  echo "$line"
done
