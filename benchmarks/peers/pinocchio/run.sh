#!/usr/bin/env bash
# predyn against Pinocchio, side by side (README.md here). Builds bench_vs_pinocchio into a scratch
# folder with predyn's release flags, checks the Pinocchio twins, runs the timings and prints the
# medians and the ratios predyn / Pinocchio.
#
#   benchmarks/peers/pinocchio/run.sh [extra Google Benchmark flags]
#
# Environment:
#   PINOCCHIO_SOURCE  Pinocchio source: a checkout (with include/pinocchio) or a bare git repository
#                     (default /work/.mirror/stack-of-tasks+pinocchio/repo); only its headers are used
#   PINOCCHIO_REV     revision to take from a bare repository (default HEAD)
#   PREDYN_BUILD      predyn's release build folder, with dynamics/libpredyn_dynamics.a already built
#                     (default <repository>/build/release); this script never builds predyn
#   SCRATCH           where the headers, the program and the JSON results go
#                     (default ${TMPDIR:-/tmp}/predyn-vs-pinocchio)
#   CXX               compiler (default g++, the one predyn's release build uses)
#   REPETITIONS       Google Benchmark repetitions (default 9)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
PINOCCHIO_SOURCE=${PINOCCHIO_SOURCE:-/work/.mirror/stack-of-tasks+pinocchio/repo}
PINOCCHIO_REV=${PINOCCHIO_REV:-HEAD}
PREDYN_BUILD=${PREDYN_BUILD:-$root/build/release}
SCRATCH=${SCRATCH:-${TMPDIR:-/tmp}/predyn-vs-pinocchio}
CXX=${CXX:-g++}
REPETITIONS=${REPETITIONS:-9}
# predyn's release flags (CMAKE_BUILD_TYPE=Release, PREDYN_NATIVE=ON)
FLAGS=(-std=c++20 -O3 -DNDEBUG -march=native -mno-avx512f)

lib=$PREDYN_BUILD/dynamics/libpredyn_dynamics.a
[[ -f $lib ]] || { echo "run.sh: $lib not found: build predyn's release first (PREDYN_BUILD=$PREDYN_BUILD)" >&2; exit 1; }
mkdir -p "$SCRATCH"

# The flags predyn's library was really built with, for the record (and a warning if they differ).
if [[ -f $PREDYN_BUILD/compile_commands.json ]]; then
  predyn_cmd=$(grep -o '"command": "[^"]*dynamics/lagrangian.cpp"' "$PREDYN_BUILD/compile_commands.json" | head -1 || true)
  for f in "${FLAGS[@]:1}"; do
    [[ $predyn_cmd == *" $f "* ]] || echo "run.sh: warning: predyn's lagrangian.cpp was not built with $f" >&2
  done
fi

# Pinocchio's headers: used in place from a checkout, extracted from a bare repository.
if [[ -d $PINOCCHIO_SOURCE/include/pinocchio ]]; then
  pin_include=$PINOCCHIO_SOURCE/include
  pin_version=$(git -C "$PINOCCHIO_SOURCE" describe --tags 2>/dev/null || echo "checkout $PINOCCHIO_SOURCE")
elif commit=$(git --git-dir="$PINOCCHIO_SOURCE" rev-parse --verify "$PINOCCHIO_REV^{commit}" 2>/dev/null); then
  pin_include=$SCRATCH/pinocchio-$commit/include
  if [[ ! -d $pin_include/pinocchio ]]; then
    rm -rf "$SCRATCH/pinocchio-$commit.tmp"
    mkdir -p "$SCRATCH/pinocchio-$commit.tmp"
    git --git-dir="$PINOCCHIO_SOURCE" archive "$commit" include | tar -x -C "$SCRATCH/pinocchio-$commit.tmp"
    mv "$SCRATCH/pinocchio-$commit.tmp" "$SCRATCH/pinocchio-$commit"
  fi
  pin_version="$(git --git-dir="$PINOCCHIO_SOURCE" describe --tags "$commit" 2>/dev/null || echo "$commit")"
else
  echo "run.sh: PINOCCHIO_SOURCE=$PINOCCHIO_SOURCE is neither a checkout nor a git repository" >&2
  exit 1
fi

bin=$SCRATCH/bench_vs_pinocchio
# Our stand-ins for Pinocchio's CMake-generated headers come first (-I before -isystem); Pinocchio's
# own headers as system headers (their C++20 deprecation warnings are not ours).
build=("$CXX" "${FLAGS[@]}" -DFMT_SHARED -DPREDYN_MODELS_DIR="\"$root/dynamics/models\""
  -I"$here/include" -I"$root" -isystem "$pin_include" -isystem /usr/include/eigen3
  "$here/bench_vs_pinocchio.cpp" "$lib" -lbenchmark -lfmt -lyaml-cpp -lpthread -o "$bin")
# Rebuilt when the command, the program, the stand-in headers or predyn's library change.
stamp=$SCRATCH/bench_vs_pinocchio.inputs
inputs="${build[*]} $(stat -c %Y "$lib" "$here"/bench_vs_pinocchio.cpp "$here"/include/pinocchio/*.hpp | tr '\n' ' ')"
if [[ ! -x $bin || ! -f $stamp || $(cat "$stamp") != "$inputs" ]]; then
  echo "building $bin (Pinocchio $pin_version, header-only) ..."
  "${build[@]}"
  echo "$inputs" >"$stamp"
fi

out=$SCRATCH/result-$(date -u +%Y%m%dT%H%M%SZ).json
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; $("$CXX" --version | head -1)"
echo "flags: ${FLAGS[*]}; Pinocchio $pin_version; predyn $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')"
"$bin" --benchmark_repetitions="$REPETITIONS" --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true \
  --benchmark_out="$out" --benchmark_out_format=json "$@"

python3 - "$out" <<'EOF'
import json, sys
try:
    runs = json.load(open(sys.argv[1]))["benchmarks"]
except (OSError, ValueError):
    sys.exit(0)  # nothing was timed (e.g. a --benchmark_filter that matched nothing)
agg = {(r["run_name"], r["aggregate_name"]): r for r in runs if "aggregate_name" in r}
rows = (("tau", "τ: inverse_dynamics vs rnea"),
        ("derivs", "τ,∂τ/∂q,∂τ/∂q̇,M: vs computeRNEADerivatives"))
# CPU time is the time the thread ran; on a loaded shared machine wall time also counts preemption.
for key, title in (("cpu_time", "CPU time"), ("real_time", "wall time")):
    print(f"\nmedian {title}, µs per call (cv over the repetitions in brackets)")
    print(f"{'':<46}{'DOF':>4}{'predyn':>15}{'Pinocchio':>15}{'ratio':>8}")
    for what, label in rows:
        for dof in (18, 55):
            a, b = f"{what}/predyn/{dof}", f"{what}/pinocchio/{dof}"
            if (a, "median") not in agg or (b, "median") not in agg:
                continue
            ma, mb = agg[a, "median"][key], agg[b, "median"][key]
            ca, cb = (100 * agg.get((n, "cv"), {}).get(key, 0) for n in (a, b))
            print(f"{label:<46}{dof:>4}{ma:>9.2f} ({ca:2.0f}%){mb:>9.2f} ({cb:2.0f}%){ma / mb:>7.2f}×")
print("\nratio = predyn / Pinocchio (below 1: predyn faster)")
print(f"raw results: {sys.argv[1]}")
EOF
