#!/usr/bin/env bash
# Builds the link's decoder fuzzer with clang (libFuzzer, ASan, UBSan) and runs it on a seed
# corpus of valid datagrams for a bounded number of inputs. Any crash, leak, sanitizer report or
# broken round trip fails it.
# Usage: run_fuzz.sh SOURCE_DIR WORK_DIR CORPUS_TOOL RUNS
set -euo pipefail
src=$1 work=$2 corpus_tool=$3 runs=$4
mkdir -p "$work"
clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -I "$src/core/link/include" \
  "$src"/core/link/src/*.cpp "$src/tests/fuzz/decode_fuzzer.cpp" \
  -lcrypto -lz -o "$work/decode_fuzzer"
rm -rf "$work/corpus" && "$corpus_tool" "$work/corpus"
cd "$work"
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
  ./decode_fuzzer -runs="$runs" -seed=1 -max_len=1300 -print_final_stats=1 corpus 2>&1 | tail -25
