#!/bin/sh
# `cellplan batch` throughput (issue 18): jobs per minute and the per-job overhead, on the cores
# this shell may use. Two figures:
#   1. real jobs: the sources given (default: the suite's tasks, planned and executed), run with
#      one job per core; jobs/minute from the wall time, and the slots' time outside any job
#      (fork, folder set-up, waiting for a slot's poll, reaping, the last jobs' imbalance) per job;
#   2. empty jobs: 200 recordings that are refused at once (a depth PNG without its camera), so
#      that a job is nearly all overhead: the batch's cost per job, against what a process of its
#      own would cost (`cellplan --help` started and waited for, what bench_startup times).
# Usage: bench_batch.sh CELLPLAN DATASETS_DIR [SOURCES...]
set -eu
cellplan=$1
datasets=$(cd "$2" && pwd)
shift 2
[ $# -gt 0 ] || set -- "$datasets/suites/default"
work=$(mktemp -d /tmp/cellplan-bench-batch.XXXXXX)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
figures() {  # figures LABEL WALL_S JSONL SLOTS
  python3 - "$1" "$2" "$3" "$4" <<'PY'
import json, sys
label, wall, path, slots = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
jobs = [json.loads(l) for l in open(path)]
n = len(jobs)
inside = sum(j["wall_s"] for j in jobs)
done = sum(1 for j in jobs if j["exit"] == 0)
print(f"{label}: {n} jobs ({done} done) in {wall:.1f} s on {slots} slot(s): {60 * n / wall:.1f} jobs/minute; "
      f"mean job {inside / n:.3f} s; overhead per job {(wall * slots - inside) / n * 1000:.1f} ms "
      f"(slot time outside any job)")
PY
}
slots=$(nproc)

t0=$(now)
"$cellplan" batch "$@" --out "$work/real" > /dev/null 2> "$work/real.err" || true
t1=$(now)
figures "real jobs" "$(echo "$t1 - $t0" | bc)" "$work/real/summary.jsonl" "$slots"

mkdir "$work/empty_sources"
png=$datasets/recordings/paper_cell/depth/1.000000.png
for i in $(seq 1 200); do ln -s "$png" "$work/empty_sources/frame$i.png"; done
t0=$(now)
"$cellplan" batch "$work/empty_sources" --out "$work/empty" > /dev/null 2> "$work/empty.err" || true
t1=$(now)
figures "empty jobs" "$(echo "$t1 - $t0" | bc)" "$work/empty/summary.jsonl" "$slots"

t0=$(now)
for i in $(seq 1 20); do "$cellplan" --help > /dev/null; done
t1=$(now)
echo "a process of its own: cellplan --help $(echo "($t1 - $t0) * 50" | bc) ms each (mean of 20)"
