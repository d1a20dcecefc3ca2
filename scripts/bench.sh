#!/usr/bin/env bash
# Builds and runs the benchmarks (Google Benchmark), pinned to one core: the robot model's
# (FK, IK, collision checks), then the grasp and placement planners', execution's, perception's and the report's,
# and cellplan's start-up (`cellplan --help`, the median of 20).
# Then `cellplan batch`'s throughput; last, the console: its Stop latency under hostile load, its
# page's load time in a browser.
# Extra arguments go to each benchmark binary, e.g. --benchmark_filter=Ik.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
for bench in bench_geometry bench_planning bench_execution bench_perception bench_report bench_startup; do
  taskset -c 0 "build/tests/$bench" --benchmark_min_time=0.5 "$@"
done
# `cellplan batch` over the suite on every core (jobs/minute, per-job overhead), and over 200 empty
# jobs (the overhead alone, beside a process of its own).
tests/bench/bench_batch.sh build/app/cellplan datasets
# The console's Stop latency (median, p99, max) under 50 idle keep-alive and 8 slowloris
# connections, while a plan executes on hironx-sim and on an idle robot (not pinned: the console,
# hironx-sim and the hostile clients are processes and threads of their own).
build/tests/bench_console_stop --stops 300
# The operator console's page in headless Chromium: load time over repeated reloads (the
# browser is not pinned: its renderer and software GPU are processes of their own).
node console/web/tests/browser_test.mjs --cellplan build/app/cellplan --out build/tests/console-bench --loads 10 --loads-only 1
