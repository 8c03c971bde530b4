"""Views a drop-in VTK volume mapper must handle: viewports that are part of
the window, resized windows, any camera (roll, zoom, pan, straight along the
slice axis), the vtkVolume's transform and the input's origin, spacing and
direction. Each check is analytic: a single bright voxel (or a ball) must
appear where VTK's own camera matrix projects its world point."""
import math
import os

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonMath import vtkMatrix3x3, vtkMatrix4x4
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkRenderingCore import vtkLight, vtkRenderer

from slhelpers import flat_plate, step_property, volume_from_array
from test_dropin import linear_property  # opacity and colour linear in the density: a voxel is a smooth blob
from test_window import window_pixels

import slhelpers
from slitlight import scenes

needs_display = pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")

# Every renderer and window lives until the process ends: destroying one
# offscreen window before making the next was seen to break things.
_keep = []

#: The bright voxel's index in a 21^3 volume: off every symmetry axis.
VOXEL = (15, 6, 13)
DIMS = (21, 21, 21)


def voxel_image(index=VOXEL, dims=DIMS, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0)):
    a = np.zeros(dims[::-1], np.float32)
    a[index[2], index[1], index[0]] = 1.0
    return volume_from_array(a, spacing=spacing, origin=origin)


def ball_image(n=33, centre=(16.0, 16.0, 16.0), radius=10.0):
    z, y, x = np.indices((n, n, n)).astype(np.float64)
    r = np.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2)
    return volume_from_array(np.clip(radius - r + 0.5, 0.0, 1.0).astype(np.float32))


def make_scene(image, prop, width, height, scale=14.0):
    ren, win = scenes.make_renderer(width, height)
    vol, m = slhelpers.volume_actor(image, prop)
    ren.AddVolume(vol)
    cam = scenes.look_at_volume(ren, image)
    cam.SetParallelScale(scale)
    m.SetTerminationThreshold(0.0)
    _keep.append((ren, win, vol, m))
    return ren, win, vol, m, cam


def headless(m, ren, vol):
    out = m.RenderToImage(ren, vol)
    assert out is not None
    img = scenes.image_to_numpy(out)
    assert np.isfinite(img).all()
    return img


def centroid(img):
    """Opacity-weighted centre of the image in display coordinates (pixel i's centre at i + 0.5)."""
    w = img[..., 3].astype(np.float64)
    assert w.max() > 0.02, "nothing rendered"
    jj, ii = np.indices(w.shape)
    return (w * ii).sum() / w.sum() + 0.5, (w * jj).sum() / w.sum() + 0.5


def projected(ren, world, width, height):
    """Where VTK's camera puts a world point, in display coordinates of a width x height image."""
    mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1.0, 1.0)
    p = mat.MultiplyPoint(tuple(world) + (1.0,))
    return (p[0] / p[3] + 1.0) * width / 2.0, (p[1] / p[3] + 1.0) * height / 2.0


def physical_point(image, index=VOXEL):
    """The image's physical point of a voxel index (origin, spacing, direction)."""
    out = [0.0, 0.0, 0.0]
    image.TransformIndexToPhysicalPoint(*index, out)
    return out


def world_point(vol, physical):
    """world = volume matrix x physical point."""
    p = vol.GetMatrix().MultiplyPoint(tuple(physical) + (1.0,))
    return [p[0] / p[3], p[1] / p[3], p[2] / p[3]]


def assert_voxel_where_vtk_projects(img, ren, world, tol):
    h, w = img.shape[:2]
    x, y = projected(ren, world, w, h)
    # the prediction must lie well inside the image, or the check means little
    assert 2 < x < w - 2 and 2 < y < h - 2, (x, y)
    ci, cj = centroid(img)
    assert (ci, cj) == (pytest.approx(x, abs=tol), pytest.approx(y, abs=tol)), ((ci, cj), (x, y))


# Tolerances (pixels): the direct path interpolates the voxel once (test_geometry
# holds it to 0.15), the resliced path resamples it once more.
DIRECT_TOL = 0.15
RESLICED_TOL = 0.3


def check_voxel(image, direct, scale=14.0, camera=None, transform=None, aim=False):
    """Renders `image`'s bright voxel after `camera(cam)` and `transform(vol)`,
    the camera aimed at the voxel if `aim`; checks the path taken and that the
    voxel is where VTK projects its world point."""
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), 96, 80, scale=scale)
    if camera:
        camera(cam)
    if transform:
        transform(vol)
    world = world_point(vol, physical_point(image))
    if aim:  # keep the voxel in view however far the data moved
        cam.SetFocalPoint(*world)
        cam.SetPosition(world[0], world[1] - 100.0, world[2])
    img = headless(m, ren, vol)
    assert m.GetLastRenderWasDirect() == direct
    assert_voxel_where_vtk_projects(img, ren, world, DIRECT_TOL if direct else RESLICED_TOL)


def to_8bit(rgba):
    """What Render() draws of a headless image: clamped, times 255 in float,
    rounded half away from zero (std::lround). scenes.to_rgb8 rounds half to
    even and differs by one where a value is exactly k + 0.5 (0.7f * 255)."""
    v = np.clip(rgba[..., :3], 0.0, 1.0).astype(np.float32) * np.float32(255.0)
    return np.floor(v.astype(np.float64) + 0.5).astype(int)


# ---------------------------------------------------------------- viewports

OTHER_BACKGROUND = (0.2, 0.4, 0.6)


def viewport_scene(width, height, viewport):
    """A ball bigger than the viewport's view, in a renderer that covers only
    `viewport` of the window; a second renderer with a coloured background
    covers the whole window beneath it."""
    image = ball_image(radius=14.0)
    ren, win, vol, m, cam = make_scene(image, step_property(threshold=0.5, opacity=0.6), width, height, scale=10.0)
    ren.SetViewport(*viewport)
    # Both on layer 0, the full-window one drawn first: the viewport's
    # renderer clears its own rectangle, as VTK's renderers do.
    under = vtkRenderer()
    under.SetBackground(*OTHER_BACKGROUND)
    win.RemoveRenderer(ren)
    win.AddRenderer(under)
    win.AddRenderer(ren)
    win.SetMultiSamples(0)
    _keep.append(under)
    return ren, win, vol, m


VIEWPORTS = [
    pytest.param(160, 96, (0.5, 0.0, 1.0, 1.0), id="right-half"),
    pytest.param(150, 100, (0.2, 0.1, 0.8, 0.7), id="inner"),
    # Odd sizes, where VTK's rounding of the viewport's corners
    # (vtkViewport::GetSize: the rounded upper corner minus the rounded lower
    # one) differs from rounding window size x viewport extent: 161 wide
    # with x 0.5-1 is 80 columns, not 81; 97x81 with (0.3, 0.2, 0.9, 0.7) is
    # 58x41, not 58x40 (the mapper had it so until 177d8ae).
    pytest.param(161, 96, (0.5, 0.0, 1.0, 1.0), id="right-half-odd-width"),
    pytest.param(97, 81, (0.3, 0.2, 0.9, 0.7), id="inner-odd"),
]


@pytest.mark.parametrize("width, height, viewport", VIEWPORTS)
def test_headless_image_has_the_viewport_size(width, height, viewport):
    ren, win, vol, m = viewport_scene(width, height, viewport)
    img = headless(m, ren, vol)
    assert img.shape[:2] == tuple(ren.GetSize())[::-1]


@pytest.mark.parametrize("width, height, viewport", VIEWPORTS)
def test_voxel_in_a_viewport_lands_where_vtk_projects_it(width, height, viewport):
    # The camera's aspect is the viewport's, not the window's.
    image = voxel_image()
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), width, height)
    ren.SetViewport(*viewport)
    img = headless(m, ren, vol)
    assert m.GetLastRenderWasDirect()
    assert img.shape[:2] == tuple(ren.GetSize())[::-1]
    assert_voxel_where_vtk_projects(img, ren, physical_point(image), DIRECT_TOL)


def check_window_shows_the_viewport(width, height, viewport):
    ren, win, vol, m = viewport_scene(width, height, viewport)
    win.Render()
    px = window_pixels(win)
    # after the window's render, so that both see the headlight VTK adds
    head = to_8bit(headless(m, ren, vol))
    assert head.max() > 100
    assert px.shape[:2] == (height, width)
    (x0, y0), (w, h) = ren.GetOrigin(), ren.GetSize()
    inside = np.zeros((height, width), bool)
    inside[y0:y0 + h, x0:x0 + w] = True
    # Outside the viewport: exactly the other renderer's background, although
    # the ball extends past the viewport's edges.
    assert (head[:, 0].max() > 100) or (head[0, :].max() > 100)
    background = np.rint(np.array(OTHER_BACKGROUND) * 255).astype(int)
    assert np.abs(px[~inside] - background).max() <= 1
    # Inside: exactly the headless image, 8-bit.
    assert head.shape[:2] == (h, w)
    assert np.abs(px[y0:y0 + h, x0:x0 + w] - head).max() == 0


@needs_display
@pytest.mark.parametrize("width, height, viewport", VIEWPORTS)
def test_window_shows_the_headless_image_in_the_viewport(width, height, viewport):
    check_window_shows_the_viewport(width, height, viewport)


def check_window_voxel_in_viewport(width, height, viewport):
    # The voxel in the window's pixels, inside the viewport, where VTK's
    # camera projects it for the viewport's size (ren.GetSize()).
    image = voxel_image(index=(4, 6, 15))
    ren, win, vol, m, cam = make_scene(image, linear_property(0.9), width, height, scale=12.0)
    ren.SetViewport(*viewport)
    win.SetMultiSamples(0)
    win.Render()
    (x0, y0), (w, h) = ren.GetOrigin(), ren.GetSize()
    px = window_pixels(win)[y0:y0 + h, x0:x0 + w]
    alpha = np.zeros((h, w, 4))
    alpha[..., 3] = px[..., 0] / 255.0  # white voxel over black
    assert_voxel_where_vtk_projects(alpha, ren, physical_point(image, (4, 6, 15)), DIRECT_TOL)


@needs_display
@pytest.mark.parametrize("width, height, viewport", VIEWPORTS)
def test_window_voxel_in_a_viewport_lands_where_vtk_projects_it(width, height, viewport):
    check_window_voxel_in_viewport(width, height, viewport)


@needs_display
@pytest.mark.parametrize("width, height, viewport", VIEWPORTS)
def test_opaque_plate_in_front_hides_the_volume_in_a_viewport(width, height, viewport):
    # Intermixing reads the viewport's depth buffer: an opaque plate in front
    # of the left part of a cube shows as the plate alone; elsewhere the
    # window shows the headless image.
    image = volume_from_array(np.ones((24, 24, 24), np.float32))
    ren, win, vol, m, cam = make_scene(image, step_property(threshold=0.5, opacity=0.3), width, height, scale=14.0)
    m.SetDensityWindow(0.0, 1.0)
    ren.SetViewport(*viewport)
    win.SetMultiSamples(0)
    # A plate at y = -3, in front of the cube (y from 0 to 23), x < 8.3.
    actor = flat_plate(ren, (-20.0, -3.0, -20.0), (8.3, -3.0, -20.0), (-20.0, -3.0, 40.0))
    _keep.append(actor)
    (x0, y0), (w, h) = ren.GetOrigin(), ren.GetSize()
    vol.VisibilityOff()
    win.Render()
    plate_only = window_pixels(win)[y0:y0 + h, x0:x0 + w]
    vol.VisibilityOn()
    win.Render()
    both = window_pixels(win)[y0:y0 + h, x0:x0 + w]
    full = to_8bit(headless(m, ren, vol))
    covered = np.any(plate_only > 0, axis=-1)
    assert 0.1 * covered.size < covered.sum() < 0.7 * covered.size
    assert (full[covered].max() > 100) and (full[~covered].max() > 100)
    assert np.abs(both[covered] - plate_only[covered]).max() <= 1
    assert np.abs(both[~covered] - full[~covered]).max() == 0


@needs_display
def test_one_volume_in_two_viewports():
    # The same vtkVolume (one mapper) in two renderers side by side, seen
    # from two tilted cameras: each viewport shows its own camera's image.
    image = ball_image(radius=9.0)
    a = vtk_to_numpy(image.GetPointData().GetScalars())
    a.reshape(33, 33, 33)[:, :, :16] *= 0.5  # not symmetric, so that a wrong view shows
    ren, win, vol, m, cam = make_scene(image, step_property(threshold=0.3, opacity=0.4), 160, 80, scale=12.0)
    win.SetMultiSamples(0)
    ren.SetViewport(0.0, 0.0, 0.5, 1.0)
    cam.Elevation(40.0)
    cam.OrthogonalizeViewUp()
    other = vtkRenderer()
    other.SetViewport(0.5, 0.0, 1.0, 1.0)
    other.AddVolume(vol)
    win.AddRenderer(other)
    _keep.append(other)
    cam2 = scenes.look_at_volume(other, image, azimuth=70.0, elevation=-25.0)
    cam2.SetParallelScale(12.0)
    win.Render()
    px = window_pixels(win)
    left = to_8bit(headless(m, ren, vol))
    right = to_8bit(headless(m, other, vol))
    assert left.shape == right.shape == (80, 80, 3)
    assert np.abs(left - right).max() > 50  # two different views
    assert np.abs(px[:, :80] - left).max() == 0
    assert np.abs(px[:, 80:] - right).max() == 0


# ---------------------------------------------------------------- resizing

def test_resized_window_gives_an_image_of_the_new_size():
    image = voxel_image()
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), 96, 80)
    world = physical_point(image)
    for size in [(96, 80), (64, 120), (131, 57), (96, 80)]:
        win.SetSize(*size)
        img = headless(m, ren, vol)
        assert img.shape[:2] == size[::-1]
        assert_voxel_where_vtk_projects(img, ren, world, DIRECT_TOL)


@needs_display
def test_resized_window_shows_the_headless_image():
    image = ball_image()
    ren, win, vol, m, cam = make_scene(image, step_property(threshold=0.5, opacity=0.4), 120, 90, scale=14.0)
    win.SetMultiSamples(0)
    for size in [(120, 90), (80, 130), (150, 70)]:
        win.SetSize(*size)
        win.Render()
        px = window_pixels(win)
        head = to_8bit(headless(m, ren, vol))
        assert px.shape[:2] == size[::-1] == head.shape[:2]
        assert head.max() > 100
        assert np.abs(px - head).max() == 0


# ---------------------------------------------------------------- cameras

def roll(cam):
    cam.Roll(30.0)


def roll_and_azimuth(cam):
    cam.Azimuth(40.0)
    cam.Roll(-55.0)


def zoom(cam):
    cam.Zoom(1.6)


def parallel_scale(cam):
    cam.SetParallelScale(9.0)


def pan(cam):
    move_camera(cam, (3.5, 1.25, -2.75))


def pan_rolled(cam):
    cam.Roll(30.0)
    move_camera(cam, (2.25, 0.0, 3.5))


def along_z_down(cam):
    # Looking straight down the slice axis: view direction -z, view-up +y.
    look_along(cam, (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))


def along_z_up(cam):
    # From below, with another view-up.
    look_along(cam, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))


def move_camera(cam, shift):
    f, p = cam.GetFocalPoint(), cam.GetPosition()
    cam.SetFocalPoint(*(a + s for a, s in zip(f, shift)))
    cam.SetPosition(*(a + s for a, s in zip(p, shift)))


def look_along(cam, dop, up):
    f, d = cam.GetFocalPoint(), cam.GetDistance()
    cam.SetPosition(*(a - d * v for a, v in zip(f, dop)))
    cam.SetViewUp(*up)
    cam.OrthogonalizeViewUp()


CAMERAS = [
    # (camera change, direct path expected)
    pytest.param(roll, False, id="roll"),
    pytest.param(roll_and_azimuth, False, id="roll-azimuth"),
    pytest.param(zoom, True, id="zoom"),
    pytest.param(parallel_scale, True, id="parallel-scale"),
    pytest.param(pan, True, id="pan"),
    pytest.param(pan_rolled, False, id="pan-rolled"),
    pytest.param(along_z_down, False, id="along-z-down"),
    pytest.param(along_z_up, False, id="along-z-up"),
]


@pytest.mark.parametrize("change, direct", CAMERAS)
def test_voxel_lands_where_the_camera_projects_it(change, direct):
    check_voxel(voxel_image(), direct, camera=change)


def perspective(cam):
    cam.ParallelProjectionOff()
    cam.SetViewAngle(30.0)
    cam.SetPosition(*(f - 60.0 * v for f, v in zip(cam.GetFocalPoint(), cam.GetDirectionOfProjection())))


@pytest.mark.parametrize("change, direct", [
    pytest.param(lambda c: c.SetWindowCenter(0.3, -0.2), True, id="window-centre"),
    pytest.param(lambda c: c.SetViewShear(0.2, 0.1, 1.0), False, id="view-shear"),
    pytest.param(lambda c: (perspective(c), c.SetWindowCenter(0.3, -0.2)), True, id="perspective-window-centre"),
])
def test_voxel_with_an_off_axis_projection(change, direct):
    # Off-axis projections (tiled displays, stereo): VTK's projection matrix
    # has them, so the voxel must follow.
    check_voxel(voxel_image(), direct, camera=change)


@pytest.mark.parametrize("change, direct", CAMERAS)
def test_ball_has_the_projected_size(change, direct):
    # A ball of radius 6 covers pi (6 / pixel size)^2 pixels wherever it is
    # seen from; zooms and parallel scales change the pixel size.
    image = ball_image(radius=6.0)
    ren, win, vol, m, cam = make_scene(image, step_property(threshold=0.5, opacity=1.0), 96, 80)
    change(cam)
    img = headless(m, ren, vol)
    assert m.GetLastRenderWasDirect() == direct
    pixel = 2.0 * cam.GetParallelScale() / img.shape[0]
    area = (img[..., 3] > 0.5).sum()
    assert area == pytest.approx(math.pi * (6.0 / pixel) ** 2, rel=0.04)
    ci, cj = centroid(np.where(img > 0.5, 1.0, 0.0))
    x, y = projected(ren, (16.0, 16.0, 16.0), img.shape[1], img.shape[0])
    assert (ci, cj) == (pytest.approx(x, abs=0.3), pytest.approx(y, abs=0.3))


# ---------------------------------------------------------------- the vtkVolume's transform

def user_matrix(vol):
    # A rotation about (1, 1, 1) by 50 degrees, then a shift.
    t = vtkTransform()
    t.Translate(2.0, -3.0, 1.5)
    t.RotateWXYZ(50.0, 1.0, 1.0, 1.0)
    m = vtkMatrix4x4()
    m.DeepCopy(t.GetMatrix())
    vol.SetUserMatrix(m)


def user_matrix_about_z(vol):
    m = vtkMatrix4x4()
    c, s = math.cos(math.radians(25.0)), math.sin(math.radians(25.0))
    for r, row in enumerate([(c, -s, 0, 4.0), (s, c, 0, -2.0), (0, 0, 1, 1.5), (0, 0, 0, 1)]):
        for k, v in enumerate(row):
            m.SetElement(r, k, v)
    vol.SetUserMatrix(m)


VOLUME_TRANSFORMS = [
    pytest.param(lambda v: v.SetPosition(3.5, -2.0, 2.25), True, id="position"),
    pytest.param(lambda v: v.RotateZ(35.0), True, id="rotate-z"),
    pytest.param(lambda v: (v.SetOrigin(10.0, 10.0, 10.0), v.RotateZ(-70.0)), True, id="rotate-z-about-origin"),
    pytest.param(lambda v: v.SetOrientation(20.0, 0.0, 0.0), False, id="orientation-x"),
    pytest.param(lambda v: v.SetOrientation(15.0, -25.0, 40.0), False, id="orientation-xyz"),
    pytest.param(lambda v: v.SetScale(0.8, 0.8, 0.8), True, id="scale"),
    pytest.param(lambda v: v.SetScale(0.9, 0.6, 0.75), True, id="scale-anisotropic"),
    pytest.param(lambda v: (v.SetScale(-1.0, 1.0, 1.0), v.SetPosition(20.0, 0.0, 0.0)), True, id="mirror-x"),
    pytest.param(lambda v: (v.SetScale(1.0, 1.0, -1.0), v.SetPosition(0.0, 0.0, 20.0)), True, id="mirror-z"),
    pytest.param(user_matrix_about_z, True, id="user-matrix-z"),
    pytest.param(user_matrix, False, id="user-matrix"),
    pytest.param(lambda v: (v.SetPosition(1.0, 2.0, -1.5), v.SetScale(0.9, 0.7, 0.8), v.RotateZ(20.0),
                            user_matrix(v)), False, id="all"),
]


@pytest.mark.parametrize("transform, direct", VOLUME_TRANSFORMS)
def test_voxel_follows_the_volume_matrix(transform, direct):
    check_voxel(voxel_image(), direct, scale=18.0, transform=transform)


def test_voxel_follows_a_modified_user_matrix():
    # Editing the user matrix in place (no new SetUserMatrix) must move the voxel.
    image = voxel_image()
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), 96, 80, scale=18.0)
    mat = vtkMatrix4x4()
    vol.SetUserMatrix(mat)
    headless(m, ren, vol)
    mat.SetElement(0, 3, 4.0)
    mat.SetElement(2, 3, -3.0)
    img = headless(m, ren, vol)
    assert_voxel_where_vtk_projects(img, ren, world_point(vol, physical_point(image)), DIRECT_TOL)


# ---------------------------------------------------------------- the input's geometry

def direction(rows):
    m = vtkMatrix3x3()
    for r, row in enumerate(rows):
        for k, v in enumerate(row):
            m.SetElement(r, k, v)
    return m


def rotation_z(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [(c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)]


def rotation_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [(1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c)]


INPUTS = [
    pytest.param(dict(origin=(-7.5, 3.25, 11.0)), None, True, id="origin"),
    pytest.param(dict(spacing=(0.7, 0.7, 0.7)), None, True, id="spacing"),
    pytest.param(dict(spacing=(0.6, 0.9, 1.3)), None, True, id="spacing-anisotropic"),
    pytest.param(dict(origin=(2.0, -1.0, 3.0), spacing=(0.8, 0.8, 1.2)), rotation_z(30.0), True,
                 id="direction-z"),
    pytest.param(dict(origin=(2.0, -1.0, 3.0)), rotation_x(25.0), False, id="direction-x"),
    pytest.param(dict(), [(-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)], True, id="direction-flip-x"),
    pytest.param(dict(), [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0)], True, id="direction-flip-z"),
    pytest.param(dict(spacing=(0.8, 1.0, 1.1)), [(0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], False,
                 id="direction-permutation"),
]


@pytest.mark.parametrize("geometry, rows, direct", INPUTS)
def test_voxel_follows_the_input_geometry(geometry, rows, direct):
    image = voxel_image(**geometry)
    if rows is not None:
        image.SetDirectionMatrix(direction(rows))
    check_voxel(image, direct, scale=18.0, aim=True)


def test_changing_the_direction_matrix_moves_the_voxel():
    # The same input, re-rendered after its direction changes (same orientation of the camera).
    image = voxel_image()
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), 96, 80, scale=18.0)
    cam.Elevation(30.0)
    cam.OrthogonalizeViewUp()
    headless(m, ren, vol)
    image.SetDirectionMatrix(direction(rotation_z(40.0)))
    img = headless(m, ren, vol)
    assert not m.GetLastRenderWasDirect()
    assert_voxel_where_vtk_projects(img, ren, physical_point(image), RESLICED_TOL)


# ---------------------------------------------------------------- the resliced volume's cache

def tilted_scene():
    image = voxel_image()
    ren, win, vol, m, cam = make_scene(image, linear_property(0.3), 96, 80)
    cam.Elevation(35.0)
    cam.Azimuth(20.0)
    cam.OrthogonalizeViewUp()
    return image, ren, win, vol, m, cam


def test_cached_reslice_renders_the_same_image_twice():
    image, ren, win, vol, m, cam = tilted_scene()
    first = headless(m, ren, vol)
    assert not m.GetLastRenderWasDirect()
    second = headless(m, ren, vol)
    assert not m.GetLastRenderWasDirect()
    assert np.array_equal(first, second)
    assert_voxel_where_vtk_projects(second, ren, physical_point(image), RESLICED_TOL)


def test_cached_reslice_is_redone_for_another_orientation_and_back():
    image, ren, win, vol, m, cam = tilted_scene()
    first = headless(m, ren, vol)
    cam.Elevation(-60.0)
    cam.OrthogonalizeViewUp()
    other = headless(m, ren, vol)
    assert not m.GetLastRenderWasDirect()
    assert_voxel_where_vtk_projects(other, ren, physical_point(image), RESLICED_TOL)
    assert np.abs(other - first).max() > 0.05
    cam.Elevation(60.0)
    cam.OrthogonalizeViewUp()
    back = headless(m, ren, vol)
    np.testing.assert_allclose(back, first, atol=1e-6)


def test_cached_reslice_pans_like_a_fresh_mapper():
    # A pan reuses the resliced volume; the image must be the one a mapper
    # without a cache renders, and the voxel where VTK projects it.
    image, ren, win, vol, m, cam = tilted_scene()
    headless(m, ren, vol)
    right = np.cross(cam.GetDirectionOfProjection(), cam.GetViewUp())
    up = np.array(cam.GetViewUp())
    for shift in [2.5 * right + 1.75 * up, -4.25 * right - 3.0 * up, 1.5 * np.array(cam.GetDirectionOfProjection())]:
        move_camera(cam, shift)
        panned = headless(m, ren, vol)
        assert not m.GetLastRenderWasDirect()
        assert_voxel_where_vtk_projects(panned, ren, physical_point(image), RESLICED_TOL)
        fresh_ren, _, fresh_vol, fresh_m, fresh_cam = make_scene(image, linear_property(0.3), 96, 80)
        fresh_cam.DeepCopy(cam)
        fresh = headless(fresh_m, fresh_ren, fresh_vol)
        np.testing.assert_allclose(panned, fresh, atol=1e-6)


def test_cached_reslice_follows_the_data_and_the_volume():
    # Same camera orientation, but the data or the volume's matrix change:
    # the cache must not show the old volume.
    image, ren, win, vol, m, cam = tilted_scene()
    headless(m, ren, vol)
    # new data: the voxel moves to another index
    a = vtk_to_numpy(image.GetPointData().GetScalars())
    a[:] = 0.0
    moved = (5, 12, 9)
    a[moved[0] + DIMS[0] * (moved[1] + DIMS[1] * moved[2])] = 1.0
    image.GetPointData().GetScalars().Modified()
    img = headless(m, ren, vol)
    assert_voxel_where_vtk_projects(img, ren, physical_point(image, moved), RESLICED_TOL)
    # the volume moves
    vol.SetPosition(2.0, -1.0, 3.0)
    img = headless(m, ren, vol)
    assert_voxel_where_vtk_projects(img, ren, world_point(vol, physical_point(image, moved)), RESLICED_TOL)


def test_pans_and_zooms_reuse_the_resliced_volume():
    # Reslicing a 128x128x113 volume costs ten times a 32x32 render: a pan or
    # zoom that reuses it takes far less than the frame that resliced. (Until
    # cb5766b the cache compared the camera frame's axes bitwise; they move by
    # rounding (~1e-14) with every pan or zoom, so each of those resliced:
    # 0.074-0.084 s a frame, as the first tilted one, against 0.004 cached.)
    image = scenes.phantom((128, 128, 113), (2.0, 2.0, 2.0))
    prop, _ = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, shade=False)
    ren, win = scenes.make_renderer(32, 32)
    vol, m = slhelpers.volume_actor(image, prop)
    ren.AddVolume(vol)
    m.SetNumberOfThreads(1)
    _keep.append((ren, win, vol, m))
    cam = scenes.look_at_volume(ren, image)

    def seconds():
        assert m.RenderToImage(ren, vol) is not None
        return m.GetLastRenderTime()

    seconds()  # the input normalized once
    cam.Elevation(35.0)
    cam.Azimuth(20.0)
    cam.OrthogonalizeViewUp()
    resliced = seconds()
    cached = np.median([seconds() for _ in range(3)])
    assert not m.GetLastRenderWasDirect()
    assert resliced > 4 * cached  # the measurement can tell the two apart
    right = np.cross(cam.GetDirectionOfProjection(), cam.GetViewUp())
    up = np.array(cam.GetViewUp())
    moved = []
    for shift in [2.5 * right + 1.75 * up, -4.25 * right - 3.0 * up, 10.0 * right]:
        move_camera(cam, shift)
        moved.append(seconds())
    for factor in [1.3, 2.0]:
        cam.Zoom(factor)
        moved.append(seconds())
    assert np.median(moved) < (resliced + cached) / 2, (resliced, cached, moved)


# ---------------------------------------------------------------- the headlight a window adds

# Until cb5766b a vtkLight headlight (what every window render adds to a
# renderer without lights) was rendered by the general light-ray bundle as
# soon as rounding left its in-plane direction a hair off the columns: on the
# hard-edged ball below, 0.128 (azimuth 30) and 0.157 (azimuth 70) off the
# built-in headlight's image, striped column to column; a directional light
# 1e-9 rad off the view direction was 0.128 off one along it, and on a smooth
# ball 0.012.


def lit_ball(azimuth, light=None, prop=None):
    """A ball seen from `azimuth`, lit by `light` (None: the built-in headlight);
    hard-edged unless another property is given."""
    image = ball_image(radius=9.0)
    prop = prop or step_property(threshold=0.3, opacity=0.4)
    ren, win, vol, m, cam = make_scene(image, prop, 80, 80, scale=12.0)
    cam.Azimuth(azimuth)
    if light is not None:
        ren.AddLight(light(cam))
    img = headless(m, ren, vol)
    assert m.GetLastRenderWasDirect()
    assert img[..., :3].max() > 0.4
    return img


def vtk_headlight(cam):
    light = vtkLight()
    light.SetLightTypeToHeadlight()
    return light


def off_view(angle):
    """A directional light `angle` radians off the direction of projection, in the slice planes."""
    def make(cam):
        dop = np.array(cam.GetDirectionOfProjection())
        right = np.cross(dop, cam.GetViewUp())
        light = vtkLight()
        light.SetLightTypeToSceneLight()
        light.SetPositional(0)
        light.SetPosition(0.0, 0.0, 0.0)
        light.SetFocalPoint(*(math.cos(angle) * dop + math.sin(angle) * right))
        return light
    return make


@pytest.mark.parametrize("azimuth, light", [
    pytest.param(0.0, vtk_headlight, id="vtk-headlight-azimuth-0"),
    pytest.param(30.0, vtk_headlight, id="vtk-headlight-azimuth-30"),
    pytest.param(70.0, vtk_headlight, id="vtk-headlight-azimuth-70"),
    pytest.param(0.0, off_view(0.0), id="along-the-view"),
    pytest.param(30.0, off_view(1e-9), id="1e-9-rad-off-the-view"),
])
def test_a_light_along_the_view_renders_as_the_builtin_headlight(azimuth, light):
    # The window's first render adds a headlight vtkLight to a renderer
    # without lights; that light, or a directional light along the view
    # direction to rounding, must give the image RenderToImage gave with none.
    builtin = lit_ball(azimuth)
    lit = lit_ball(azimuth, light)
    assert np.abs(lit - builtin).max() < 1.0 / 255.0


@pytest.mark.parametrize("angle", [1e-6, 1e-4])
@pytest.mark.parametrize("azimuth", [0.0, 30.0])
def test_a_light_a_hair_off_the_view_changes_the_image_a_hair(azimuth, angle):
    # Smooth transfer functions: turning the light by `angle` moves its rays
    # by angle x depth (under 0.005 voxel here), so the image barely changes
    # (measured 0.0003 at 1e-4). (A hard-edged ball is left out: there a
    # sample at the threshold legitimately flips with any tilt.)
    prop = linear_property(0.6)
    builtin = lit_ball(azimuth, prop=prop)
    lit = lit_ball(azimuth, off_view(angle), prop=prop)
    assert np.abs(lit - builtin)[..., :3].max() < 1e-3
