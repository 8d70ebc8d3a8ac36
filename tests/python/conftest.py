"""Shared helpers of the Python module's tests (tests/python; run by run_pytest.py from ctest)."""

import csv
import math
import os
import subprocess

import numpy as np
import pytest


def env(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError("%s is not set: run these tests through ctest (tests/python/CMakeLists.txt)" % name)
    return value


@pytest.fixture(scope="session")
def fsmh_sim():
    return env("FSMH_SIM")


@pytest.fixture(scope="session")
def data_dir():
    return env("FSMH_TEST_DATA")


def run_sim(sim, *args):
    """fsmh-sim with args; fails the test with its stderr when it fails."""
    p = subprocess.run([sim] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise AssertionError("fsmh-sim %s failed (%d): %s" % (" ".join(map(str, args)), p.returncode, p.stderr))
    return p


def read_csv(path):
    """(header, rows) of a CSV file, cells as text."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    return header, rows


def cell_value(text, dtype):
    """A CSV cell as the module's array types hold it (fsmh._sim's documented mapping): blank and
    'nan' are NaN in float columns, True/False are 1.0/0.0 there; bool, int and str columns are
    never blank (str: blank is '')."""
    if dtype.kind == "f":
        if text in ("", "nan"):
            return math.nan
        if text in ("True", "False"):
            return 1.0 if text == "True" else 0.0
        return float(text)
    if dtype.kind == "b":
        assert text in ("True", "False"), text
        return text == "True"
    if dtype.kind in "iu":
        return int(text)
    return text


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def assert_columns_equal_csv(columns, path, what):
    """The module's columns equal the CSV file: the same names in the same order, the same number
    of rows, and every cell the same value (floats exactly: the file holds shortest round-trip text)."""
    header, rows = read_csv(path)
    assert list(columns) == header, "%s: columns differ from %s" % (what, os.path.basename(path))
    n = len(rows)
    for name, values in columns.items():
        assert len(values) == n, "%s: column %s has %d rows, the file %d" % (what, name, len(values), n)
    bad = []
    for j, name in enumerate(header):
        values = columns[name]
        for i, row in enumerate(rows):
            want = cell_value(row[j], values.dtype)
            got = values[i].item() if hasattr(values[i], "item") else values[i]
            if not same(got, want):
                bad.append("row %d column %s: module %r, file %r" % (i, name, got, row[j]))
    assert not bad, "%s: %d cells differ, first: %s" % (what, len(bad), "; ".join(bad[:5]))
    return n


def structured(columns):
    """A dict of equal-length arrays as a numpy structured array of float64 fields."""
    n = len(next(iter(columns.values())))
    out = np.zeros(n, dtype=[(k, np.float64) for k in columns])
    for k, v in columns.items():
        out[k] = v
    return out
