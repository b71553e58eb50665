#!/usr/bin/env bash
# Runs every test: pytest units (no ROS master) and every rostest, then prints one
# 'N passed, N failed' line over both.  Exits non-zero on any failure.
set -o pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$root"
./setup.sh || { echo "run_tests.sh: setup failed"; echo "0 passed, 1 failed"; exit 1; }

results="$root/test-results"
rm -rf "$root/.ws/ros_home/test_results"
rm -rf "$results"; mkdir -p "$results"

./with_env.sh python3 -m pytest -q -p no:cacheprovider --junitxml="$results/pytest.xml" test/
pytest_rc=$?

rostest_failed=0
for t in test/*.test; do
  name=$(basename "$t" .test)
  echo "== rostest $name"
  # Not --text: with it rostest exits 0 whatever the result.
  if ./with_env.sh rostest semantic_map_navigation "$name.test" > "$results/rostest-$name.log" 2>&1; then
    grep -E '^ \* (RESULT|TESTS|ERRORS|FAILURES)' "$results/rostest-$name.log" | tr '\n' ' '; echo
  else
    rostest_failed=1
    tail -n 60 "$results/rostest-$name.log"
  fi
done

./with_env.sh python3 test/summarise_results.py "$results" "$root/.ws/ros_home/test_results"
summary_rc=$?
if [ $pytest_rc -ne 0 ] && [ $pytest_rc -ne 5 ]; then exit 1; fi
[ $rostest_failed -eq 0 ] && [ $summary_rc -eq 0 ]
