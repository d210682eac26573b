#!/usr/bin/env bash
# Builds the file readers' fuzzers (tests/fuzz/readers, with clang: libFuzzer, ASan, UBSan) into
# WORK_DIR/build; a second run rebuilds only what changed.
# Usage: build_reader_fuzzers.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src=$1 work=$2
mkdir -p "$work"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$work/build/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S "$src/tests/fuzz/readers" -B "$work/build" "${generator[@]}" \
    -DCMAKE_BUILD_TYPE=None -DCOLAV_SOURCE_DIR="$src" >/dev/null
fi
start=$(date +%s)
cmake --build "$work/build" -j "$(nproc)"
echo "reader fuzzers built in $(( $(date +%s) - start )) s"
