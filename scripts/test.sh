#!/usr/bin/env bash
# test.sh: install what is missing, build, run the whole test suite with ctest (build/); then
# - when Open MPI is installed (deps.sh installs it; DROPRIG_TEST_MPI=0 skips this), a second
#   build with -DDROPRIG_MPI=ON in build-mpi/ (the droprig binary only) and its `mpi` tests;
# - an ASan+UBSan build (-DDROPRIG_SANITIZE=ON) in build-asan/ (droprig and make_hostile only)
#   and its `sanitize` tests: the hostile corpus and the YAML fuzz corpus, where any sanitizer
#   report fails the pass (tests/sanitize.cmake). DROPRIG_TEST_SANITIZE=0 skips it.
# Every pass runs even when an earlier one failed; each ends with ctest's summary line and the
# script ends with one line per pass and exits 1 when any build or test failed. ccache is used
# when installed (DROPRIG_CCACHE=0: not). BUILD_DIR, MPI_BUILD_DIR, SAN_BUILD_DIR: the folders.
# shellcheck disable=SC2317 # the pass functions are called through pass()
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc)
launcher=(-DCMAKE_C_COMPILER_LAUNCHER= -DCMAKE_CXX_COMPILER_LAUNCHER=)
if [ "${DROPRIG_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
summary=() failed=0
# pass NAME CMD...: run CMD, note NAME's result and time, go on either way
pass() {
  local name=$1 t0=$SECONDS rc=0
  shift
  "$@" || rc=$?
  if [ "$rc" -eq 0 ]; then
    summary+=("$name: passed ($((SECONDS - t0)) s)")
  else
    summary+=("$name: FAILED (exit $rc, $((SECONDS - t0)) s)")
    failed=1
  fi
}
main_pass() {
  BUILD_DIR="${BUILD_DIR:-build}" ./scripts/build.sh "${launcher[@]}" &&
    ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "$jobs"
}
# a second build of the droprig binary alone: every test fragment but the pass's is left out
side_build() { # DIR SKIP-FRAGMENTS "TARGET..." CMAKE-OPTIONS...
  local dir=$1 skip=$2 targets
  read -ra targets <<<"$3"
  shift 3
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" "${launcher[@]}" \
    -DDR_SKIP_TEST_FRAGMENTS="$skip" "$@" >/dev/null &&
    cmake --build "$dir" -j "$jobs" --target "${targets[@]}"
}
mpi_pass() {
  local dir="${MPI_BUILD_DIR:-build-mpi}"
  side_build "$dir" "core;impact;render;mc;analysis;device;study;reduced" droprig -DDROPRIG_MPI=ON &&
    ctest --test-dir "$dir" -L mpi --no-tests=error --output-on-failure
}
sanitize_pass() {
  local dir="${SAN_BUILD_DIR:-build-asan}"
  # every fragment is configured (any test labelled sanitize runs); make_hostile writes the
  # HDF5 cases of test_hostile
  side_build "$dir" "" "droprig make_hostile" -DDROPRIG_SANITIZE=ON -DDROPRIG_MPI=OFF &&
    ctest --test-dir "$dir" -L sanitize --no-tests=error --output-on-failure -j "$jobs"
}
pass "tests (${BUILD_DIR:-build})" main_pass
if [ "${DROPRIG_TEST_MPI:-1}" != 0 ]; then
  if command -v mpicc >/dev/null && command -v mpirun >/dev/null; then
    pass "mpi tests (${MPI_BUILD_DIR:-build-mpi})" mpi_pass
  else
    echo "test.sh: Open MPI not installed (mpicc, mpirun): campaign --mpi tests skipped" >&2
    summary+=("mpi tests: skipped (no Open MPI)")
  fi
fi
if [ "${DROPRIG_TEST_SANITIZE:-1}" != 0 ]; then
  pass "sanitize tests (${SAN_BUILD_DIR:-build-asan}, ASan+UBSan)" sanitize_pass
fi
echo "test.sh:"
printf '  %s\n' "${summary[@]}"
exit "$failed"
