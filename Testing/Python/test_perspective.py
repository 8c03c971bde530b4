"""Exact perspective: each row's rays fan out from the eye; the image lines up
with what VTK draws for the same camera."""
import math
import os

import numpy as np
import pytest
from vtkmodules.vtkCommonCore import vtkCommand

from slhelpers import step_property, volume_from_array
from test_geometry import ball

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
    vol, m = scenes.volume_actor(volume_from_array(a), prop)
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    return ren, vol, m


def projected(ren, point, width, height):
    mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(width / height, -1.0, 1.0)
    p = mat.MultiplyPoint(tuple(point) + (1.0,))
    return (p[0] / p[3] + 1.0) * width / 2.0, (p[1] / p[3] + 1.0) * height / 2.0


@pytest.mark.parametrize(
    "azimuth, elevation, roll, angle", [(0, 0, 0, 30), (37, 0, 0, 40), (20, 30, 0, 30), (50, -20, 25, 50)]
)
def test_a_voxel_appears_where_the_perspective_camera_projects_it(azimuth, elevation, roll, angle):
    ren, vol, m = voxel_scene()
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(10.0, 10.0, 10.0)
    cam.SetPosition(10.0, -30.0, 10.0)
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.ParallelProjectionOff()
    cam.SetViewAngle(angle)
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
    vol, m = scenes.volume_actor(volume_from_array(a), step_property(threshold=0.5, opacity=0.05))
    m.SetSampleDistance(0.05)  # fine enough to catch rays that only graze an edge
    ren.AddVolume(vol)
    _keep.append((ren, win, vol, m))
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(10.0, 10.0, 10.0)
    cam.SetPosition(10.0, -30.0, 10.0)
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.ParallelProjectionOff()
    cam.SetViewAngle(45.0)
    w = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., 3]
    cols = np.nonzero(w[40] > 1e-4)[0]
    x0, _ = projected(ren, (0.0, 0.0, 10.0), 80, 80)  # the near face's left edge
    x1, _ = projected(ren, (20.0, 0.0, 10.0), 80, 80)
    assert cols.min() + 0.5 == pytest.approx(x0, abs=1.0)
    assert cols.max() + 0.5 == pytest.approx(x1, abs=1.0)
    # Columns near the edge see through the side faces: more opacity than a
    # parallel view's constant-thickness columns would give there.
    assert w[40, 40] == pytest.approx(1 - 0.95 ** 20, rel=0.05)


def test_a_light_placement_not_yet_exact_in_perspective_falls_back_with_one_warning():
    ren, vol, m = voxel_scene()
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(10.0, 10.0, 10.0)
    cam.SetPosition(10.0, -30.0, 10.0)
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.ParallelProjectionOff()
    scenes.add_light(ren, position=(-40.0, 10.0, 10.0))  # beside the volume
    warnings = []
    m.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    first = scenes.image_to_numpy(m.RenderToImage(ren, vol))
    m.RenderToImage(ren, vol)
    assert len(warnings) == 1
    cam.ParallelProjectionOn()
    cam.SetParallelScale(cam.GetDistance() * math.tan(math.radians(cam.GetViewAngle() / 2)))
    assert np.array_equal(first, scenes.image_to_numpy(m.RenderToImage(ren, vol)))


@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")
@pytest.mark.parametrize(
    "parallel, azimuth, elevation, roll",
    [(True, 0, 0, 0), (True, 35, 25, 15), (False, 0, 0, 0), (False, 40, 0, 0), (False, 25, 30, 20)],
)
def test_volume_ball_and_sphere_actor_silhouettes_agree_within_a_pixel(parallel, azimuth, elevation, roll):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper, vtkWindowToImageFilter

    centre, radius = (20.0, 20.0, 20.0), 12.0
    vol_img = volume_from_array(ball((41, 41, 41), (1, 1, 1), centre, radius, edge=2.0))
    ren, win = scenes.make_renderer(120, 100)
    win.SetMultiSamples(0)
    vol, m = scenes.volume_actor(vol_img, step_property(threshold=0.5, opacity=1.0))
    m.SetSampleDistance(0.25)
    m.SetTerminationThreshold(0.0)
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
    cam.SetPosition(focal[0], focal[1] - 60.0, focal[2])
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
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    out = grab.GetOutput()
    w, h, _ = out.GetDimensions()
    actor_mask = vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].sum(-1) > 0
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
