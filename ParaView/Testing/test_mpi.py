"""Distributed rendering (mpirun -np 2 pvbatch) against one rank, measured:
the image from 2 ranks should equal the 1-rank image within 1 grey level
(issue 15, item 2). Not yet: see the xfail's reason. Run by Debian's Python
(not inside pvbatch: mpirun is not started from an MPI process)."""
import os
import subprocess

import numpy as np
import pytest

from slitlight import scenes

HERE = os.path.dirname(os.path.abspath(__file__))
OUTPUT = os.environ.get("SLITLIGHT_OUTPUT_DIR", ".")
MPIEXEC = os.environ.get("SLITLIGHT_MPIEXEC")
PVBATCH = os.environ.get("SLITLIGHT_PVBATCH")
PHANTOM = os.path.join(OUTPUT, "phantom.vti")

pytestmark = pytest.mark.skipif(not MPIEXEC, reason="no mpiexec found (openmpi-bin)")


def render(ranks, light, split, shadows=1, shade=1):
    """mpi_render.py's image of the phantom on `ranks` ranks."""
    out = os.path.join(OUTPUT, f"mpi_np{ranks}_{light}_{split.replace(' ', '')}_s{shadows}{shade}.png")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               PV_PLUGIN_PATH=os.path.dirname(os.environ["SLITLIGHT_PLUGIN"]))
    args = [PVBATCH, os.path.join(HERE, "mpi_render.py"), PHANTOM, out, "700", "1300", light,
            str(shadows), split, str(shade)]
    if ranks > 1:
        args = [MPIEXEC, "--oversubscribe", "-np", str(ranks)] + args
    done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return scenes.read_png(out).astype(int)


def seam(light, split, **kw):
    one, two = render(1, light, split, **kw), render(2, light, split, **kw)
    d = np.abs(one - two).max(axis=2)
    print(f"2 ranks vs 1, {light} light, {split}, {kw}: max {d.max()}, RMS {np.sqrt((d ** 2).mean()):.3f}, "
          f"{(d > 1).sum()} pixels > 1")
    return d.max()


@pytest.fixture(scope="module", autouse=True)
def phantom_file():
    if not os.path.exists(PHANTOM):
        pytest.skip(f"{PHANTOM} is written by test_plugin.py: run it first")


@pytest.mark.xfail(strict=True, reason=(
    "unshaded and unshadowed, 2 ranks differ from 1 at the rows of the volume's outermost slices "
    "(up to 84 grey levels; the seam rows between the slabs are equal). Not the mapper: on one rank "
    "ParaView renders each slab exactly as plain VTK does, and the two slab images composite to the "
    "whole exactly; each rank's mapper gets the same pixel frame, sample step and window, and no "
    "clipping or cropping. So it is in ParaView's parallel path (IceT compositing): not yet found"))
def test_unshaded_no_shadows_equals_one_rank():
    assert seam("front", "Z Slabs", shadows=0, shade=0) <= 1


@pytest.mark.xfail(strict=True, reason=(
    "as above; with ParaView's blocks also the shadows of pieces before the light are missing"))
@pytest.mark.parametrize("light", ["front", "side", "behind"])
@pytest.mark.parametrize("split", ["Z Slabs", "Blocks"])
def test_two_ranks_equal_one(light, split):
    assert seam(light, split) <= 1
