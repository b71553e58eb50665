#!/usr/bin/env python3
"""Prints one 'N passed, N failed' line over pytest's and rostest's JUnit XML; exits 1 on any failure.

rostest writes rosunit-NAME.xml with the test node's own cases and rostest-test_NAME.xml with one
case for the whole launch; the latter only counts when the former is missing (the node crashed)."""
import glob
import os
import sys
import xml.etree.ElementTree as ElementTree


def counts(path):
    root = ElementTree.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    total = failed = skipped = 0
    for suite in suites:
        total += int(suite.get("tests", 0))
        failed += int(suite.get("failures", 0)) + int(suite.get("errors", 0))
        skipped += int(suite.get("skipped", 0))
    return total - failed - skipped, failed, skipped


def main(results_dir, rostest_dir, expected_rostests):
    passed = failed = skipped = 0
    pytest_xml = os.path.join(results_dir, "pytest.xml")
    if os.path.exists(pytest_xml):
        p, f, s = counts(pytest_xml)
        passed, failed, skipped = passed + p, failed + f, skipped + s
    else:
        print("summarise_results: pytest wrote no results", file=sys.stderr)
        failed += 1
    rostest_dir = os.path.join(rostest_dir, "semantic_map_navigation")
    for name in expected_rostests:
        unit = os.path.join(rostest_dir, f"rosunit-{name}.xml")
        launch = os.path.join(rostest_dir, f"rostest-test_{name}.xml")
        if os.path.exists(unit):
            p, f, s = counts(unit)
            if os.path.exists(launch) and counts(launch)[1] and not f:
                f = 1  # the cases passed but the launch failed (a required node died)
        elif os.path.exists(launch):
            p, f, s = counts(launch)
            f = max(f, 1)
        else:
            print(f"summarise_results: rostest {name} wrote no results", file=sys.stderr)
            p, f, s = 0, 1, 0
        passed, failed, skipped = passed + p, failed + f, skipped + s
    line = f"{passed} passed, {failed} failed"
    print(line + (f", {skipped} skipped" if skipped else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    names = [os.path.splitext(os.path.basename(t))[0] for t in sorted(glob.glob(
        os.path.join(os.path.dirname(os.path.abspath(__file__)), "*.test")))]
    sys.exit(main(sys.argv[1], sys.argv[2], names))
