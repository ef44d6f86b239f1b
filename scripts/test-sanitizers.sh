#!/usr/bin/env bash
# The unit and CLI tests again, built with AddressSanitizer + UndefinedBehaviorSanitizer
# (CMake preset "sanitize", build-sanitize/). Any sanitizer report fails the test that
# triggered it. Takes about 10 minutes on 2 cores, most of it the build.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize -j"$jobs"
# Leak checking is off: TBB's and OpenMPI's worker pools are torn down at exit without
# freeing, which LeakSanitizer reports as leaks that are not ours. halt_on_error makes
# any other report fatal, so the test that caused it fails.
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=0:exitcode=86"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The soak test (tools/soak, 50 passes) is for the Release build; under ASan it only takes long.
ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -LE soak "$@"
