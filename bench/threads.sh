#!/usr/bin/env bash
# Two threads on one case against two independent one-thread processes running at the same
# time (the machine's two cores used both ways), in alternating rounds: prints each round's
# particle-steps/s and the ratio, then the median ratio.
#
#   bench/threads.sh [ROUNDS] [BENCH] [PARTICLE_STEPS]      (defaults 5 fluid-2d-1e6 1e8)
#
# Each timed loop runs long (1e8 particle-steps: about 100 steps of 1e6 particles) so that the
# processes' set-up, which is not timed, is a small part of their time side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
name=${2:-fluid-2d-1e6}
steps=${3:-1e8}
cargo build --release --quiet
sph=target/release/sph
pps() { python3 -c "import json,sys; print(json.load(sys.stdin)[0]['particle_steps_per_second'])"; }
other_out=$(mktemp); trap 'rm -f "$other_out"' EXIT
ratios=()
for r in $(seq "$rounds"); do
  two=$($sph bench "$name" --threads 2 --particle-steps "$steps" --json 2>/dev/null | pps)
  $sph bench "$name" --threads 1 --particle-steps "$steps" --json 2>/dev/null | pps > "$other_out" &
  one=$($sph bench "$name" --threads 1 --particle-steps "$steps" --json 2>/dev/null | pps)
  wait
  other=$(cat "$other_out")
  ratio=$(python3 -c "print(f'{$two / ($one + $other):.3f}')")
  ratios+=("$ratio")
  echo "round $r: two threads $two, two processes $one + $other, ratio $ratio"
done
python3 -c "import statistics,sys; print('median ratio', statistics.median(map(float, sys.argv[1:])))" "${ratios[@]}"
