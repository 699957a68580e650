#!/usr/bin/env bash
# prv against AUTO-07p on the same cycle branches of the vessel-valve model (zeta = 0.39, delta = 3,
# NTST 50, NCOL 4, IAD 3): equilibria from q = 1, then the cycle branch from the Hopf point to
# q = 12, for beta = 12, 6 and 0.41, as one process each.
#
# Usage: benches/peers/auto.sh AUTO_EXE [ROUNDS] [--cachegrind]
#   AUTO_EXE      an AUTO-07p executable for the equation file benches/peers/auto/vv.f90 (built
#                 with AUTO's own tools from a checkout of the public auto-07p repository outside
#                 this repository; none of AUTO's code or build steps are kept here)
#   ROUNDS        paired runs per case, alternated prv / AUTO (default 7)
#   --cachegrind  also count the instructions of one run of each (valgrind --tool=cachegrind)
#
# Prints, per case, the median CPU (user + system) of each program, the prv/AUTO ratio of the
# medians, the range of the per-pair ratios and, with --cachegrind, both instruction counts and
# their ratio. prv is target/release/prv (build it first: cargo build --release -p prv-cli).
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,14p "$0"; exit 2; }
AUTO_EXE=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROUNDS=7
CACHEGRIND=0
for a in "${@:2}"; do
  case $a in
    --cachegrind) CACHEGRIND=1 ;;
    *) ROUNDS=$a ;;
  esac
done
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
PRV=$ROOT/target/release/prv
[ -x "$PRV" ] || { echo "no $PRV: cargo build --release -p prv-cli" >&2; exit 1; }
[ -x "$AUTO_EXE" ] || { echo "no AUTO executable at $AUTO_EXE" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# CPU seconds (user + system) of a command run in folder $1, its output discarded
cpu() { (cd "$1" && /usr/bin/time -f "%U %S" -o "$WORK/t" "${@:2}" >/dev/null 2>&1); awk '{print $1 + $2}' "$WORK/t"; }
# instructions (cachegrind Ir) of a command run in folder $1
instructions() {
  (cd "$1" && valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$WORK/cg.out" \
    "${@:2}" >/dev/null 2>&1)
  awk '/^summary:/ {print $2}' "$WORK/cg.out"
}
PRV_ARGS=(cycles --zeta 0.39 --q-max 12 --ntst 50 --ncol 4 --format json --beta)
# AUTO's two runs of a case (equilibria, then the cycles from HB1), measured by $1 (cpu or
# instructions) and summed
auto_case() {
  local how=$1 dir=$2 tag=$3 e c
  cp "$dir/c.eq_z039_$tag" "$dir/fort.2"
  e=$($how "$dir" "$AUTO_EXE")
  cp "$dir/c.po_z039_$tag" "$dir/fort.2"
  c=$($how "$dir" "$AUTO_EXE")
  awk -v e="$e" -v c="$c" 'BEGIN {print e + c}'
}

printf '%-6s %10s %10s %8s %15s' beta prv_cpu auto_cpu ratio pair_ratios
[ $CACHEGRIND = 1 ] && printf ' %14s %14s %8s' prv_Ir auto_Ir Ir_ratio
printf '\n'
for case in "12 b12" "6 b6" "0.41 b041"; do
  set -- $case
  beta=$1 tag=$2
  dir="$WORK/$tag"
  mkdir -p "$dir"
  cp "$HERE/auto/c.eq_z039_$tag" "$HERE/auto/c.po_z039_$tag" "$dir"/
  : >"$WORK/pairs"
  for _ in $(seq "$ROUNDS"); do
    p=$(cpu "$dir" "$PRV" "${PRV_ARGS[@]}" "$beta")
    a=$(auto_case cpu "$dir" "$tag")
    echo "$p $a" >>"$WORK/pairs"
  done
  python3 - "$WORK/pairs" "$beta" <<'EOF' | tr -d '\n'
import statistics, sys
pairs = [tuple(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
p = statistics.median(x for x, _ in pairs)
a = statistics.median(y for _, y in pairs)
r = sorted(x / y for x, y in pairs if y > 0)
print(f"{sys.argv[2]:<6} {p:10.3f} {a:10.3f} {p / a:8.3f} {r[0]:7.2f}-{r[-1]:<7.2f}")
EOF
  if [ $CACHEGRIND = 1 ]; then
    pi=$(instructions "$dir" "$PRV" "${PRV_ARGS[@]}" "$beta")
    ai=$(auto_case instructions "$dir" "$tag")
    awk -v p="$pi" -v a="$ai" 'BEGIN {printf " %14.0f %14.0f %8.3f", p, a, p / a}'
  fi
  printf '\n'
done
