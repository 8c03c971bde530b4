"""bench/bench.py --quick runs and prints a table with both mappers and a ratio."""
import importlib.util
import os
import re
import subprocess
import sys

import pytest

SOURCE_DIR = os.environ.get("SLITLIGHT_SOURCE_DIR") or os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir))
BENCH = os.path.join(SOURCE_DIR, "bench", "bench.py")


def load_bench():
    spec = importlib.util.spec_from_file_location("slitlight_bench", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def table_rows(text):
    """The data rows of the Markdown table, as lists of cells."""
    rows = []
    for line in text.splitlines():
        if line.startswith("|") and not line.startswith("|---") and "mapper" not in line.split("|")[3]:
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def test_option_parsing():
    bench = load_bench()
    assert bench.parse_azimuths("0:90:10") == [float(a) for a in range(0, 91, 10)]
    assert bench.parse_azimuths("0, 15,30") == [0.0, 15.0, 30.0]
    assert bench.parse_sizes("512,640x480") == [(512, 512), (640, 480)]


@pytest.mark.skipif(not os.environ.get("DISPLAY"),
                    reason="no DISPLAY: the fixed-point mapper needs a render window "
                           "(tools/test.sh runs ctest under xvfb-run)")
def test_bench_quick(tmp_path):
    out_md = tmp_path / "bench.md"
    proc = subprocess.run([sys.executable, BENCH, "--quick", "--output", str(out_md)],
                          capture_output=True, text=True, timeout=600, env=dict(os.environ))
    assert proc.returncode == 0, f"bench failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    text = proc.stdout
    assert "command:" in text and "machine: nproc" in text and "VTK " in text
    rows = table_rows(text)
    mappers = {r[2] for r in rows}
    assert {"slit-light", "fixed-point"} <= mappers, text
    for r in rows:
        first, median, minimum = float(r[4]), float(r[5]), float(r[6])
        assert first > 0.0 and median > 0.0 and 0.0 < minimum <= median, r
    ratios = [float(r[9]) for r in rows if r[2] == "fixed-point"]
    assert ratios and all(x > 0.0 for x in ratios), text
    # the same camera: the two images cover nearly the same pixels
    ious = [float(x) for x in re.findall(r"agree \(IoU\) ([0-9.]+)", text)]
    assert ious and min(ious) > 0.8, text
    md = out_md.read_text()
    assert "| slit-light |" in md and "| fixed-point |" in md
