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
# The "sanitize" test preset carries the sanitizer environment and leaves the soak out
# (tools/soak's 50 passes are for the Release build; under ASan they only take long).
# LeakSanitizer is on for every test process (tests/lsan.supp holds the suppressions for
# third-party leaks: none are needed today); only the MPI ranks run without it
# (tests/distributed/mpi_test.cpp says why). halt_on_error makes every report fatal, so
# the test that caused it fails.
ctest --preset sanitize -j"$jobs" "$@"
