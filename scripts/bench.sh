#!/usr/bin/env bash
# Builds and runs the benchmarks (Google Benchmark), pinned to one core.
# Extra arguments go to the benchmark binary, e.g. --benchmark_filter=Ik.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec taskset -c 0 build/tests/bench_geometry --benchmark_min_time=0.5 "$@"
