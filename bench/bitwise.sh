#!/usr/bin/env bash
# Bit-for-bit check of a change: runs every bundled case (cases/*.toml) for a few dozen steps
# with the sph of a base revision and with the sph of the working tree, and compares their
# outputs byte for byte: final.csv, every observer CSV (observers/*.csv), profile.csv, and the
# fields of summary.json other than its wall times. Prints a table (case, particles, steps,
# files compared, identical or DIFFERS with the first differing file and line) and exits 0 when
# every case is identical, 1 when one differs or fails, 2 on a usage error.
#
#   bench/bitwise.sh [BASE] [CASE]...       (BASE a git revision, default main; CASE a bundled
#                                            case's name, default all of cases/*.toml)
#
# NEW_FLUID_SETS="key=value ..." adds --set overrides to the working tree's runs of the fluid
# cases (as `sph check` names their physics) only: a key the base does not know, such as a new option set to the
# base's behaviour (NEW_FLUID_SETS=time.integrator=verlet). A summary.json key the base
# does not write is listed after the result ("summary.json adds ..."), not counted as a
# difference: a new output, not a changed one.
#
# The base is built from a detached git worktree at target/bitwise/src, with its own target
# dir target/bitwise/target; the worktree is removed once built and the binary kept as
# target/bitwise/bin/sph-COMMIT, so a second run against the same commit builds nothing (a
# clean build takes several minutes). If the script is killed mid-build and target/ is then
# deleted, `git worktree prune` forgets the worktree. The working tree is built with
# `cargo build --release`. Each binary runs its own revision's case file (the base's from
# `git archive`) with the overrides of the table below, one thread each, the two side by side;
# the outputs stay in target/bitwise/runs/{base,new}/CASE for a look. A case the base does not
# have is listed as new and not compared. The runs take one to two minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."

# Per case, the --set overrides that make its run brief (20-25 steps; `sph check CASE` prints dt)
# and still valid: analytic.times must lie in (0, time.end], analytic.average_from below it, and
# analytic.interval (the analytic observers' sampling) is cut so that they take several samples.
# The steady heat solves (time.method = "steady") run as they are: one solve, well under a
# second except heat-torus (66 000 particles, a few seconds). heat-plate and heat-source march
# to steady state: they stop at time.end long before. "-": no overrides. Every run also gets
# output.vtk=false and output.plots=false. A new bundled case needs a row here.
overrides_table='
heat-plate          time.end=2e-3
heat-source         time.end=1.25e-3
poiseuille          time.end=2e-3 analytic.times=[1e-3]
couette             time.end=2e-3 analytic.times=[1e-3]
poiseuille-pysph    time.end=0.07
poiseuille-3d       time.end=2e-3 analytic.times=[1e-3]
heat-disc           -
heat-annulus        -
two-slab            -
contact             time.end=1e-4
wall-between-fluids time.end=1.2e-3
heated-cavity-1e3   time.end=0.06 analytic.average_from=0.03 analytic.interval=6e-3
heated-cavity-1e4   time.end=0.06 analytic.average_from=0.03 analytic.interval=6e-3
heated-cavity-1e5   time.end=0.0375 analytic.average_from=0.02 analytic.interval=4e-3
oscillating-plate   time.end=2e-4
beam-gravity        time.end=2.5e-4
floating-box        time.end=3e-3
water-on-plate      time.end=7e-4
elastic-gate        time.end=3e-4
turek-hron-fsi2     time.end=2e-3
taylor-couette      time.end=6.25e-3
pipe                time.end=0.025
heat-torus          -
still-tank          time.end=4e-3
dam-break           time.end=1.2e-3
dam-break-dsph      time.end=1.5e-3
dam-break-3d        time.end=1e-3
cavity-100          time.end=0.01 analytic.average_from=5e-3 analytic.interval=2e-3
cavity-1000         time.end=5e-3 analytic.average_from=2.5e-3 analytic.interval=1e-3
cylinder-20         time.end=0.02 analytic.average_from=0.01 analytic.interval=2e-3
cylinder-100        time.end=4e-3 analytic.average_from=2e-3 analytic.interval=4e-4
taylor-green        time.end=5e-3 analytic.interval=1e-3
'

usage() {
  echo "usage: bench/bitwise.sh [BASE] [CASE]...   (BASE a git revision, default main)" >&2
  exit 2
}
case ${1:-} in
  -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
  -*) usage ;;
esac
base=${1:-main}
[ $# -gt 0 ] && shift
commit=$(git rev-parse --verify --quiet "$base^{commit}") ||
  { echo "bench/bitwise.sh: $base is not a git revision" >&2; exit 2; }
if [ $# -gt 0 ]; then names=("$@"); else names=($(basename -s .toml cases/*.toml)); fi
for name in "${names[@]}"; do
  [ -f "cases/$name.toml" ] || { echo "bench/bitwise.sh: no bundled case $name (cases/$name.toml)" >&2; exit 2; }
done

root=target/bitwise
old=$root/bin/sph-$commit
new=target/release/sph
if [ -x "$old" ]; then
  echo "base $base ($commit): reusing $old"
else
  echo "base $base ($commit): building in a worktree at $root/src (a clean build takes several minutes)"
  wt=$root/src
  mkdir -p "$root/bin"
  git worktree remove --force "$wt" 2>/dev/null || rm -rf "$wt"
  trap 'git worktree remove --force "$wt" 2>/dev/null || true' EXIT
  git worktree add --force --detach --quiet "$wt" "$commit"
  # Run from inside the worktree so that cargo reads the base's .cargo/config.toml.
  (cd "$wt" && cargo build --release --quiet --target-dir ../target)
  cp "$root/target/release/sph" "$old"
  git worktree remove --force "$wt"
  trap - EXIT
fi
echo "working tree: cargo build --release"
cargo build --release --quiet

# The base's case files (and the STL beside them), as that revision has them.
base_cases=$root/cases-$commit
if [ ! -d "$base_cases" ]; then
  mkdir -p "$base_cases.tmp"
  git archive "$commit" cases | tar -x -C "$base_cases.tmp"
  mv "$base_cases.tmp" "$base_cases"
fi

# Compares summary.json without its wall times: prints the first differing key, exits 1; on
# success prints the keys only the new one has, if any.
same_summary() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
TIMING = {"wall_seconds", "particle_steps_per_second", "time_share"}
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in TIMING}
    return [strip(x) for x in v] if isinstance(v, list) else v
added = []
def first_difference(a, b, path):
    if isinstance(a, dict) and isinstance(b, dict):
        added.extend(f"{path}{k}" for k in b if k not in a)
        for k in a:
            if k not in b:
                return f"{path}{k} only in base"
            d = first_difference(a[k], b[k], f"{path}{k}.")
            if d:
                return d
        return None
    return None if json.dumps(a) == json.dumps(b) else path.rstrip(".")
a, b = (strip(json.load(open(f))) for f in sys.argv[1:])
d = first_difference(a, b, "")
if d:
    print(f"summary.json {d}")
    sys.exit(1)
if added:
    print(f"(summary.json adds {', '.join(added)})")
EOF
}

# Compares one case's two output folders; prints the first difference, exits 1 if there is one.
compare_outputs() {
  local a=$1 b=$2 f out
  for f in $( { (cd "$a" && find . -name '*.csv'); (cd "$b" && find . -name '*.csv'); } | sed 's|^\./||' | sort -u); do
    [ -f "$a/$f" ] || { echo "$f only in new"; return 1; }
    [ -f "$b/$f" ] || { echo "$f only in base"; return 1; }
    if ! out=$(cmp "$a/$f" "$b/$f" 2>&1); then
      case $out in
        *"EOF on $a/"*", line "*) echo "$f line ${out##*line }: base's ends there" ;;
        *"EOF on $b/"*", line "*) echo "$f line ${out##*line }: new's ends there" ;;
        *", line "*) echo "$f line ${out##*line }" ;;
        *) echo "$f: $out" ;;
      esac
      return 1
    fi
  done
  same_summary "$a/summary.json" "$b/summary.json"
}

json_field() { python3 -c "import json, sys; print(json.load(open(sys.argv[1]))$2)" "$1"; }

runs=$root/runs
failed=0
start=$SECONDS
printf '\n%-20s %9s %6s %6s  %s\n' case particles steps files result
for name in "${names[@]}"; do
  sets=(--set output.vtk=false --set output.plots=false)
  row=$(awk -v n="$name" '$1 == n' <<<"$overrides_table")
  if [ -z "$row" ]; then
    printf '%-20s %9s %6s %6s  %s\n' "$name" - - - "FAILED: no row in bench/bitwise.sh's overrides table"
    failed=1; continue
  fi
  for kv in ${row#"$name"}; do [ "$kv" = - ] || sets+=(--set "$kv"); done
  if [ ! -f "$base_cases/cases/$name.toml" ]; then
    printf '%-20s %9s %6s %6s  %s\n' "$name" - - - "new: not in $base, not compared"
    continue
  fi
  new_sets=("${sets[@]}")
  if "$new" check "cases/$name.toml" 2>/dev/null | grep -q '^[^:]*: [23]D fluid,'; then
    for kv in ${NEW_FLUID_SETS:-}; do new_sets+=(--set "$kv"); done
  fi
  a=$runs/base/$name b=$runs/new/$name
  rm -rf "$a" "$b" "$a.log" "$b.log"
  mkdir -p "$runs/base" "$runs/new"
  "$old" run "$base_cases/cases/$name.toml" --out "$a" "${sets[@]}" --quiet --threads 1 >"$a.log" 2>&1 &
  base_pid=$!
  new_rc=0; "$new" run "cases/$name.toml" --out "$b" "${new_sets[@]}" --quiet --threads 1 >"$b.log" 2>&1 || new_rc=$?
  base_rc=0; wait "$base_pid" || base_rc=$?
  if [ "$base_rc" != 0 ] || [ "$new_rc" != 0 ]; then
    printf '%-20s %9s %6s %6s  %s\n' "$name" - - - "FAILED: exit $base_rc (base), $new_rc (new); see $a.log, $b.log"
    failed=1; continue
  fi
  particles=$(json_field "$b/summary.json" "['particles']['total']")
  steps=$(json_field "$b/summary.json" "['steps']")
  files=$(( $(cd "$b" && find . -name '*.csv' | wc -l) + 1 ))
  result=identical
  if ! difference=$(compare_outputs "$a" "$b"); then
    result="DIFFERS: $difference"; failed=1
  elif [ -n "$difference" ]; then
    result+=" $difference"
  fi
  cmp -s "$base_cases/cases/$name.toml" "cases/$name.toml" || result+=" (the case file differs from $base's)"
  printf '%-20s %9s %6s %6s  %s\n' "$name" "$particles" "$steps" "$files" "$result"
done
echo
echo "runs: $((SECONDS - start)) s (builds excluded); files = the CSVs and summary.json's non-timing fields"
if [ "$failed" = 0 ]; then echo "all identical to $base ($commit)"; else echo "NOT identical to $base ($commit)"; fi
exit "$failed"
