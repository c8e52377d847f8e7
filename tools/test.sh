#!/bin/sh
# Builds fbs and runs every test. Installs missing Debian packages first.
#   tools/test.sh              normal build in build/
#   tools/test.sh --sanitize   AddressSanitizer + UBSan build in build-asan/
set -eu
cd "$(dirname "$0")/.."
# The report test renders HTML in headless Chromium.
FBS_EXTRA_PACKAGES="chromium" "$PWD/tools/setup.sh"
dir=build
flags="-DCMAKE_BUILD_TYPE=RelWithDebInfo"
if [ "${1:-}" = "--sanitize" ]; then
    dir=build-asan
    flags="-DCMAKE_BUILD_TYPE=Debug -DFBS_SANITIZE=ON -DFBS_PORTABLE_KERNELS=ON"
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
jobs=$(nproc 2>/dev/null || echo 2)
# shellcheck disable=SC2086
cmake -S . -B "$dir" $flags >/dev/null
cmake --build "$dir" -j "$jobs"
ctest --test-dir "$dir" --output-on-failure -j "$jobs"
