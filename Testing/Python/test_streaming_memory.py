"""A volume four times the memory a process is allowed renders, streamed, the
same image as in core (issue 16 item 2).

A 207 MB raw uint16 file (480 x 480 x 450) is read by vtkImageReader2 in
subprocesses (stream_render.py): one without a limit renders it in core (the
reference); two under RLIMIT_AS = the address space in use once the scene is
built + a quarter of the file's size render it with the default settings
(AUTO streaming, the automatic budget) and in core (which must fail: the
limit bites). The file is deleted afterwards."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import stream_render

SANITIZED = bool(os.environ.get("ASAN_OPTIONS")) or "asan" in os.environ.get("LD_PRELOAD", "")
DIMS = (480, 480, 450)
SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "stream_render.py")


def run(raw, out, *args):
    p = subprocess.run([sys.executable, SCRIPT, str(raw), *map(str, DIMS), str(out), *args],
                       capture_output=True, text=True, env=dict(os.environ), timeout=600)
    assert p.returncode in (0, 1), p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(SANITIZED, reason="a sanitized process's shadow memory cannot be mapped under the "
                                      "address-space limit set here")
def test_a_volume_four_times_the_allowed_memory_renders_as_in_core(tmp_path):
    raw = tmp_path / "big.raw"
    try:
        stream_render.write_volume(raw, DIMS)
        size = os.path.getsize(raw)
        assert size == 2 * DIMS[0] * DIMS[1] * DIMS[2]
        ref = run(raw, tmp_path / "ref.npy", "--mode", "off")
        assert "error" not in ref and not ref["streamed"], ref
        capped = run(raw, tmp_path / "capped.npy", "--cap-fraction", "0.25")
        assert "error" not in capped, capped
        assert capped["allowed_beyond_start"] * 4 <= size
        assert capped["streamed"] and capped["slabs"] > 10, capped
        assert capped["peak_address_space"] <= capped["rlimit_as"]
        in_core = run(raw, tmp_path / "none.npy", "--cap-fraction", "0.25", "--mode", "off")
        assert "Out of memory" in in_core.get("error", ""), in_core
        a, b = np.load(tmp_path / "ref.npy"), np.load(tmp_path / "capped.npy")
        assert a.max() > 0.5, "the scene must show the volume"
        assert np.array_equal(a, b), f"max difference {np.abs(a - b).max()}"
    finally:
        if raw.exists():
            raw.unlink()
