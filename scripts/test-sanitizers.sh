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
# Leak checking is off there: TBB's and OpenMPI's worker pools are torn down at exit
# without freeing, which LeakSanitizer reports as leaks that are not ours. halt_on_error
# makes any other report fatal, so the test that caused it fails.
ctest --preset sanitize -j"$jobs" "$@"
