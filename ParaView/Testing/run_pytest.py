"""Runs pytest inside pvbatch, whose Python has paraview.simple:
pvbatch run_pytest.py TEST_FILE... (pvbatch takes options starting with
a dash as its own, so pytest's are set here)."""
import os
import sys

import pytest

status = pytest.main(["-q", "-s", "-p", "no:cacheprovider", "-rs"] + sys.argv[1:])
sys.stdout.flush()
sys.stderr.flush()
# pvbatch's own teardown of the render windows pytest's modules still hold
# fails with an X error (GLXBadContext) after the tests are done: skip it.
os._exit(int(status))
