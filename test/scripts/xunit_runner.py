"""Runs one unittest.TestCase class as the test scripts here do, for catkin:

  NAME_test.py [--xunit RESULT.xml]

runs the tests, prints unittest's report and, with --xunit, writes a JUnit XML file (one testcase
per test, failures and errors with their trace) that catkin_test_results counts.
"""
import pathlib
import sys
import time
import unittest
import xml.etree.ElementTree as ET


def write_xunit(suite_name, class_name, test_ids, result, path, seconds):
    suite = ET.Element("testsuite", name=suite_name, tests=str(result.testsRun),
                       failures=str(len(result.failures)), errors=str(len(result.errors)), time=f"{seconds:.3f}")
    bad = {t.id(): ("failure", tb) for t, tb in result.failures}
    bad.update({t.id(): ("error", tb) for t, tb in result.errors})
    for test_id in test_ids:
        case = ET.SubElement(suite, "testcase", classname=class_name, name=test_id.rsplit(".", 1)[-1])
        if test_id in bad:
            kind, tb = bad[test_id]
            ET.SubElement(case, kind, message=tb.strip().splitlines()[-1]).text = tb
    pathlib.Path(path).parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def main(case_class, suite_name):
    """Exits 0 when every test of case_class passed, 1 otherwise (2 for a bad command line)."""
    xunit = None
    if len(sys.argv) == 3 and sys.argv[1] == "--xunit":
        xunit = sys.argv[2]
    elif len(sys.argv) != 1:
        print(f"usage: {suite_name}.py [--xunit RESULT.xml]", file=sys.stderr)
        sys.exit(2)
    start = time.monotonic()
    suite = unittest.defaultTestLoader.loadTestsFromTestCase(case_class)
    test_ids = [t.id() for t in suite]  # before the run: a suite lets go of its tests as they finish
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    if xunit:
        write_xunit(suite_name, case_class.__name__, test_ids, result, xunit, time.monotonic() - start)
    sys.exit(0 if result.wasSuccessful() else 1)
