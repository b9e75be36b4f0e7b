#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds tests/consumer against it with
# find_package(predyn CONFIG), and runs it. Arguments: BUILD_DIR SOURCE_DIR WORK_DIR [CMAKE_ARG...]
# (the build's own compile and link flags, so that a sanitizer build's libraries link)
set -euo pipefail
build=$1 source=$2 work=$3
shift 3
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work.install.log" 2>&1 || { cat "$work.install.log"; exit 1; }
cmake -S "$source/tests/consumer" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" "$@" > /dev/null
cmake --build "$work/build"
"$work/build/consumer"
# the installed binary finds its installed data, wherever the prefix is
"$work/prefix/bin/predyn" solve "$work/prefix/share/predyn/problems/examples/double_integrator_bspline.yaml" \
  --out "$work/solve" --quiet
test -s "$work/solve/summary.json"
"$work/prefix/bin/predyn" hand torques --posture "$work/prefix/share/predyn/problems/hand/power_grasp_posture.yaml" \
  --loads "$work/prefix/share/predyn/problems/hand/paper_fig22_loads.yaml" --out "$work/hand" --quiet
test -s "$work/hand/torques.csv"
# PREDYN_DATA_DIR overrides where the data is: a wrong one is a clear error (exit 2), not a crash
status=0
PREDYN_DATA_DIR="$work/nowhere" "$work/prefix/bin/predyn" hand torques \
  --posture "$work/prefix/share/predyn/problems/hand/power_grasp_posture.yaml" \
  --loads "$work/prefix/share/predyn/problems/hand/paper_fig22_loads.yaml" --out "$work/hand2" --quiet 2> "$work/err" || status=$?
test "$status" -eq 2 && grep -q "PREDYN_DATA_DIR" "$work/err"
rm -rf "$work" "$work.install.log"
