#!/usr/bin/env bash
# The sanitizer runs, each in a build folder of its own (Debug-level checks, optimised code):
#   scripts/sanitize.sh address   AddressSanitizer + UndefinedBehaviorSanitizer over the unit,
#                                 command-line and ROS tests (build-asan/)
#   scripts/sanitize.sh thread    ThreadSanitizer over the console's and the simulator's tests
#                                 (build-tsan/): the code with threads of its own
# Any report fails the test it happens in (halt_on_error; UBSan does not recover). Leak checking
# is off: Debian's PCL, OMPL and ROS 1 keep allocations to process exit by design, and a
# suppression list for three libraries' internals would hide more than it shows.
# Benchmarks, the suite runs and the browser tests are left out: they measure or drive the
# Release build, and under a sanitizer they take several times as long without checking more code.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"
targets=(all)
case "$mode" in
  address)
    dir=build-asan
    flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
    # allocator_may_return_null: an allocation too large for the machine throws std::bad_alloc as
    # it does without the sanitizer (assimp catches it), rather than aborting the run.
    export ASAN_OPTIONS="halt_on_error=1:detect_leaks=0:abort_on_error=0:allocator_may_return_null=1"
    export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
    # The unit and command-line tests (and the ROS ones: the module's message handling). The
    # console's and simulator's tests, integration runs of threads, get ThreadSanitizer instead.
    # Of the whole runs on the command line, one of each kind: task2 (a change of hands), a real
    # mOSD frame, NEXTAGE and a cell.yaml; task1, task3 and two more mOSD frames run the same code.
    # SmallSuite (`cellplan bench --suite`) is the suite runs' and cli_bench's code again;
    # cli_run_real_objects is nine runs of the mOSD frame's code (cli_run_mosd_learn33 runs it). The
    # frozen ROS controller's test times a 0.5 s watchdog that a sanitizer build scales tenfold.
    select=(-E "^(suite_|bench_|browser_|cli_run_task[13]$|cli_run_mosd_learn(0|10)$|cli_run_real_objects$)|browser|Console|console|Operator|Simulator|simulator|sim_|Stress|StrainedObject|SmallSuite|FrozenController")
    ;;
  thread)
    dir=build-tsan
    flags="-fsanitize=thread"
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
    select=(-R "Console|console|Operator|Simulator|simulator|sim_|Stress|Executor")
    select+=(-E "browser")
    # Only what those tests run: their programs and hironx-sim and cellplan (tests of programs not
    # built are not defined, so the selection needs no list of its own).
    targets=(test_console test_console_api test_execution test_simulator test_simulator_stress
      test_bimanual_execution cellplan hironx-sim)
    ;;
  *)
    echo "usage: scripts/sanitize.sh address|thread" >&2
    exit 2
    ;;
esac
scripts/setup.sh
# ccache's hits from any clone of the project (paths relative to its root; the debug info's folder
# not hashed, so a second clone's -g objects are the first's).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR=1
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_TESTING=ON -DCELLPLAN_WERROR=ON \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$dir" -j"${JOBS:-2}" --target "${targets[@]}"
cd "$dir"
# The two-hand tasks on two seeds each, not twenty: the same code, a tenth of the time.
export CELLPLAN_TEST_SEEDS="${CELLPLAN_TEST_SEEDS:-2}"
ctest --output-on-failure -j"${JOBS:-2}" "${select[@]}"
