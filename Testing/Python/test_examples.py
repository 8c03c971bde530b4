"""The examples as a user runs them: the Python and C++ head viewers open a
window, render a few frames moving the light and exit by themselves; the
Python one's headless --offscreen PNG shows the head, and moving the light
changes it."""
import os
import subprocess
import sys

import numpy as np
import pytest

from slitlight import scenes

SOURCE_DIR = os.environ.get("SLITLIGHT_SOURCE_DIR") or os.path.join(os.path.dirname(__file__), os.pardir, os.pardir)
PY_EXAMPLE = os.path.join(SOURCE_DIR, "Examples", "slitlight_head.py")
TIMEOUT = 60.0  # seconds each run may take, times SLITLIGHT_TIMEOUT_SCALE (the sanitized build sets it)
TIMEOUT *= float(os.environ.get("SLITLIGHT_TIMEOUT_SCALE", "1"))

needs_display = pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")


def cxx_example():
    """<build>/bin/SlitLightHead, the build being the one whose
    <build>/lib/python3/dist-packages is on PYTHONPATH; None when not built."""
    entries = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    import slitlight

    entries.append(os.path.dirname(os.path.dirname(os.path.abspath(slitlight.__file__))))
    for entry in entries:
        build = os.path.normpath(os.path.join(entry, os.pardir, os.pardir, os.pardir))
        exe = os.path.join(build, "bin", "SlitLightHead")
        if os.access(exe, os.X_OK):
            return exe
    return None


def volume_args(which):
    """Command-line volume for the phantom (none) or CThead (skips when the shared data is absent)."""
    if which == "phantom":
        return []
    path = scenes.data_file("cthead_128x128x113.mhd")
    if path is None:
        pytest.skip(f"CThead is not in the shared data folder {scenes.DATA_DIR}")
    return [path]


def run(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{' '.join(cmd)} did not exit within {TIMEOUT:.0f} s")


def assert_ran_frames(proc, frames):
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "Left / Right" in out and "Up / Down" in out  # the key help, printed at start
    assert "first frame:" in out
    lights = [line.split("light at ")[1].split(")")[0] for line in out.splitlines() if line.startswith("frame ")]
    assert len(lights) == frames, out
    assert len(set(lights)) == frames  # the light moved every frame


@needs_display
@pytest.mark.parametrize("which", ["phantom", "cthead"])
def test_python_example_renders_frames_and_exits(which):
    proc = run([sys.executable, PY_EXAMPLE] + volume_args(which) + ["--frames", "3"])
    assert_ran_frames(proc, 3)


@needs_display
@pytest.mark.parametrize("which", ["phantom", "cthead"])
def test_cxx_example_renders_frames_and_exits(which):
    exe = cxx_example()
    if exe is None:
        pytest.skip("the C++ example is not built (SLITLIGHT_BUILD_EXAMPLES off?)")
    proc = run([exe] + volume_args(which) + ["--frames", "3"])
    assert_ran_frames(proc, 3)


def read_png(path):
    return scenes.read_png(path).astype(float)


def offscreen(tmp_path, light_x):
    png = str(tmp_path / f"head_{light_x}.png")
    proc = run([sys.executable, PY_EXAMPLE, "--offscreen", png, "--light-x", str(light_x)])
    assert proc.returncode == 0, proc.stderr
    assert os.path.exists(png)
    return read_png(png)


def test_offscreen_png_shows_the_head_and_follows_the_light(tmp_path):
    left, right = offscreen(tmp_path, -0.6), offscreen(tmp_path, 0.6)
    for img in (left, right):
        assert img.max() > 150  # not black
        assert (img.sum(-1) > 30).mean() > 0.1  # the head covers a good part of it
    # The phantom is left-right symmetric: the lit side follows the light.
    grey = [img.mean(-1) for img in (left, right)]
    half = left.shape[1] // 2
    assert grey[0][:, :half].mean() > 1.2 * grey[0][:, half:].mean()
    assert grey[1][:, half:].mean() > 1.2 * grey[1][:, :half].mean()
    assert np.abs(left - right).mean() > 5.0


def test_bad_volume_gives_one_error_and_no_image(tmp_path):
    png = tmp_path / "none.png"
    proc = run([sys.executable, PY_EXAMPLE, str(tmp_path / "missing.mhd"), "--offscreen", str(png)])
    assert proc.returncode != 0
    assert proc.stderr.startswith("slitlight_head: error:") and len(proc.stderr.splitlines()) == 1
    assert not png.exists()
    exe = cxx_example()
    if exe is not None:
        proc = run([exe, str(tmp_path / "missing.mhd"), "--frames", "1"])
        assert proc.returncode != 0 and "error" in proc.stderr
