#!/bin/sh
# The Khronos glTF-Validator as the loader's test oracle (issue 24). Runs tests/io/gltf_test.cpp's
# tests with TESSERA_GLTF_CORPUS set, which records every document they load with the default limits
# and Tessera's outcome (tests/support/gltf_corpus.h), plus the fuzz/regressions/ inputs
# (tests/io/fuzz_regression_test.cpp), into WORK_DIR/corpus; validates each file
# (validate_gltf.mjs -> WORK_DIR/validator.json) and compares (gltf_oracle_check.mjs, with the
# deliberate differences of gltf_oracle_allowlist.json).
# Exits 77 (ctest: skipped) when node >= 18 or the validator is missing, 1 instead when
# TESSERA_REQUIRE_GLTF_VALIDATOR=1 (CI).
# usage: gltf_oracle.sh TESSERA_TESTS WORK_DIR
set -eu
tests=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
validator=$here/../../tools/gltf-validator/node_modules/gltf-validator/package.json

missing() {
  if [ "${TESSERA_REQUIRE_GLTF_VALIDATOR:-0}" = 1 ]; then
    echo "FAIL: $1, and TESSERA_REQUIRE_GLTF_VALIDATOR=1 (run tools/install-deps.sh)"; exit 1
  fi
  echo "SKIP: $1 (tools/install-deps.sh installs it)"; exit 77
}
command -v node >/dev/null 2>&1 || missing "node is not installed"
node -e 'process.exit(Number(process.versions.node.split(".")[0]) >= 18 ? 0 : 1)' ||
  missing "node $(node --version) is older than 18"
[ -f "$validator" ] || missing "gltf-validator is not installed in tools/gltf-validator/"

rm -rf "$work" && mkdir -p "$work/corpus"
if ! TESSERA_GLTF_CORPUS="$work/corpus" "$tests" -# "[#gltf_test],[gltf-corpus]" >"$work/tests.log" 2>&1; then
  # Their own ctest tests report the failures; the corpus still holds what they loaded.
  echo "note: some gltf_test.cpp tests fail (their summary below; full log: $work/tests.log)"
  tail -n 3 "$work/tests.log"
fi
node "$here/validate_gltf.mjs" "$work/corpus" "$work/validator.json"
node "$here/gltf_oracle_check.mjs" "$work/corpus" "$work/validator.json" "$here/gltf_oracle_allowlist.json" \
  "$work/disagreements.json"
