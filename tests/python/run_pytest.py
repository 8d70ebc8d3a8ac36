#!/usr/bin/env python3
"""fsmh — run one pytest file of tests/python for ctest (label python).

usage: run_pytest.py [--require MODULE]... [--missing REASON] -- PYTEST_ARGS...

Exit status: pytest's 0 when every test passed; 77 (ctest SKIP_RETURN_CODE) with one line when
the module is not built (--missing) or a required module is not importable (--require, e.g.
pandas: scripts/setup.sh installs it, so CI runs the test); 1 when a test failed, when no test
was collected, or when a test was skipped inside pytest (a skip must be a ctest-visible 77, not
a silent pass).
"""

import sys

sys.dont_write_bytecode = True

import importlib


def main(argv):
    requires, missing = [], None
    while argv and argv[0] != "--":
        if argv[0] == "--require" and len(argv) > 1:
            requires.append(argv[1])
            argv = argv[2:]
        elif argv[0] == "--missing" and len(argv) > 1:
            missing = argv[1]
            argv = argv[2:]
        else:
            print("usage: run_pytest.py [--require MODULE]... [--missing REASON] -- PYTEST_ARGS...")
            return 2
    args = argv[1:]
    if missing:
        print("SKIP: " + missing)
        return 77
    for name in requires:
        try:
            importlib.import_module(name)
        except ImportError as e:
            print("SKIP: this test needs the Python module %s (%s; bash scripts/setup.sh installs it)" % (name, e))
            return 77
    import pytest

    class Count:
        skipped = 0
        passed = 0

        def pytest_runtest_logreport(self, report):
            if report.skipped:
                Count.skipped += 1
            elif report.passed and report.when == "call":
                Count.passed += 1

    rc = pytest.main(["-q", "-p", "no:cacheprovider"] + args, plugins=[Count()])
    if rc == 0 and Count.skipped:
        print("FAIL: %d test(s) skipped inside pytest" % Count.skipped)
        return 1
    if rc == 0 and Count.passed == 0:
        print("FAIL: no test ran")
        return 1
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
