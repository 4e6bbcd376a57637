#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang-16 + ASan/UBSan into build-fuzz/ and runs each for
# SECONDS (default 60). Exits non-zero if any target crashes; crash inputs are left in build-fuzz/artifacts/.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 3600 for the long run
#        scripts/fuzz.sh ci [TARGET...]            the short run of scripts/test.sh: a fixed number of inputs
#                                                  per target (about a minute each), from a fresh corpus, so
#                                                  that the same tree always runs the same inputs
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh fuzz
seconds="${1:-60}"
shift || true
ci=0
if [ "$seconds" = ci ]; then ci=1; seconds=600; fi  # the time is only a safety cap in ci mode
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(read_scene draco job_options pipeline)
jobs="${FUZZ_BUILD_JOBS:-$(nproc)}"

# libstdc++ 12's <expected> wants __cpp_concepts >= 202002, which clang-16 implements but still reports as
# 201907: redefine the macro. OpenMP uses GCC's libgomp (what CHOLMOD links).
# Libraries get coverage hooks (fuzzer-no-link); the targets link the fuzzer main. A fixed -seed makes the
# short CI run explore the same inputs every time.
# GCC's omp.h uses attributes clang rejects: take LLVM's (libomp-14-dev); the calls we make are the same.
omp_header="$(ls /usr/lib/llvm-*/lib/clang/*/include/omp.h | head -n 1)"
mkdir -p build-fuzz/omp-include
ln -sf "$omp_header" build-fuzz/omp-include/omp.h
flags="-isystem $PWD/build-fuzz/omp-include -U__cpp_concepts -D__cpp_concepts=202002L -g -O1 -fno-omit-frame-pointer"
flags+=" -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
CC=clang-16 CXX=clang++-16 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DUNFOLD_BUILD_TESTS=OFF -DUNFOLD_FUZZ=ON -DCMAKE_CXX_FLAGS="$flags" \
  -DOpenMP_CXX_FLAGS="-fopenmp=libgomp" -DOpenMP_CXX_LIB_NAMES=gomp \
  -DOpenMP_gomp_LIBRARY="$(g++ -print-file-name=libgomp.so)" >/dev/null
cmake --build build-fuzz -j "$jobs" --target "${targets[@]/#/fuzz_}"

# Seeds: the checked-in ones plus small corpus files (copied into the build dir, never into the tree).
corpus_dir=../shared/corpus
status=0
# Inputs per target in ci mode: about 60 s each at the rates measured on 2 cores.
declare -A ci_runs=([read_scene]=100000 [draco]=18000 [job_options]=80000 [pipeline]=3500)
for t in "${targets[@]}"; do
  work="build-fuzz/corpus/$t"
  limit=(-max_total_time="$seconds")
  if [ $ci = 1 ]; then
    work="build-fuzz/ci-corpus/$t"
    rm -rf "$work"
    limit=(-runs="${ci_runs[$t]:-20000}" -max_total_time="$seconds")
  fi
  mkdir -p "$work" build-fuzz/artifacts
  cp -n tests/fuzz/seeds/"$t"/* "$work"/ 2>/dev/null || true
  if [ -d "$corpus_dir" ] && [ "$t" != job_options ]; then
    pattern='*.gl[bt]*'
    [ "$t" = draco ] && pattern='*.drc'
    find "$corpus_dir" -type f -name "$pattern" -size -24k -exec cp -n {} "$work"/ \;
  fi
  echo "fuzz: $t (${limit[*]})"
  log="build-fuzz/fuzz_$t.log"
  if ! ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
      build-fuzz/tests/fuzz/fuzz_"$t" -seed=1 "${limit[@]}" -timeout=20 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/"$t"- \
      "$work" tests/fuzz/seeds/"$t" >"$log" 2>&1; then
    echo "fuzz: $t FAILED (see $log, inputs in build-fuzz/artifacts/)"
    tail -n 40 "$log"
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb" "$log" | sed "s/^/  $t /"
done
exit $status
