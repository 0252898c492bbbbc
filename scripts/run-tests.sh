#!/usr/bin/env bash
# Builds everything (library checks, tests, examples, benches) in build/ as Release and runs
# the whole test suite, the cases labelled slow included (CI runs this). JOBS sets the
# parallelism (default 2). The quick loop after a build leaves the slow ones out:
#   ctest --test-dir build -LE slow -j2
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs=${JOBS:-2}

bash scripts/install-deps.sh
# ccache where present (CI reruns on the same machine); paths relative to the clone, so a fresh
# clone in another folder still hits the cache.
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); export CCACHE_BASEDIR="$PWD"; fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"
