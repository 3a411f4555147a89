#!/usr/bin/env bash
# Side by side with DualSPHysics 5.4 (CPU) on its 2D dam break, CaseDambreakVal2D (a 1 x 2 m
# water column in a 4 m tank, dp = 0.01: 20 000 fluid + 1 001 wall particles), against
# cases/dam-break-dsph.toml, the same case in sph: in ROUNDS alternating rounds, THREADS threads
# each, to END_TIME, prints per program the median time to solution (the whole process, wall
# clock), particle-steps/s (all particles, and fluid only), steps, the ratio of the times
# sph / DualSPHysics, and the front travel x - 1 at t = 0.3, 0.4, 0.5, 0.6 s of both with the
# relative difference.
#
# usage: bench/dualsphysics_compare.sh [ROUNDS] [THREADS] [END_TIME]     (defaults 1 1 0.6)
#
# DualSPHysics is run by the peer script bench.sh ($DSPH_BENCH, default
# ../shared/peer/dualsphysics/bench.sh beside the repository, next to install.sh, which builds DualSPHysics from a
# git directory of github.com/DualSPHysics/DualSPHysics in about 15 minutes). Its front is the
# gauge GaugesSWL_Swl_z003 (the surface along z = 0.03, 3 dp above the floor; at END_TIME its
# formula evaluated on the last saved state) and, as sph's, the largest x of the fluid in its
# particle files. sph's front: OUT/observers/front.csv (t,front: the largest x of the fluid).
# target/release/sph is built first if absent (rebuild it yourself after changing the code).
# It is a benchmark aid only: no test and no CI step needs it.
set -euo pipefail
rounds=${1:-1}; threads=${2:-1}; tf=${3:-0.6}
here=$(cd "$(dirname "$0")/.." && pwd)
bench=${DSPH_BENCH:-$here/../shared/peer/dualsphysics/bench.sh}
sph=${SPH_BIN:-$here/target/release/sph}
case_file=${SPH_CASE:-$here/cases/dam-break-dsph.toml}
die() { echo "dualsphysics_compare.sh: $*" >&2; exit 1; }
[[ $rounds =~ ^[1-9][0-9]*$ ]] || die "ROUNDS must be a positive integer, not $rounds"
[[ $threads =~ ^[1-9][0-9]*$ ]] || die "THREADS must be a positive integer, not $threads"
[ -x "$bench" ] || die "no DualSPHysics bench script at $bench (set DSPH_BENCH)"
[ -f "$case_file" ] || die "the sph case dam-break-dsph does not exist ($case_file is missing)"
if [ ! -x "$sph" ]; then
  (cd "$here" && cargo build --release --quiet) || die "cargo build --release failed"
fi
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
for k in $(seq "$rounds"); do
  start=$(now)
  "$sph" run "$case_file" --threads "$threads" --set time.end="$tf" --out "$work/sph$k" --quiet \
    >"$work/sph$k.log" 2>&1 || { tail -n 20 "$work/sph$k.log" >&2; die "sph run failed (round $k)"; }
  end=$(now)
  echo "{\"process_seconds\": $(python3 -c "print($end - $start)")}" >"$work/sph$k.time.json"
  [ -s "$work/sph$k/summary.json" ] || die "sph wrote no $work/sph$k/summary.json"
  [ -s "$work/sph$k/observers/front.csv" ] || die "sph wrote no observers/front.csv (round $k)"
  "$bench" --threads "$threads" --tmax "$tf" --json >"$work/dsph$k.json" \
    || die "DualSPHysics bench.sh failed (round $k)"
done
python3 - "$work" "$rounds" "$threads" "$tf" <<'PY'
import csv, json, statistics, sys
work, n, threads, tf = sys.argv[1], int(sys.argv[2]), sys.argv[3], float(sys.argv[4])
med = statistics.median
targets = [t for t in (0.3, 0.4, 0.5, 0.6) if t <= tf + 1e-9]

def sph_round(k):
    s = json.load(open(f"{work}/sph{k}/summary.json"))
    wall = json.load(open(f"{work}/sph{k}.time.json"))["process_seconds"]
    with open(f"{work}/sph{k}/observers/front.csv") as f:
        rows = [(float(r["t"]), float(r["front"])) for r in csv.DictReader(f)]
    if not rows:
        sys.exit("dualsphysics_compare.sh: sph's observers/front.csv has no rows")
    front = {}
    for t in targets:
        tr, x = min(rows, key=lambda r: abs(r[0] - t))
        if abs(tr - t) > 0.01:
            sys.exit(f"dualsphysics_compare.sh: sph's front.csv has no row near t = {t}")
        front[t] = x
    return dict(wall=wall, own=s["wall_seconds"], steps=s["steps"],
                total=s["particles"]["total"], fluid=s["particles"]["material"], front=front)

def dsph_round(k):
    d = json.load(open(f"{work}/dsph{k}.json"))
    rows = {round(r["t"], 6): r for r in d["front"]}
    return dict(wall=d["wall_seconds"], own=d["solver_loop_seconds"], steps=d["steps"],
                total=d["particles"], fluid=d["fluid_particles"],
                front={t: rows.get(round(t, 6), {}).get("front") for t in targets},
                xmax={t: rows.get(round(t, 6), {}).get("fluid_max_x") for t in targets})

ours = [sph_round(k) for k in range(1, n + 1)]
theirs = [dsph_round(k) for k in range(1, n + 1)]

def summary(rs):
    wall = med(r["wall"] for r in rs)
    return dict(wall=wall, own=med(r["own"] for r in rs), steps=rs[0]["steps"],
                total=rs[0]["total"], fluid=rs[0]["fluid"],
                pps=med(r["total"] * r["steps"] / r["wall"] for r in rs),
                fpps=med(r["fluid"] * r["steps"] / r["wall"] for r in rs))

o, t = summary(ours), summary(theirs)
print(f"dam break 2D to t = {tf:g} s, {threads} thread(s), median of {n} round(s)")
print(f"{'':14} {'particles':>9} {'fluid':>7} {'steps':>7} {'time to solution':>17} "
      f"{'particle-steps/s':>17} {'fluid p-steps/s':>16}")
for name, r in (("sph", o), ("DualSPHysics", t)):
    print(f"{name:14} {r['total']:>9} {r['fluid']:>7} {r['steps']:>7} {r['wall']:>15.2f} s "
          f"{r['pps']:>17.4g} {r['fpps']:>16.4g}")
print(f"ratio sph / DualSPHysics, time to solution: {o['wall'] / t['wall']:.3f}"
      f"  (their own timers: sph summary.json {o['own']:.2f} s, DualSPHysics loop {t['own']:.2f} s;"
      f" every run: sph " + ", ".join(f"{r['wall']:.1f}" for r in ours)
      + "; DualSPHysics " + ", ".join(f"{r['wall']:.1f}" for r in theirs) + ")")
if not targets:
    print("front: END_TIME is before t = 0.3 s")
    sys.exit(0)

def travel(rs, key):
    vals = {}
    for tt in targets:
        xs = [r[key][tt] for r in rs if r[key].get(tt) is not None]
        vals[tt] = med(xs) - 1 if xs else None
    return vals

def cell(v, fmt):
    return f"{'-':>9}" if v is None else format(v, fmt)

rows = [("sph, largest x", travel(ours, "front")),
        ("DSPH, gauge z=0.03", travel(theirs, "front")),
        ("DSPH, largest x", travel(theirs, "xmax"))]
print(f"{'front travel x - 1 (m)':24}" + "".join(f"{'t=' + format(tt, 'g'):>9}" for tt in targets))
for name, v in rows:
    print(f"{name:24}" + "".join(cell(v[tt], '>9.4f') for tt in targets))
for name, v in rows[1:]:
    rel = {tt: None if v[tt] is None else (rows[0][1][tt] - v[tt]) / v[tt] for tt in targets}
    print(f"{'sph vs ' + name[6:]:24}" + "".join(cell(rel[tt], '>+9.2%') for tt in targets))
PY
