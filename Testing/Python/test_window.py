"""Window tests (run under Xvfb): Render() shows exactly RenderToImage's
pixels, and with shadows and shading off the image is VTK's emission-absorption
compositing, held against vtkFixedPointVolumeRayCastMapper."""
import os

import numpy as np
import pytest
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

import slhelpers
from slitlight import scenes

pytestmark = pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")

# Windows stay alive until the process ends: destroying one offscreen window
# before making the next was seen to give the fixed-point mapper a wrong aspect.
_keep = []


def window_pixels(win):
    return scenes.window_rgb(win).astype(int)


def scene(width, height, azimuth, shade=True, mapper=None):
    image = scenes.phantom((64, 64, 56), (4.0, 4.0, 4.0))
    prop, fs = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, scattering=None, shade=shade, opacity_unit=4.0)
    ren, win = scenes.make_renderer(width, height)
    vol, m = slhelpers.volume_actor(image, prop, fs, mapper=mapper)
    ren.AddVolume(vol)
    scenes.look_at_volume(ren, image, azimuth=azimuth)
    _keep.append((ren, win, vol, m))
    return ren, win, vol, m


@pytest.mark.parametrize("azimuth, elevation", [(30.0, 0.0), (0.0, 35.0)])
def test_window_shows_the_headless_image(azimuth, elevation):
    ren, win, vol, m = scene(200, 150, azimuth)
    if elevation:
        ren.GetActiveCamera().Elevation(elevation)
        ren.GetActiveCamera().OrthogonalizeViewUp()
    head = scenes.to_rgb8(scenes.image_to_numpy(m.RenderToImage(ren, vol))).astype(int)
    assert head.max() > 100
    win.Render()
    px = window_pixels(win)
    assert px.shape == head.shape
    assert np.abs(px - head).max() == 0


def semi_transparent(prop):
    o = prop.GetScalarOpacity()
    o.RemoveAllPoints()
    o.AddPoint(700.0, 0.0)
    o.AddPoint(1300.0, 0.15)
    c = prop.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(700.0, 0.2, 0.3, 0.9)
    c.AddRGBPoint(1300.0, 1.0, 0.9, 0.6)


def inside_both(a, b, margin=2):
    """Pixels non-black in both images and at least `margin` pixels from either silhouette."""
    m = (a.sum(-1) > 0) & (b.sum(-1) > 0)
    for _ in range(margin):
        e = m.copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                e &= np.roll(np.roll(m, dy, 0), dx, 1)
        m = e
    return m


@pytest.mark.parametrize("azimuth", [0.0, 20.0])
def test_unshaded_unshadowed_image_matches_the_fixed_point_mapper(azimuth):
    # Same transfer functions, camera and sample distance; shadows and
    # shading off: both are emission-absorption compositing.
    ren, win, vol, m = scene(160, 160, azimuth, shade=False)
    semi_transparent(vol.GetProperty())
    m.ShadowsOff()
    m.SetTerminationThreshold(0.0)
    m.SetSampleDistance(1.0)
    ours = scenes.to_rgb8(scenes.image_to_numpy(m.RenderToImage(ren, vol))).astype(int)

    fren, fwin, fvol, fm = scene(160, 160, azimuth, shade=False, mapper=vtkFixedPointVolumeRayCastMapper())
    semi_transparent(fvol.GetProperty())
    fm.SetSampleDistance(1.0)
    fm.SetAutoAdjustSampleDistances(0)
    fm.SetImageSampleDistance(1.0)
    fwin.Render()
    theirs = window_pixels(fwin)
    assert ours.max() > 150 and theirs.max() > 150
    # Stated bounds (docs/model.md), in grey levels of 255: inside the
    # silhouette RMSE < 2 and mean difference < 1. At the silhouette the
    # fixed-point image is about half a pixel larger (its display helper
    # stretches the image so that texel centres land on the viewport's
    # edges), so the whole image is only held to RMSE < 8.
    inner = inside_both(ours, theirs)
    assert inner.sum() > 0.3 * inner.size
    d = (ours - theirs)[inner].astype(float)
    assert np.sqrt(np.mean(d ** 2)) < 2.0
    assert abs(d.mean()) < 1.0
    full = np.sqrt(np.mean((ours - theirs).astype(float) ** 2))
    assert full < 8.0
    # The comparison can fail: a shifted image does, and so does a mirrored
    # one where the view is not symmetric.
    wrongs = [np.roll(ours, 3, axis=1)] + ([ours[:, ::-1]] if azimuth else [])
    for wrong in wrongs:
        assert np.sqrt(np.mean((wrong - theirs)[inner].astype(float) ** 2)) > 2.0


@pytest.mark.parametrize(
    "azimuth, parallel, blend",
    [
        (0.0, True, "Composite"),
        (180.0, True, "Composite"),
        (0.0, False, "Composite"),
        (180.0, False, "Composite"),
        (0.0, False, "Additive"),
        (180.0, False, "Additive"),
    ],
)
def test_opaque_plane_through_the_volume_is_intermixed(azimuth, parallel, blend):
    # A semi-transparent cube cut by an opaque polygon at y = 11.5, seen from
    # the front and from the back. Where the polygon is, the window must show
    # the near half of the volume composited over the polygon; elsewhere the
    # whole volume. (Additive: the whole cube sums past opacity 1, its near
    # half does not.)
    from slhelpers import Scene, flat_plate, step_property, volume_from_array

    s = Scene(volume_from_array(np.ones((24, 24, 24), np.float32)), step_property(threshold=0.5, opacity=0.05), 64, 64)
    s.mapper.SetDensityWindow(0.0, 1.0)
    getattr(s.mapper, f"SetBlendModeTo{blend}")()
    if not parallel:
        s.cam.ParallelProjectionOff()
        s.cam.SetViewAngle(60.0)
        s.cam.SetPosition(s.centre[0], s.centre[1] - 50.0, s.centre[2])
    s.cam.Azimuth(azimuth)
    s.ren.ResetCameraClippingRange(s.vol.GetBounds())
    s.win.SetMultiSamples(0)  # polygon edges cover whole pixels or none
    # x from -4 to 12, z from 4 to 20 (edges off the pixel centres, which
    # lie on whole numbers): covers part of the cube.
    flat_plate(s.ren, (-4.25, 11.5, 4.25), (12.25, 11.5, 4.25), (-4.25, 11.5, 20.25))
    _keep.append(s)
    # The polygon alone, then with the volume.
    s.vol.VisibilityOff()
    s.win.Render()
    plate_only = window_pixels(s.win)
    s.vol.VisibilityOn()
    s.win.Render()
    both = window_pixels(s.win)
    full = s.render()  # headless: the whole volume
    # The near half only: crop at the polygon.
    s.mapper.CroppingOn()
    near = (-1.0, 11.5) if azimuth == 0.0 else (11.5, 24.0)
    s.mapper.SetCroppingRegionPlanes(-1.0, 24.0, near[0], near[1], -1.0, 24.0)
    s.mapper.SetCroppingRegionFlagsToSubVolume()
    half = s.render()
    covered = np.any(plate_only > 0, axis=-1)
    assert 0.05 * covered.size < covered.sum() < 0.6 * covered.size
    expected = np.where(
        covered[..., None],
        half[..., :3] + (1 - half[..., 3:]) * plate_only / 255.0,
        full[..., :3],
    )
    expected8 = np.clip(np.rint(expected * 255), 0, 255)
    diff = np.abs(both - expected8)
    assert diff.max() <= 2, diff.max()
    # The test can fail: without intermixing the polygon's pixels differ.
    s.mapper.CroppingOff()
    s.mapper.IntermixIntersectingGeometryOff()
    s.win.Render()
    assert np.abs(window_pixels(s.win) - expected8).max() > 10
