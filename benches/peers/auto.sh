#!/usr/bin/env bash
# prv against AUTO-07p on the same cycle branches of the vessel-valve model (zeta = 0.39, delta = 3,
# NTST 50, NCOL 4, IAD 3): equilibria from q = 1, then the cycle branch from the Hopf point to
# q = 12, for beta = 12, 6 and 0.41, as one process each.
#
# Usage: benches/peers/auto.sh AUTO_EXE [ROUNDS] [--cachegrind] [--ntst N] [--prv-option OPT]...
#        benches/peers/auto.sh --auto-src AUTO_SRC [--build-dir DIR] [ROUNDS] [--cachegrind]
#                              [--ntst N] [--prv-option OPT]...
#   AUTO_EXE      an AUTO-07p executable for the equation file benches/peers/auto/vv.f90
#   --auto-src    a checkout of the public auto-07p repository (e.g. commit 44cc1c4), outside this
#                 repository and left untouched: it is copied once into the build folder, there
#                 configured without plotting, OpenMP and MPI, compiled with AUTO's own makefiles,
#                 and its objects linked with vv.f90 by gfortran into DIR/vv.exe
#   --build-dir   the build folder (default ${TMPDIR:-/tmp}/prv-auto-07p); an executable there
#                 newer than vv.f90 is reused
#   ROUNDS        paired runs per case, alternated prv / AUTO (default 7)
#   --cachegrind  also count the instructions of one run of each (valgrind --tool=cachegrind)
#   --ntst N      mesh intervals of both (default 50; AUTO's constants files get NTST = N)
#   --prv-option  an option added to prv's command line (e.g. --integral-arclength), repeatable
#
# Prints, per case, the median CPU (user + system; perf's task-clock to 0.01 ms where perf
# stat runs, else time's 10 ms) of each program, the prv/AUTO ratio of the medians, the range of
# the per-pair ratios and, with --cachegrind, both instruction counts and their ratio. prv is
# the distributed binary target/dist/prv (build it first: cargo build --profile dist -p prv-cli),
# or the one the environment variable PRV names.
set -euo pipefail
usage() { sed -n 2,25p "$0"; exit 2; }
[ $# -ge 1 ] || usage
HERE=$(cd "$(dirname "$0")" && pwd)
ROUNDS=7
NTST=50
CACHEGRIND=0
AUTO_EXE=
AUTO_SRC=
BUILD_DIR=${TMPDIR:-/tmp}/prv-auto-07p
PRV_OPTIONS=()
while [ $# -gt 0 ]; do
  case $1 in
    --cachegrind) CACHEGRIND=1 ;;
    --auto-src) [ $# -ge 2 ] || usage; AUTO_SRC=$2; shift ;;
    --build-dir) [ $# -ge 2 ] || usage; BUILD_DIR=$2; shift ;;
    --ntst) [[ ${2:-} =~ ^[1-9][0-9]*$ ]] || usage; NTST=$2; shift ;;
    --prv-option) [ $# -ge 2 ] || usage; PRV_OPTIONS+=("$2"); shift ;;
    -h | --help) usage ;;
    *)
      if [ -z "$AUTO_EXE" ] && [ -z "$AUTO_SRC" ] && ! [[ $1 =~ ^[0-9]+$ ]]; then
        AUTO_EXE=$1
      else
        ROUNDS=$1
      fi
      ;;
  esac
  shift
done

# builds AUTO-07p from the source folder $1 in the build folder $2 (once) and prints the path
# of the linked executable
build_auto() {
  local src build
  src=$(cd "$1" && pwd)
  mkdir -p "$2"
  build=$(cd "$2" && pwd)
  case $build/ in "$(cd "$HERE/../.." && pwd)"/*) echo "the build folder must be outside the repository" >&2; exit 1 ;; esac
  if [ -x "$build/vv.exe" ] && [ "$build/vv.exe" -nt "$HERE/auto/vv.f90" ]; then
    echo "$build/vv.exe"
    return
  fi
  command -v gfortran >/dev/null || { echo "gfortran is needed to build AUTO-07p" >&2; exit 1; }
  [ -x "$src/configure" ] && [ -d "$src/src" ] || { echo "$src is not an auto-07p checkout" >&2; exit 1; }
  if ! ls "$build"/auto/lib/*.o >/dev/null 2>&1; then
    echo "building AUTO-07p from $src in $build (logs there)" >&2
    rm -rf "$build/auto"
    mkdir -p "$build/auto"
    (cd "$src" && tar --exclude=.git --exclude="*.o" --exclude="*.mod" --exclude="*.a" -cf - .) | (cd "$build/auto" && tar -xf -)
    (cd "$build/auto" && ./configure --disable-plaut --disable-plaut04 --without-openmp \
      --without-mpi >"$build/configure.log" 2>&1) ||
      { echo "configure failed: $build/configure.log" >&2; exit 1; }
    (cd "$build/auto/src" && make >"$build/make.log" 2>&1) ||
      { echo "make failed: $build/make.log" >&2; exit 1; }
  fi
  (cd "$build" && cp "$HERE/auto/vv.f90" . && gfortran -O -c vv.f90 &&
    gfortran -O vv.o -o vv.exe auto/lib/*.o) >"$build/link.log" 2>&1 ||
    { echo "linking vv.exe failed: $build/link.log" >&2; exit 1; }
  echo "$build/vv.exe"
}

if [ -n "$AUTO_SRC" ]; then
  AUTO_EXE=$(build_auto "$AUTO_SRC" "$BUILD_DIR")
fi
[ -n "$AUTO_EXE" ] || usage
AUTO_EXE=$(cd "$(dirname "$AUTO_EXE")" && pwd)/$(basename "$AUTO_EXE")
ROOT=$(cd "$HERE/../.." && pwd)
PRV=${PRV:-$ROOT/target/dist/prv}
[ -x "$PRV" ] || { echo "no $PRV: cargo build --profile dist -p prv-cli" >&2; exit 1; }
[ -x "$AUTO_EXE" ] || { echo "no AUTO executable at $AUTO_EXE" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# CPU seconds (user + system) of a command run in folder $1, its output discarded: perf's
# task-clock (milliseconds in CSV) where perf stat can count it, else time's user + system
if perf stat -x, -e task-clock -o /dev/null true >/dev/null 2>&1; then
  cpu() {
    (cd "$1" && perf stat -x, -e task-clock -o "$WORK/t" "${@:2}" >/dev/null 2>&1)
    awk -F, '/task-clock/ {print $1 / 1000}' "$WORK/t"
  }
else
  cpu() { (cd "$1" && /usr/bin/time -f "%U %S" -o "$WORK/t" "${@:2}" >/dev/null 2>&1); awk '{print $1 + $2}' "$WORK/t"; }
fi
# instructions (cachegrind Ir) of a command run in folder $1
instructions() {
  (cd "$1" && valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$WORK/cg.out" \
    "${@:2}" >/dev/null 2>&1)
  awk '/^summary:/ {print $2}' "$WORK/cg.out"
}
PRV_ARGS=(cycles --zeta 0.39 --q-max 12 --ntst "$NTST" --ncol 4 --format json "${PRV_OPTIONS[@]}" --beta)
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
  cp "$HERE/auto/c.eq_z039_$tag" "$dir"/
  sed "s/NTST = 50,/NTST = $NTST,/" "$HERE/auto/c.po_z039_$tag" >"$dir/c.po_z039_$tag"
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
print(f"{sys.argv[2]:<6} {p:10.4f} {a:10.4f} {p / a:8.3f} {r[0]:7.2f}-{r[-1]:<7.2f}")
EOF
  if [ $CACHEGRIND = 1 ]; then
    pi=$(instructions "$dir" "$PRV" "${PRV_ARGS[@]}" "$beta")
    ai=$(auto_case instructions "$dir" "$tag")
    awk -v p="$pi" -v a="$ai" 'BEGIN {printf " %14.0f %14.0f %8.3f", p, a, p / a}'
  fi
  printf '\n'
done
