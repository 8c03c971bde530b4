"""Exact perspective: each row's rays fan out from the eye; the image lines up
with what VTK draws for the same camera, in every blend mode."""
import math
import os

import numpy as np
import pytest
from vtkmodules.vtkCommonCore import vtkCommand

from slhelpers import step_property, volume_from_array
from test_geometry import ball

import slhelpers
from slitlight import scenes

_keep = []


def voxel_scene(width=96, height=80):
    a = np.zeros((21, 21, 21), np.float32)
    a[13, 6, 15] = 1.0  # world (15, 6, 13)
    prop = step_property()
    prop.GetScalarOpacity().RemoveAllPoints()
    prop.GetScalarOpacity().AddPoint(0.0, 0.0)
    prop.GetScalarOpacity().AddPoint(1.0, 0.3)
    ren, win = scenes.make_renderer(width, height)
    vol, m = slhelpers.volume_actor(volume_from_array(a), prop)
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    return ren, vol, m


def perspective_camera(ren, focal, position, angle):
    """A perspective camera at `position` looking at `focal`, view-up +z."""
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*focal)
    cam.SetPosition(*position)
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.ParallelProjectionOff()
    cam.SetViewAngle(angle)
    return cam


def projected(ren, point, width, height):
    mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1.0, 1.0)
    p = mat.MultiplyPoint(tuple(point) + (1.0,))
    return (p[0] / p[3] + 1.0) * width / 2.0, (p[1] / p[3] + 1.0) * height / 2.0


def pixel_rays(ren, width, height):
    """Unit directions (height, width, 3) of the rays from the eye through the
    pixel centres, by unprojecting them through VTK's camera."""
    from vtkmodules.vtkCommonMath import vtkMatrix4x4

    inv = vtkMatrix4x4()
    vtkMatrix4x4.Invert(ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1.0, 1.0), inv)
    m = np.array([[inv.GetElement(r, c) for c in range(4)] for r in range(4)])
    jj, ii = np.indices((height, width))
    ndc = np.stack([(2 * ii + 1) / width - 1, (2 * jj + 1) / height - 1, np.zeros_like(ii, float), np.ones_like(ii, float)], -1)
    p = ndc @ m.T
    d = p[..., :3] / p[..., 3:] - np.array(ren.GetActiveCamera().GetPosition())
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


@pytest.mark.parametrize("blend", ["Composite", "MaximumIntensity", "Additive"])
@pytest.mark.parametrize(
    "azimuth, elevation, roll, angle", [(0, 0, 0, 30), (37, 0, 0, 40), (20, 30, 0, 30), (50, -20, 25, 50)]
)
def test_a_voxel_appears_where_the_perspective_camera_projects_it(azimuth, elevation, roll, angle, blend):
    ren, vol, m = voxel_scene()
    getattr(m, f"SetBlendModeTo{blend}")()
    cam = perspective_camera(ren, (10.0, 10.0, 10.0), (10.0, -30.0, 10.0), angle)
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    cam.Roll(roll)
    warnings = []
    m.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    w = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., 3]
    assert not warnings  # rendered in perspective, not the parallel fallback
    assert w.max() > 0.02
    jj, ii = np.indices(w.shape)
    x, y = projected(ren, (15.0, 6.0, 13.0), 96, 80)
    assert (w * ii).sum() / w.sum() + 0.5 == pytest.approx(x, abs=0.2)
    assert (w * jj).sum() / w.sum() + 0.5 == pytest.approx(y, abs=0.2)


def test_perspective_differs_from_parallel_as_the_camera_predicts():
    # A cube seen head-on: its near face looks larger than its far face in
    # perspective, so the silhouette is the near face's projection.
    a = np.ones((21, 21, 21), np.float32)
    ren, win = scenes.make_renderer(80, 80)
    vol, m = slhelpers.volume_actor(volume_from_array(a), step_property(threshold=0.5, opacity=0.05))
    m.SetSampleDistance(0.05)  # fine enough to catch rays that only graze an edge
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    perspective_camera(ren, (10.0, 10.0, 10.0), (10.0, -30.0, 10.0), 45.0)
    w = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., 3]
    cols = np.nonzero(w[40] > 1e-4)[0]
    x0, _ = projected(ren, (0.0, 0.0, 10.0), 80, 80)  # the near face's left edge
    x1, _ = projected(ren, (20.0, 0.0, 10.0), 80, 80)
    assert cols.min() + 0.5 == pytest.approx(x0, abs=1.0)
    assert cols.max() + 0.5 == pytest.approx(x1, abs=1.0)
    # Columns near the edge see through the side faces: more opacity than a
    # parallel view's constant-thickness columns would give there.
    assert w[40, 40] == pytest.approx(1 - 0.95 ** 20, rel=0.05)


@pytest.mark.parametrize("degrees", [20.0, 60.0])
def test_a_side_light_casts_its_shadow_where_the_geometry_puts_it_in_perspective(degrees):
    # An opaque block (x 20..28, y 30..32) before a plate (y 40..41), lit by a
    # directional light `degrees` off the view direction: within 45 degrees
    # one front-to-back pass carries the light, beyond it the light is swept
    # across the plane first. On the image's middle row the shadow's edges
    # are the projections of x = 19.5 + 8 tan and 28.5 + 10 tan on the plate.
    from test_physics import directional, edges

    a = np.zeros((12, 48, 64), np.float32)
    a[:, 30:33, 20:29] = 1.0
    a[:, 40:42, :] = 1.0
    ren, win = scenes.make_renderer(96, 16)
    vol, m = slhelpers.volume_actor(volume_from_array(a), step_property(threshold=0.5, opacity=1.0))
    m.SetSampleDistance(0.5)
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    perspective_camera(ren, (36.0, 24.0, 5.5), (36.0, -40.0, 5.5), 16.0)
    th = math.radians(degrees)
    directional(ren, (math.sin(th), math.cos(th), 0.0))
    warnings = []
    m.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    img = scenes.image_to_numpy(m.RenderToImage(ren, vol))
    assert not warnings
    row = img[8, :, 0]
    t = math.tan(th)
    # The plate is seen at its first samples, y = 40.
    x0, _ = projected(ren, (19.5 + 8 * t, 40.0, 5.5), 96, 16)
    x1, _ = projected(ren, (28.5 + 10 * t, 40.0, 5.5), 96, 16)
    xb, _ = projected(ren, (28.5, 30.0, 5.5), 96, 16)  # the block hides the plate left of this
    lit = row[int(x1) + 4]
    assert lit > 0.3
    start = int(math.ceil(xb))
    found = [start + e + 0.5 for e in edges(row[start:], lit, 0.0)]
    expected = ([x0] if x0 > xb + 1 else []) + [x1]  # the left edge may lie behind the block
    assert len(found) >= len(expected)
    for f, x in zip(found, expected):
        assert f == pytest.approx(x, abs=0.75)


@pytest.mark.parametrize("light", ["positional", "directional"])
def test_what_lies_behind_the_eye_casts_its_shadow(light):
    # The camera inside the volume (y = 10), an opaque block behind it (x 24..40,
    # y 4..6) and a plate before it (y 50..51), lit from behind the block. The
    # rows' samples start in front of the eye, but the light crosses the
    # whole volume: the block's shadow falls on the plate where the geometry
    # puts it. (It cast none: the light's grid started at the eye.)
    from test_physics import directional, positional

    def render(block):
        a = np.zeros((8, 64, 64), np.float32)
        a[:, 50:52, :] = 1.0
        if block:
            a[:, 4:7, 24:41] = 1.0
        ren, win = scenes.make_renderer(64, 8)
        vol, m = slhelpers.volume_actor(volume_from_array(a), step_property(threshold=0.5, opacity=1.0))
        ren.AddVolume(vol)
        _keep.append((ren, win, vol, m))
        perspective_camera(ren, (32.0, 50.0, 3.5), (32.0, 10.0, 3.5), 2 * math.degrees(math.atan(4.0 / 40.0)))
        ren.GetActiveCamera().SetClippingRange(0.1, 100.0)
        if light == "positional":
            positional(ren, (32.0, -200.0, 3.5))
        else:
            directional(ren, (0.0, 1.0, 0.0))
        return ren, scenes.image_to_numpy(m.RenderToImage(ren, vol))[4, :, 0]

    ren, row = render(True)
    _, lit = render(False)
    inside = slice(1, 63)  # (pixel 63's centre lies beyond the plate's last voxel, x = 63)
    assert (lit[inside] > 0.45).all()
    # The block's edges (x = 23.5 and 40.5, y 3.5..6.5) seen from the light on the plate (y = 49.5).
    scale = 1.0 if light == "directional" else 249.5 / 206.5
    x0, _ = projected(ren, (32.0 - 8.5 * scale, 49.5, 3.5), 64, 8)
    x1, _ = projected(ren, (32.0 + 8.5 * scale, 49.5, 3.5), 64, 8)
    i = np.arange(64) + 0.5
    assert (row[(i > x0 + 1.5) & (i < x1 - 1.5)] < 0.02).all()
    assert (row[inside][((i < x0 - 1.5) | (i > x1 + 1.5))[inside]] > 0.45).all()


@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")
@pytest.mark.parametrize(
    "parallel, azimuth, elevation, roll, blend, distance",
    [
        (True, 0, 0, 0, "Composite", 60.0),
        (True, 35, 25, 15, "Composite", 60.0),
        (False, 0, 0, 0, "Composite", 60.0),
        (False, 40, 0, 0, "Composite", 60.0),
        (False, 25, 30, 20, "Composite", 60.0),
        # A MIP's silhouette is the composite's: where the ray's maximum reaches the threshold.
        (True, 35, 25, 15, "MaximumIntensity", 60.0),
        (False, 40, 0, 0, "MaximumIntensity", 60.0),
        (False, 25, 30, 20, "MaximumIntensity", 32.0),  # close: strongly foreshortened
    ],
)
def test_volume_ball_and_sphere_actor_silhouettes_agree_within_a_pixel(
    parallel, azimuth, elevation, roll, blend, distance
):
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    from test_window import window_pixels

    centre, radius = (20.0, 20.0, 20.0), 12.0
    vol_img = volume_from_array(ball((41, 41, 41), (1, 1, 1), centre, radius, edge=2.0))
    ren, win = scenes.make_renderer(120, 100)
    win.SetMultiSamples(0)
    vol, m = slhelpers.volume_actor(vol_img, step_property(threshold=0.5, opacity=1.0))
    m.SetSampleDistance(0.25)
    m.SetTerminationThreshold(0.0)
    getattr(m, f"SetBlendModeTo{blend}")()
    ren.AddVolume(vol)
    sphere = vtkSphereSource()
    sphere.SetCenter(*centre)
    sphere.SetRadius(radius)
    sphere.SetThetaResolution(256)
    sphere.SetPhiResolution(256)
    pm = vtkPolyDataMapper()
    pm.SetInputConnection(sphere.GetOutputPort())
    actor = vtkActor()
    actor.SetMapper(pm)
    actor.GetProperty().LightingOff()
    ren.AddActor(actor)
    _keep.append((ren, win, vol, m, actor))
    cam = ren.GetActiveCamera()
    # The ball off the axis, where perspective stretches it.
    focal = (centre[0] + 9.0, centre[1], centre[2] - 6.0)
    cam.SetFocalPoint(*focal)
    cam.SetPosition(focal[0], focal[1] - distance, focal[2])
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.SetViewAngle(50.0)
    cam.SetParallelProjection(1 if parallel else 0)
    cam.SetParallelScale(25.0)
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    cam.Roll(roll)
    ren.ResetCameraClippingRange()
    vol.VisibilityOff()
    win.Render()
    actor_mask = window_pixels(win).sum(-1) > 0
    vol_mask = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., 3] > 0.5

    def dilate(mask):
        d = mask.copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                d |= np.roll(np.roll(mask, dy, 0), dx, 1)
        return d

    assert actor_mask.sum() > 500 and vol_mask.sum() > 500
    assert not (vol_mask & ~dilate(actor_mask)).any()
    assert not (actor_mask & ~dilate(vol_mask)).any()


def slab_scene(prop, blend, width=64, height=48):
    """A slab x, z in [0, 60], y in [0, 10] whose density rises along x and z
    (0.2 + 0.3 x / 60 + 0.3 z / 60), seen along +y from 30 units in front with a
    50-degree view angle: every pixel's ray crosses both faces y = 0 and y = 10."""
    z, y, x = np.meshgrid(np.arange(61.0), np.arange(11.0), np.arange(61.0), indexing="ij")
    ren, win = scenes.make_renderer(width, height)
    vol, m = slhelpers.volume_actor(volume_from_array((0.2 + 0.3 * x / 60 + 0.3 * z / 60).astype(np.float32)), prop)
    m.SetDensityWindow(0.0, 1.0)
    m.SetSampleDistance(0.05)
    m.SetTerminationThreshold(0.0)
    getattr(m, f"SetBlendModeTo{blend}")()
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    perspective_camera(ren, (30.0, 0.0, 30.0), (30.0, -30.0, 30.0), 50.0)
    eye = np.array([30.0, -30.0, 30.0])
    r = pixel_rays(ren, width, height)
    p0 = eye + (30.0 / r[..., 1])[..., None] * r  # where each ray enters (y = 0) and leaves (y = 10)
    p1 = eye + (40.0 / r[..., 1])[..., None] * r
    assert p1[..., [0, 2]].min() > 0.0 and p1[..., [0, 2]].max() < 60.0
    warnings = []
    m.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    img = scenes.image_to_numpy(m.RenderToImage(ren, vol))
    assert not warnings  # rendered in perspective, not the parallel fallback
    return img, p0, p1


@pytest.mark.parametrize("mode", ["Maximum", "Minimum", "Average"])
def test_projections_in_perspective_take_each_rays_own_densities(mode):
    # Opacity 0.5 d, red d: alpha = 0.5 x the ray's statistic. Along a ray
    # the density is linear: its maximum and minimum lie at the faces, its
    # mean at the midpoint. The parallel view at the focal plane (y = 0) is
    # off by up to 0.013 (mean) and 0.027 (maximum, minimum) in alpha.
    from test_dropin import linear_property

    img, p0, p1 = slab_scene(linear_property(), f"{mode}Intensity")

    def density(p):
        return 0.2 + 0.3 * p[..., 0] / 60 + 0.3 * p[..., 2] / 60

    d0, d1 = density(p0), density(p1)
    stat = {"Maximum": np.maximum(d0, d1), "Minimum": np.minimum(d0, d1), "Average": (d0 + d1) / 2}[mode]
    np.testing.assert_allclose(img[..., 3], 0.5 * stat, atol=1e-3)
    np.testing.assert_allclose(img[..., 0], 0.5 * stat * stat, atol=1e-3)


def test_additive_in_perspective_grows_with_each_rays_path_length():
    # A constant opacity 0.01 per unit: the additive sum is the ray's path
    # length through the slab times -ln(0.99), and the path is 10 / cos of the
    # ray's angle to the view direction: 26 % more at the corners than at the
    # centre, where a parallel view would be the same everywhere. (About 200
    # samples a ray: one more or less is 0.5 %.)
    img, p0, p1 = slab_scene(step_property(threshold=0.1, opacity=0.01), "Additive")
    path = np.linalg.norm(p1 - p0, axis=-1)
    assert path.max() / path.min() > 1.25
    np.testing.assert_allclose(img[..., 3], -math.log(0.99) * path, rtol=1e-2)
    np.testing.assert_allclose(img[..., 0], img[..., 3], rtol=1e-5)  # white: the sum of opacity x colour


@pytest.mark.parametrize("light", ["headlight", "dir45", "side", "behind"])
@pytest.mark.parametrize("specular", [0.0, 0.4])
def test_the_fast_perspective_rows_equal_the_per_sample_reference(light, specular):
    # Perspective composite rows take a fast path (SlitLightFan.h: view rays, then the
    # light reaching what they see, then shading); DoublePrecision takes the generic rows
    # that set up every sample on its own, in double. Same model: the images agree.
    from test_physics import directional
    from test_vtk_behaviours import blobs, prop

    image = blobs()
    p = prop(shade=True, max_opacity=0.6, material=(0.1, 0.8, specular, 20.0))
    ren, win = scenes.make_renderer(120, 100)
    vol, m = slhelpers.volume_actor(image, p)
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    perspective_camera(ren, (23.5, 19.5, 17.5), (45.0, -40.0, 35.0), 35.0)
    if light == "dir45":
        directional(ren, (-0.7, 0.7, 0.1))
    elif light != "headlight":
        from vtkmodules.vtkRenderingCore import vtkLight

        l = vtkLight()
        l.SetLightTypeToSceneLight()
        l.SetPositional(1)
        l.SetConeAngle(180.0)
        l.SetPosition(*((90.0, 19.5, 17.5) if light == "side" else (10.0, 90.0, 20.0)))
        l.SetFocalPoint(23.5, 19.5, 17.5)
        ren.AddLight(l)
    fast = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., :3].astype(float).copy()
    m.SetDoublePrecision(1)
    ref = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., :3].astype(float)
    assert ref.max() > (0.01 if light == "behind" else 0.2)  # (behind: the ambient and the rims)
    rms = float(np.sqrt(np.mean((fast - ref) ** 2)))
    assert rms < 2e-3, rms
