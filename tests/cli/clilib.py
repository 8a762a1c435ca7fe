"""Helpers for the Python CLI tests (the counterpart of lib.sh): collect failures, run the CLI, read a CSV."""
import subprocess
import sys

import numpy as np

fails = []


def check(ok, what):
    if not ok:
        fails.append(what)
        print("FAIL:", what)


def runner(cli):
    """run(*args): the CLI with those arguments, output captured as text."""
    return lambda *args: subprocess.run([cli, *args], capture_output=True, text=True)


def table(path):
    """A numeric CSV with a header as a dict of numpy columns."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def finish():
    print("%d failed" % len(fails))
    sys.exit(1 if fails else 0)
