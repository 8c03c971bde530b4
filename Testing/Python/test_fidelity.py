"""Drop-in fidelity (bench/fidelity.py's criterion on its small scenes, 128x128):
with Shadows off our image is vtkFixedPointVolumeRayCastMapper's up to
discretization: RMS(ours - FP) <= max(RMS(GPU - FP), 3 grey levels) over the
union of the silhouettes, and mean brightness within 10%.

Scenes that fail on the current shading model are xfail(strict=True): when
the model is fixed they pass, the xfail turns into a failure, and the mark is
to be removed.
"""
import os

import numpy as np
import pytest

from slhelpers import load_fidelity

F = load_fidelity()
SIZE = 128
#: Where ours and the GPU image are equally far from FP (unshaded scenes, whose
#: error is the silhouette's half-pixel offset that both show), the criterion is a
#: tie: 5% of the GPU's RMS keeps such a scene from flipping on rounding (the
#: bench itself applies the criterion without it).
TIE = 1.05

needs_display = pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")

# Why each scene fails at 210be18 (measured with bench/fidelity.py --fast --size 128).
AMBIENT_UNSHADED = "Shade off still adds the Ambient term (FP and GPU ignore the material when Shade is off)"
SHADED = "shaded image 1.7-3.8x brighter than FP (ambient/diffuse/specular combination differs)"
ONE_LIGHT = "only the first light is used (vtkLightKit: image ~0.66x FP)"
XFAIL = {
    # (the semi-transparent sphere under vtkLightKit was 0.87x FP's brightness
    # until flat voxels took their normals from 2-3 voxels away, as FP does)
}

FAST = [sc for sc in F.scene_list() if sc["fast"]]


def _param(sc):
    marks = []
    if sc["name"] in XFAIL:
        marks.append(pytest.mark.xfail(strict=True, raises=AssertionError, reason=XFAIL[sc["name"]]))
    return pytest.param(sc, id=sc["name"].replace(" ", "_"), marks=marks)


_harness = []


def harness():
    if not _harness:
        # Pixel planes: VTK's one ray per pixel. The default slice planes
        # resample the image from one column per voxel (these 128^2 images of
        # small volumes: MR noshade 5.6 vs the GPU's 5.0, the MIP-like ramp
        # 12.1 vs 8.1; bench/fidelity.py --planes default gives them all).
        _harness.append(F.Harness(SIZE, planes="pixels"))
    return _harness[0]


def test_xfail_list_names_real_scenes():
    names = {sc["name"] for sc in FAST}
    assert set(XFAIL) <= names, set(XFAIL) - names


@needs_display
def test_images_are_aligned():
    res = F.check_orientation(harness())  # raises unless the unflipped images agree best
    assert res["as is"][0] < 0.5 * res["flip rows"][0] and res["as is"][0] < 0.5 * res["flip columns"][0]


def test_measure_can_fail():
    rng = np.random.default_rng(1)
    fp = np.zeros((32, 32, 3), np.uint8)
    fp[8:24, 8:24] = rng.integers(40, 200, (16, 16, 3))
    same = F.measure({"ours": fp, "fp": fp, "gpu": fp})
    assert same["pass"] and same["rms_ours"] == 0 and same["pixels"] == 256
    brighter = np.clip(fp.astype(int) * 1.2, 0, 255).astype(np.uint8)
    assert not F.measure({"ours": brighter, "fp": fp, "gpu": fp})["bright_ok"]
    shifted = np.roll(fp, 2, axis=1)
    r = F.measure({"ours": shifted, "fp": fp, "gpu": fp})
    assert not r["rms_ok"] and r["pixels"] == 16 * 18  # the union of the silhouettes


@needs_display
@pytest.mark.parametrize("sc", [_param(sc) for sc in FAST])
def test_matches_the_fixed_point_mapper(sc):
    image = F.volume(sc["data"], F.scenes.DATA_DIR)
    if image is None:
        pytest.skip(f"{F.DATA_FILES[sc['data']]} not found in {F.scenes.DATA_DIR!r} (set SLITLIGHT_DATA)")
    imgs = harness().render(image, sc["data"], sc["prop"](), sc["lights"], sc["azimuth"], sc["elevation"],
                            sc["blend"])
    r = F.measure(imgs)
    # Not the criterion (a failure here is not an expected one): the scene shows something.
    if r["fp_mean"] < 5 or r["pixels"] < 0.1 * SIZE * SIZE:
        raise RuntimeError(f"the fixed-point image is (nearly) empty: {r}")
    assert r["rms_ours"] <= max(TIE * r["rms_gpu"], F.FLOOR), r
    assert abs(r["bright_ours"] - 1.0) <= F.BRIGHTNESS_TOLERANCE, r
