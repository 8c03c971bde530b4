"""Analytic scenes: each test names a property of the slit-light model and
fails when it breaks."""
import math

import numpy as np
import pytest
from vtkmodules.vtkRenderingCore import vtkLight

from slhelpers import Scene, step_property, volume_from_array

from slitlight import scenes


def directional(ren, travel, intensity=1.0, colour=(1.0, 1.0, 1.0)):
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(0)
    light.SetPosition(0.0, 0.0, 0.0)
    light.SetFocalPoint(*travel)
    light.SetIntensity(intensity)
    light.SetDiffuseColor(*colour)
    ren.AddLight(light)
    return light


def positional(ren, position, intensity=1.0):
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(1)
    light.SetConeAngle(180.0)
    light.SetPosition(*position)
    light.SetFocalPoint(position[0], position[1] + 1.0, position[2])
    light.SetIntensity(intensity)
    ren.AddLight(light)
    return light


def test_empty_volume_is_black():
    a = np.zeros((8, 16, 16), np.float32)
    s = Scene(volume_from_array(a), step_property(), 32, 16)
    img = s.render()
    assert np.count_nonzero(img) == 0


def test_homogeneous_slab_matches_closed_form():
    # Constant density, opacity alpha per unit length, headlight along the
    # view: sample k gets light (1-a)^k and is seen through (1-a)^k, and its
    # own step absorbs the light as it scatters it (1 - a/2, the exact
    # integral over the step), so a column returns
    # sum_k a (1 - a/2) (1-a)^(2k) and its opacity is 1 - (1-a)^N.
    alpha, n = 0.1, 16
    a = np.ones((8, n, 16), np.float32)
    prop = step_property(threshold=0.5, opacity=alpha, unit=1.0)
    s = Scene(volume_from_array(a), prop, 32, 16)
    directional(s.ren, (0.0, 1.0, 0.0))
    img = s.render()
    q = (1 - alpha) ** 2
    expected = alpha * (1 - alpha / 2) * (1 - q ** n) / (1 - q)
    centre = img[8, 16]
    assert centre[0] == pytest.approx(expected, rel=1e-5)
    assert centre[3] == pytest.approx(1 - (1 - alpha) ** n, rel=1e-5)
    # Without shadows the light is not absorbed: sum_k a (1-a)^k.
    s.mapper.ShadowsOff()
    img = s.render()
    assert img[8, 16, 0] == pytest.approx(1 - (1 - alpha) ** n, rel=1e-5)


def test_opacity_correction_converges_with_the_step():
    # Halving the sample distance keeps a homogeneous slab's opacity.
    a = np.ones((8, 33, 16), np.float32)
    prop = step_property(threshold=0.5, opacity=0.2, unit=1.0)
    s = Scene(volume_from_array(a), prop, 32, 16)
    s.mapper.ShadowsOff()
    s.mapper.SetSampleDistance(1.0)
    coarse = s.render()[8, 16, 3]
    s.mapper.SetSampleDistance(0.5)
    fine = s.render()[8, 16, 3]
    assert coarse == pytest.approx(1 - 0.8 ** 33, rel=1e-4)
    assert fine == pytest.approx(1 - 0.8 ** 32.5, rel=1e-4)


def shadow_scene(width=64):
    """An opaque block (x 20..28, y 10..12) in front of a back plate (y 40..41)."""
    a = np.zeros((6, 48, width), np.float32)
    a[:, 10:13, 20:29] = 1.0
    a[:, 40:42, :] = 1.0
    prop = step_property(threshold=0.5, opacity=1.0, unit=1.0)
    s = Scene(volume_from_array(a), prop, width, 6, centre=(width / 2.0, 24.0, 2.5))
    return s


def edges(row, lit, dark):
    """Columns where a row crosses half-way between lit and dark (sub-pixel)."""
    half = 0.5 * (lit + dark)
    out = []
    for i in range(len(row) - 1):
        if (row[i] - half) * (row[i + 1] - half) < 0:
            out.append(i + (half - row[i]) / (row[i + 1] - row[i]))
    return out


def shadow_on_plate(s, img):
    """Brightness of the plate per column (row 3), the block's own columns masked."""
    return img[3, :, 0]


def test_directional_shadow_lands_where_the_geometry_puts_it():
    s = shadow_scene()
    theta = math.radians(20.0)
    directional(s.ren, (math.sin(theta), math.cos(theta), 0.0))
    row = shadow_on_plate(s, s.render())
    # Light rays cross the lines of voxels y = 10, 11, 12, where the block's
    # interpolated density passes the 0.5 threshold for x in [19.5, 28.5];
    # the plate is first seen at y = 40. Blocked rays reach it at
    # x in [19.5 + 28 tan, 28.5 + 30 tan].
    t = math.tan(theta)
    x0, x1 = 19.5 + 28 * t, 28.5 + 30 * t
    lit = row[50]
    # An opaque lit plate returns half the light: int_0^inf sigma e^(-2 sigma s) ds.
    assert lit == pytest.approx(0.5, abs=0.02)
    shadow = [i for i in range(64) if x0 + 1.5 <= s.pixel_x(i) <= x1 - 1.5]
    assert max(row[i] for i in shadow) < 0.05 * lit
    # From column 28 on, the plate is not hidden behind the block.
    found = [s.pixel_x(28) + e for e in edges(row[28:50], lit, 0.0)]
    assert len(found) == 2
    assert found[0] == pytest.approx(x0, abs=0.6)
    assert found[1] == pytest.approx(x1, abs=0.6)


@pytest.mark.parametrize("perspective", [False, True], ids=["parallel", "perspective"])
def test_what_the_clipping_range_hides_still_casts_its_shadow(perspective):
    # VTK's ray casters start each view ray at the near plane and stop it at
    # the far one; the light is not the view's: the block before the near
    # plane still shadows the plate. (The clipping range was ignored.)
    def render(near, far):
        s = shadow_scene()
        if perspective:
            s.cam.ParallelProjectionOff()
            s.cam.SetViewAngle(math.degrees(2 * math.atan(3.2 / s.cam.GetDistance())))
        directional(s.ren, (math.sin(math.radians(30)), math.cos(math.radians(30)), 0.0))
        d = s.cam.GetDistance() - 24.0  # the camera's distance to y = 0
        s.cam.SetClippingRange(d + near, d + far)
        return s.render()

    whole = render(1.0, 100.0)
    hidden = render(20.0, 100.0)  # the near plane at y = 20: the block is not seen
    # (the shadow on the plate: x in [19.5 + 28 tan 30, 28.5 + 30 tan 30] = [35.7, 45.8])
    assert (whole[3, 37:44, 0] < 0.01).all() and whole[3, 10, 0] == pytest.approx(0.5, abs=0.02)
    np.testing.assert_allclose(hidden[..., 0], whole[..., 0], atol=1e-5)
    block_only = render(1.0, 30.0)  # the far plane at y = 30: the plate is not seen
    cols = np.flatnonzero(block_only[3, :, 3] > 0.5)
    assert 19 <= cols.min() and cols.max() <= 28  # (pixel i's centre at x = i + 0.5)


def test_positional_shadow_is_magnified_as_predicted():
    s = shadow_scene()
    light = (0.0, -30.0, 3.0)
    positional(s.ren, light)
    row = shadow_on_plate(s, s.render())

    # From the light through the block's corners (as in the directional
    # test: x in [19.5, 28.5], lines y = 10..12) onto the plate (y = 40).
    def project(x, y):
        return light[0] + (x - light[0]) * (40 - light[1]) / (y - light[1])

    corners = [project(x, y) for x in (19.5, 28.5) for y in (10, 12)]
    x0, x1 = min(corners), max(corners)
    lit = row[60]
    assert lit > 0.3
    found = [s.pixel_x(28) + e for e in edges(row[28:63], lit, 0.0)]
    assert len(found) == 2
    assert found[0] == pytest.approx(x0, abs=0.6)
    assert found[1] == pytest.approx(x1, abs=0.6)
    # A directional light of the same mean direction casts a narrower shadow.
    assert x1 - x0 > (28 - 20) * 1.2


def test_only_the_rows_of_a_lit_slice_are_non_zero():
    a = np.zeros((16, 16, 16), np.float32)
    k = 7
    a[k] = 1.0
    prop = step_property(threshold=0.01, opacity=0.5, unit=1.0)
    prop.GetScalarOpacity().RemoveAllPoints()
    prop.GetScalarOpacity().AddPoint(0.0, 0.0)
    prop.GetScalarOpacity().AddPoint(1.0, 0.5)
    s = Scene(volume_from_array(a), prop, 32, 32, centre=(7.5, 7.5, 7.5))
    img = s.render()
    for j in range(32):
        z = s.pixel_z(j)
        nonzero = np.count_nonzero(img[j, :, :3])
        if abs(z - k) >= 1.0:
            assert nonzero == 0, f"row {j} (z={z}) should be black"
        if abs(z - k) <= 0.5:
            assert nonzero > 0, f"row {j} (z={z}) should be lit"


def symmetric_volume(n=32):
    z, y, x = np.mgrid[0:12, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2.0
    r = np.sqrt((x - c) ** 2 + (y - c) ** 2)
    a = np.where(r < 0.4 * n, 0.6, 0.0) + np.where(np.abs(x - c) < 2.5, 0.4, 0.0) * (y < c)
    return volume_from_array(a.astype(np.float32))


def test_mirror_symmetric_scene_gives_a_mirror_symmetric_image():
    img_data = symmetric_volume()
    prop = step_property(threshold=0.3, opacity=0.3, unit=1.0, shade=True)
    s = Scene(img_data, prop, 48, 16)
    positional(s.ren, (s.centre[0], -20.0, 6.0))
    img = s.render()
    assert img[..., 0].max() > 0.1
    np.testing.assert_allclose(img, img[:, ::-1], atol=1e-5)
    # The test can fail: an off-centre light breaks the symmetry.
    s.ren.RemoveAllLights()
    positional(s.ren, (s.centre[0] + 9.0, -20.0, 6.0))
    img = s.render()
    assert np.abs(img - img[:, ::-1]).max() > 1e-2


def _two_balls_and_a_blocker(n=24):
    """Mirror-symmetric in x: two balls side by side and one in front of them."""
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2.0

    def ball(cx, cy, r):
        return np.clip(1.5 - np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - c) ** 2) / r, 0.0, 1.0)

    return np.maximum.reduce([ball(c - 5, c - 3, 4.0), ball(c + 5, c - 3, 4.0), ball(c, c + 4, 5.0)])


def _mirror_cases():
    lights = [("directional", 30.0), ("directional", 45.1), ("directional", 60.0), ("directional", 89.0),
              ("positional", (40.0, 0.0)), ("positional", (30.0, -30.0)), ("positional", (60.0, 10.0))]
    for perspective in (False, True):
        for size in ((32, 24), (33, 25)):
            for light in lights:
                yield pytest.param(light, perspective, size,
                                   id=f"{'perspective' if perspective else 'parallel'}-{size[0]}x{size[1]}-{light}")


@pytest.mark.parametrize("light, perspective, size", _mirror_cases())
def test_a_light_and_its_mirror_image_give_mirror_images(light, perspective, size):
    # Past 45 degrees the light is swept across the columns, from one end of the plane or the
    # other: its rays were anchored on the sweep's first column (and the perspective grid
    # started at the row's first column), so a light and its mirror differed by up to 0.25
    # (parallel) and 0.065 (perspective) on this scene. An odd width and volume (33 columns,
    # 25 voxels) put samples exactly on the wedges' diagonals through a slit on the voxel
    # grid: the slit's rounding split them between the sweeps (0.035 before depthWise's
    # tolerance); in perspective an odd width's outer rays end on the light grid's multiples,
    # and rounding gave one side an extra column (0.058 before FanLightSetUp's tolerance).
    width, n = size
    a = _two_balls_and_a_blocker(n)
    images = []
    for side in (1.0, -1.0):
        s = Scene(volume_from_array(a), step_property(threshold=0.3, opacity=0.5, shade=True), width, 32)
        s.mapper.SetDensityWindow(0.0, 1.0)
        if perspective:
            s.cam.ParallelProjectionOff()
            s.cam.SetViewAngle(30.0)
            s.cam.SetPosition(s.centre[0], s.centre[1] - 60.0, s.centre[2])
            s.ren.ResetCameraClippingRange()
        if light[0] == "directional":
            t = np.radians(light[1])
            directional(s.ren, (side * np.sin(t), np.cos(t), 0.0))
        else:
            positional(s.ren, (s.centre[0] + side * light[1][0], s.centre[1] + light[1][1], s.centre[2]))
        images.append(s.render())
    assert images[0][..., :3].max() > 0.3
    np.testing.assert_allclose(images[0], images[1][:, ::-1], atol=1e-5)


def _blocker_and_target():
    """A box (x 4..10) that shadows another (x 30..40) from a light on the left, and a slab in front."""
    a = np.zeros((8, 24, 48), np.float32)
    a[:, 6:18, 4:10] = 1.0
    a[:, 6:18, 30:40] = 1.0
    a[:, 2:5, 14:26] = 0.7
    return a


ZOOM_LIGHTS = {
    "directional across": lambda s: directional(s.ren, (1.0, 0.05, 0.0)),
    "directional 30 degrees": lambda s: directional(s.ren, (0.5, 0.866, 0.0)),
    "directional from the right": lambda s: directional(s.ren, (-1.0, 0.3, 0.0)),
    "positional left": lambda s: positional(s.ren, (-30.0, 12.0, 3.5)),
    "positional front left": lambda s: positional(s.ren, (-20.0, -30.0, 3.5)),
    "positional inside": lambda s: positional(s.ren, (12.0, 12.0, 3.5)),
}


@pytest.mark.parametrize("shade", [False, True], ids=["unshaded", "shaded"])
@pytest.mark.parametrize("light", list(ZOOM_LIGHTS))
def test_a_zoomed_view_is_the_crop_of_the_whole_view(light, shade):
    # The light crosses the volume beside the screen too. The light rays were limited to the
    # image's columns: zoomed onto the right box, the left box's shadow vanished (the right box
    # lit at 0.108 where the whole view has it black under the positional light on the left), and
    # the rays were anchored on the screen, so zooming moved them (up to 0.3 under a light across).
    def render(centre_x, width):
        s = Scene(volume_from_array(_blocker_and_target()),
                  step_property(threshold=0.5, opacity=0.6, shade=shade), width, 8, centre=(centre_x, 11.5, 3.5))
        s.mapper.SetDensityWindow(0.0, 1.0)
        ZOOM_LIGHTS[light](s)
        return s.render()

    whole = render(24.0, 64)  # pixel i at x = i - 7.5
    zoomed = render(36.0, 16)  # pixel i at x = i + 28.5: the whole view's pixel i + 36
    assert zoomed[..., 3].max() > 0.5
    np.testing.assert_allclose(zoomed, whole[:, 36:52], atol=2e-4)


@pytest.mark.parametrize("light", ["directional across", "positional left", "positional inside"])
def test_a_zoomed_view_with_pixels_smaller_than_a_voxel_is_the_crop(light):
    # Pixels of a quarter voxel: the sweep crosses the last voxels beside the screen on the
    # columns the whole view has (about a voxel apart farther out). With lines a voxel apart
    # right up to the screen the light entering a lit face just inside the screen's edge
    # differed from the whole view's by up to 0.15 (across), 0.17 (inside).
    def render(x0, width):
        s = Scene(volume_from_array(_blocker_and_target()), step_property(threshold=0.5, opacity=0.6, shade=True),
                  width, 8, centre=(x0 + width * 0.125, 11.5, 3.5))
        s.mapper.SetDensityWindow(0.0, 1.0)
        s.cam.SetParallelScale(8 * 0.25 / 2.0)
        ZOOM_LIGHTS[light](s)
        return s.render()

    whole = render(-8.0, 256)
    for offset in (68, 153):  # the screen's left edge at x = 9 (between the boxes), 30.25 (inside the lit one)
        zoomed = render(-8.0 + 0.25 * offset, 48)
        np.testing.assert_allclose(zoomed, whole[:, offset:offset + 48], atol=5e-3, err_msg=str(offset))


@pytest.mark.parametrize("light", ["directional across", "positional left"])
def test_a_zoomed_perspective_view_is_the_crop_of_the_whole_view(light):
    # The same in perspective: the middle quarter of a 64-pixel-wide view is the 16-pixel view
    # of the same vertical angle (the left box off its screen); the swept light's grid lies on
    # whole multiples of its spacing from the centre ray.
    def render(width):
        s = Scene(volume_from_array(_blocker_and_target()), step_property(threshold=0.5, opacity=0.6, shade=True),
                  width, 8, centre=(35.0, 11.5, 3.5))
        s.mapper.SetDensityWindow(0.0, 1.0)
        s.cam.ParallelProjectionOff()
        s.cam.SetViewAngle(6.0)
        s.cam.SetPosition(35.0, 11.5 - 150.0, 3.5)
        s.ren.ResetCameraClippingRange()
        ZOOM_LIGHTS[light](s)
        return s.render()

    whole, zoomed = render(64), render(16)
    assert zoomed[..., 3].max() > 0.5
    np.testing.assert_allclose(zoomed, whole[:, 24:40], atol=2e-3)


def test_image_is_linear_in_the_light_intensity():
    img_data = symmetric_volume()
    prop = step_property(threshold=0.3, opacity=0.3, unit=1.0, shade=True)
    s = Scene(img_data, prop, 48, 16)
    light = positional(s.ren, (s.centre[0] + 5.0, -20.0, 6.0), intensity=1.0)
    one = s.render()
    light.SetIntensity(2.5)
    more = s.render()
    np.testing.assert_allclose(more[..., :3], 2.5 * one[..., :3], rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(more[..., 3], one[..., 3])


@pytest.mark.parametrize(
    "light",
    [
        ("directional", (0.0, 1.0, 0.0)),
        ("positional", (10.0, -40.0, 6.0)),  # in front
        ("positional", (-30.0, 16.0, 6.0)),  # beside
        ("positional", (16.0, 16.0, 6.0)),  # inside
        ("positional", (20.0, 80.0, 6.0)),  # behind
    ],
)
def test_one_two_and_eight_threads_and_repeated_runs_give_the_same_bits(light):
    img_data = symmetric_volume()
    prop = step_property(threshold=0.3, opacity=0.3, unit=1.0, shade=True)
    s = Scene(img_data, prop, 48, 16)
    (positional if light[0] == "positional" else directional)(s.ren, light[1])
    s.mapper.SetNumberOfThreads(1)
    one = s.render()
    for threads in (2, 8, 8, 1, 2):
        s.mapper.SetNumberOfThreads(threads)
        assert np.array_equal(s.render(), one), threads
    assert one[..., 0].max() > 0.01


@pytest.mark.parametrize(
    "where, position",
    [("in front", (15.5, -60.0, 6.0)), ("beside", (-40.0, 15.5, 6.0)), ("behind", (15.5, 90.0, 6.0)),
     ("inside", (15.5, 15.5, 6.0))],
)
def test_light_anywhere_lights_the_side_facing_it(where, position):
    # A homogeneous block lit by a slit: the half of the block nearer the
    # light receives more light than the half away from it.
    a = np.full((12, 32, 32), 1.0, np.float32)
    prop = step_property(threshold=0.5, opacity=0.08, unit=1.0)
    s = Scene(volume_from_array(a), prop, 48, 12)
    positional(s.ren, position)
    img = s.render()
    assert np.isfinite(img).all() and img[..., 0].max() > 0.01
    row = img[6, :, 0]
    left, right = row[8:24].sum(), row[24:40].sum()
    if where == "beside":
        assert left > 1.2 * right
    if where in ("in front", "inside", "behind"):
        assert left == pytest.approx(right, rel=1e-3)
