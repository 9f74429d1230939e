#!/usr/bin/env bash
# The proof that a new transition column is one line of common/columns.h plus its IDL member:
# configures a build of its own with DFC_TEST_EXTRA_COLUMN=ON (the test-only column `test_extra`
# in every list, and in idl/dfc.idl through idlc's -D), builds only the transport and replay
# libraries and their round-trip tests, checks that the column is really there (in the generated
# IDL types and in the tests' list), and runs those tests.
#   tests/common/extra_column_check.sh SOURCE_DIR BUILD_DIR
# BUILD_DIR is kept between runs, so a second run only rebuilds what changed. JOBS (default 2)
# sets the build's parallelism. With ccache installed (CMakeLists.txt picks it up) and BUILD_DIR
# at the main build's depth, only the files that see the column list compile again.
set -euo pipefail
SRC=$1
BUILD=$2
JOBS=${JOBS:-2}
TESTS=(columns_round_trip_test dataset_test table_test snapshot_test)
start=$(date +%s)
mkdir -p "$BUILD"
if ! cmake -S "$SRC" -B "$BUILD" -DDFC_TEST_EXTRA_COLUMN=ON > "$BUILD/configure.log" 2>&1; then
  cat "$BUILD/configure.log" >&2
  echo "extra_column_check: configuring $BUILD with DFC_TEST_EXTRA_COLUMN=ON failed (log above)" >&2
  exit 1
fi
if ! cmake --build "$BUILD" -j"$JOBS" --target "${TESTS[@]}" > "$BUILD/build.log" 2>&1; then
  grep -E "error|Error" "$BUILD/build.log" | head -40 >&2
  echo "extra_column_check: the build with the test-only column failed ($BUILD/build.log): some" \
       "code spells the columns by hand instead of expanding common/columns.h's lists" >&2
  exit 1
fi
echo "extra_column_check: configured and built in $(($(date +%s) - start)) s"
if ! grep -q "dds_sequence_float test_extra;" "$BUILD/idl/dfc.h"; then
  echo "extra_column_check: idlc did not get -D DFC_TEST_EXTRA_COLUMN (no test_extra in" \
       "$BUILD/idl/dfc.h): see idl/CMakeLists.txt" >&2
  exit 1
fi
if ! "$BUILD/tests/columns_round_trip_test" --gtest_list_tests | grep -q TestOnlyColumnIsInEveryList; then
  echo "extra_column_check: the tests were built without DFC_TEST_EXTRA_COLUMN" >&2
  exit 1
fi
for t in "${TESTS[@]}"; do
  "$BUILD/tests/$t" --gtest_brief=1
done
echo "extra_column_check: the test-only column round-trips (${TESTS[*]}), $(($(date +%s) - start)) s in all"
