#!/usr/bin/env bash
# Real-time factors of the contact-rich scenes (issue 15), this build against another binary in
# one run (alternating, three runs each, the median kept), and the demo scene's physics step:
#   bash benches/realtime.sh [OTHER_BINARY]
# OTHER_BINARY defaults to the golden check's build of HEAD (benches/golden.sh HEAD makes it).
# Prints one line per scene: steps, forced steps and the real-time factor of each binary (the
# summary's `realtime_factor`: simulated time over wall time), and their ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
new=target/release/soft_skin
old=${1:-target/golden/target-base/release/soft_skin}
[ -x "$new" ] || cargo build --release --quiet
[ -x "$old" ] || { echo "no binary at $old (run: bash benches/golden.sh HEAD)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
median() { sort -g | sed -n 2p; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
for scene in octopus bowling brick_pile; do
  f=urdf/$scene.scene.toml
  [ -f "$f" ] || continue
  # A binary from before a key the scene sets (`threads`, then `energy_band`) refuses it: it
  # runs a copy without the newest keys it refuses, one at a time (its URDFs named by
  # absolute path).
  old_f=$f
  for key in threads energy_band; do
    "$old" simulate --scene "$old_f" --duration 0.001 >/dev/null 2>&1 && break
    grep -q "^$key" "$old_f" || continue
    sed -e "/^$key/d" -e "s|^urdf = \"\([^/]\)|urdf = \"$PWD/urdf/\1|" "$old_f" > "$tmp/$scene.$key.scene.toml"
    old_f=$tmp/$scene.$key.scene.toml
  done
  for k in 1 2 3; do
    for which in new old; do
      bin=${!which}
      sf=$f
      [ "$which" = old ] && sf=$old_f
      "$bin" simulate --scene "$sf" --output-every 0.01 --summary "$tmp/$which.json" >/dev/null 2>&1 \
        || { echo "$scene: $which failed" >&2; continue; }
      field "$tmp/$which.json" realtime_factor >> "$tmp/$scene.$which"
      echo "$(field "$tmp/$which.json" steps) $(field "$tmp/$which.json" forced_steps)" > "$tmp/$scene.$which.steps"
    done
  done
  rn=$(median < "$tmp/$scene.new"); ro=$(median < "$tmp/$scene.old")
  printf '%-10s this: %s steps/forced, real-time factor %.2f | other: %s, %.2f | ratio %.2f\n' \
    "$scene" "$(cat "$tmp/$scene.new.steps")" "$rn" "$(cat "$tmp/$scene.old.steps")" "$ro" \
    "$(python3 -c "print($rn / $ro)")"
done
# The demo's physics step (median thread CPU per step over 2 000 steps after 0.3 s).
for k in 1 2 3; do
  for which in new old; do
    bin=${!which}
    "$bin" bench step --scene urdf/panda_demo.scene.toml --warmup 0.3 --steps 2000 2>/dev/null \
      | sed -n 's/.*step_ns=\([0-9.]*\).*/\1/p' >> "$tmp/demo.$which"
  done
done
dn=$(median < "$tmp/demo.new"); do_=$(median < "$tmp/demo.old")
printf 'demo step  this: %.1f us | other: %.1f us | ratio %.2f\n' \
  "$(python3 -c "print($dn / 1e3)")" "$(python3 -c "print($do_ / 1e3)")" "$(python3 -c "print($dn / $do_)")"
