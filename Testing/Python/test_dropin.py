"""What a VTK user relies on when swapping this mapper in: events, aborts,
blend modes."""
import os

import numpy as np
import pytest
from vtkmodules.vtkCommonCore import vtkCommand

from slhelpers import Scene, paper_scattering, step_property, volume_from_array
from test_bad_input import Errors


def ramp_volume():
    """Density rising along y (the view direction) from 0.1 to 0.9, constant across."""
    y = np.linspace(0.1, 0.9, 17, dtype=np.float32)
    return volume_from_array(np.broadcast_to(y[None, :, None], (8, 17, 16)).copy())


def linear_property(max_opacity=0.5):
    prop = step_property()
    o = prop.GetScalarOpacity()
    o.RemoveAllPoints()
    o.AddPoint(0.0, 0.0)
    o.AddPoint(1.0, max_opacity)
    c = prop.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 0.0, 0.0, 1.0)
    c.AddRGBPoint(1.0, 1.0, 0.0, 0.0)
    return prop


def scene(**kw):
    s = Scene(ramp_volume(), linear_property(), 32, 16, **kw)
    s.mapper.SetDensityWindow(0.0, 1.0)
    return s


def test_start_progress_end_events():
    s = scene()
    seen = []
    for ev in ("StartEvent", "ProgressEvent", "EndEvent"):
        s.mapper.AddObserver(ev, lambda o, e: seen.append((e, o.GetProgress() if hasattr(o, "GetProgress") else None)))
    fractions = []

    def on_progress(caller, event, data=None):
        fractions.append(data)

    on_progress.CallDataType = 11  # VTK_DOUBLE
    s.mapper.AddObserver(vtkCommand.ProgressEvent, on_progress)
    s.render()
    names = [e for e, _ in seen]
    assert names[0] == "StartEvent" and names[-1] == "EndEvent"
    assert names.count("StartEvent") == 1 and names.count("EndEvent") == 1
    assert names.count("ProgressEvent") >= 2
    assert fractions == sorted(fractions) and fractions[-1] == pytest.approx(1.0)
    assert all(0.0 < f <= 1.0 for f in fractions)


def test_abort_stops_the_render():
    s = scene()
    full = s.render()
    assert not s.mapper.GetLastRenderAborted()
    # What an AbortCheckEvent observer does (VTK asks it at most 5 times a second).
    s.win.SetAbortRender(1)
    part = s.render()
    s.win.SetAbortRender(0)
    assert s.mapper.GetLastRenderAborted()
    assert np.count_nonzero(part) < np.count_nonzero(full)
    # The rows rendered before the abort equal the full image's.
    done = np.any(part != 0, axis=(1, 2))
    np.testing.assert_array_equal(part[done], full[done])


@pytest.mark.parametrize("mode, expected_density", [("Maximum", 0.9), ("Minimum", 0.1), ("Average", 0.5)])
def test_projection_blend_modes_map_the_ray_statistic_through_the_transfer_functions(mode, expected_density):
    s = scene()
    getattr(s.mapper, f"SetBlendModeTo{mode}Intensity")()
    img = s.render()
    px = img[8, 16]
    a = 0.5 * expected_density
    assert px[3] == pytest.approx(a, abs=2e-3)
    assert px[0] == pytest.approx(a * expected_density, abs=2e-3)  # red = d
    assert px[2] == pytest.approx(a * (1 - expected_density), abs=2e-3)  # blue = 1 - d


def test_additive_blend_sums_the_emission():
    s = scene()
    s.mapper.SetBlendModeToAdditive()
    add = s.render()[8, 16]
    s.mapper.SetBlendModeToComposite()
    s.mapper.ShadowsOff()
    comp = s.render()[8, 16]
    # Without absorption the sum is larger than the composite.
    assert add[0] > comp[0] > 0.0
    y = np.linspace(0.1, 0.9, 17)
    a = 1 - (1 - 0.5 * y)  # unit step, unit opacity distance: a = opacity
    assert add[0] == pytest.approx(float(np.sum(a * y)), rel=2e-3)


def test_unsupported_blend_mode_is_refused_with_an_error():
    s = scene()
    errors = Errors(s.mapper)
    s.mapper.SetBlendModeToIsoSurface()
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert len(errors.messages) == 1 and "not supported" in errors.messages[0]


def cube_scene(n=24, opacity=0.3, width=48):
    a = np.ones((n, n, n), np.float32)
    s = Scene(volume_from_array(a), step_property(threshold=0.5, opacity=opacity), width, width)
    return s


def columns_with_alpha(img, row):
    return np.nonzero(img[row, :, 3] > 1e-4)[0]


def test_cropping_to_the_subvolume_shows_only_the_subvolume():
    s = cube_scene()
    s.mapper.CroppingOn()
    s.mapper.SetCroppingRegionPlanes(8.0, 15.0, 0.0, 23.0, 6.0, 17.0)
    s.mapper.SetCroppingRegionFlagsToSubVolume()
    img = s.render()
    cols = columns_with_alpha(img, 24)
    xs = [s.pixel_x(i) for i in cols]
    assert min(xs) >= 8.0 - 0.5 and max(xs) <= 15.0 + 0.5
    rows = np.nonzero(img[:, 24, 3] > 1e-4)[0]  # column 24: x = 12
    zs = [s.pixel_z(j) for j in rows]
    assert min(zs) >= 6.0 - 0.5 and max(zs) <= 17.0 + 0.5


def test_inverted_subvolume_cropping_makes_a_hole_seen_through():
    s = cube_scene(opacity=0.2)
    full = s.render()
    s.mapper.CroppingOn()
    s.mapper.SetCroppingRegionPlanes(8.0, 15.0, -1.0, 24.0, 8.0, 15.0)  # a tunnel along y
    s.mapper.SetCroppingRegionFlags(0x7FFDFFF)  # VTK_CROP_INVERTED_SUBVOLUME
    img = s.render()
    centre = (24, 24)
    assert img[centre + (3,)] < 1e-6  # through the tunnel: nothing
    assert img[24, 4, 3] == pytest.approx(full[24, 4, 3], rel=1e-6)  # beside it: unchanged


def test_cropped_voxels_cast_no_shadow():
    from test_physics import directional, shadow_scene

    s = shadow_scene()
    directional(s.ren, (0.34, 0.94, 0.0))
    shadowed = s.render()[3, :, 0]
    assert shadowed[34] < 0.05
    # Crop the block away (keep y >= 20): the plate is lit everywhere.
    s.mapper.CroppingOn()
    s.mapper.SetCroppingRegionPlanes(-1.0, 100.0, 20.0, 100.0, -1.0, 100.0)
    s.mapper.SetCroppingRegionFlagsToSubVolume()
    lit = s.render()[3, :, 0]
    assert lit[34] > 0.45 and np.all(lit[5:60] > 0.45)  # an opaque lit plate returns 1/2


@pytest.mark.parametrize("elevation", [0.0, 30.0])
def test_a_clipping_plane_removes_the_half_space_behind_its_normal(elevation):
    from vtkmodules.vtkCommonDataModel import vtkPlane

    s = cube_scene()
    if elevation:
        s.cam.Elevation(elevation)
        s.cam.OrthogonalizeViewUp()
    full = s.render()
    plane = vtkPlane()
    plane.SetOrigin(11.5, 0.0, 0.0)
    plane.SetNormal(1.0, 0.0, 0.0)  # keep x >= 11.5
    s.mapper.AddClippingPlane(plane)
    img = s.render()
    assert s.mapper.GetLastRenderWasDirect() == (elevation == 0.0)
    cols = columns_with_alpha(img, 24)
    assert min(s.pixel_x(i) for i in cols) >= 11.5 - 0.75
    # The kept half is as before, the other half gone.
    keep = [i for i in range(48) if s.pixel_x(i) > 13]
    np.testing.assert_allclose(img[24, keep, 3], full[24, keep, 3], atol=0.02)
    assert (img[..., 3] > 1e-4).sum() < 0.6 * (full[..., 3] > 1e-4).sum()


def ball_image(n=20):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2.0
    r = np.sqrt((x - c) ** 2 + (y - c * 0.8) ** 2 + (z - c) ** 2)
    return np.clip((0.4 * n - r) / 3.0 + 0.5, 0.0, 1.0).astype(np.float32)


def test_interactive_renders_are_coarser_and_the_still_render_after_them_is_full_quality():
    s = Scene(volume_from_array(ball_image()), step_property(threshold=0.3, opacity=0.3, shade=True), 64, 64)
    s.mapper.SetSampleDistance(0.5)
    still = s.render()
    assert s.mapper.GetLastImageSampleDistance() == 1.0 and s.mapper.GetLastSampleDistance() == 0.5
    s.vol.SetAllocatedRenderTime(0.05, s.ren)  # what an interactor's desired update rate gives
    s.mapper.SetInteractiveSampleDistance(1.5)
    s.mapper.SetMaximumImageSampleDistance(6.0)
    moving = s.render()
    assert s.mapper.GetLastSampleDistance() == 1.5
    assert 1.0 < s.mapper.GetLastImageSampleDistance() <= 6.0  # starts at 2, then adapts
    assert moving.shape == still.shape
    assert not np.array_equal(moving, still)
    assert np.sqrt(np.mean((moving - still) ** 2)) < 0.08  # the same picture, coarser
    for _ in range(3):
        s.render()
        assert 1.0 <= s.mapper.GetLastImageSampleDistance() <= 6.0
    s.vol.SetAllocatedRenderTime(10.0, s.ren)
    assert np.array_equal(s.render(), still)
    assert s.mapper.GetLastImageSampleDistance() == 1.0


def test_without_auto_adjustment_every_render_takes_the_set_distances():
    s = Scene(volume_from_array(ball_image()), step_property(threshold=0.3, opacity=0.3, shade=True), 64, 64)
    s.mapper.AutoAdjustSampleDistancesOff()
    s.mapper.SetSampleDistance(0.5)
    s.mapper.SetInteractiveSampleDistance(1.5)
    s.mapper.SetImageSampleDistance(4.0)
    for allocated in (0.05, 10.0):
        s.vol.SetAllocatedRenderTime(allocated, s.ren)
        s.render()
        assert s.mapper.GetLastSampleDistance() == 0.5
        assert s.mapper.GetLastImageSampleDistance() == 4.0


def test_cell_scalars_render_as_samples_at_the_cell_centres():
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    a = ball_image()
    prop = step_property(threshold=0.3, opacity=0.3, shade=True)
    points = Scene(volume_from_array(a, origin=(0.5, 0.5, 0.5)), prop, 48, 48, centre=(10.0, 10.0, 10.0))
    ref = points.render()
    img = vtkImageData()
    img.SetDimensions(21, 21, 21)  # 20^3 cells whose centres are the points above
    arr = numpy_to_vtk(a.ravel(), deep=1)
    img.GetCellData().SetScalars(arr)
    cells = Scene(img, prop, 48, 48, centre=(10.0, 10.0, 10.0))
    out = cells.render()
    assert ref[..., 3].max() > 0.5
    np.testing.assert_allclose(out, ref, atol=1e-6)


def test_one_component_of_a_multi_component_array_is_selected_by_the_weights():
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    a = ball_image()
    prop = step_property(threshold=0.3, opacity=0.3)
    single = Scene(volume_from_array(a), prop, 32, 32).render()
    two = np.stack([np.zeros_like(a), a], axis=-1).reshape(-1, 2)
    img = vtkImageData()
    img.SetDimensions(20, 20, 20)
    img.GetPointData().SetScalars(numpy_to_vtk(two, deep=1))
    s = Scene(img, prop, 32, 32)
    errors = Errors(s.mapper)
    prop.IndependentComponentsOn()
    prop.SetScalarOpacity(1, prop.GetScalarOpacity(0))  # (each component has its own functions)
    prop.SetColor(1, prop.GetRGBTransferFunction(0))
    prop.SetComponentWeight(0, 0.0)
    prop.SetComponentWeight(1, 1.0)
    np.testing.assert_array_equal(s.render(), single)
    prop.SetComponentWeight(0, 1.0)  # both weighted: combined; component 0 (all 0) is transparent
    np.testing.assert_allclose(s.render(), single, atol=1e-4)
    prop.SetComponentWeight(0, 0.0)
    prop.SetComponentWeight(1, 0.0)  # none weighted: refused
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert errors.messages and "components" in errors.messages[-1]


@pytest.mark.parametrize(
    "dtype", ["int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32", "float64"]
)
def test_every_numeric_scalar_type_renders_the_same_image(dtype):
    # Values 0..100 (shifted to -50..50 for signed types) with the window and
    # transfer functions shifted alike: the same densities, the same image.
    base = np.rint(ball_image() * 100.0)
    signed = np.dtype(dtype).kind in "if"
    offset = -50.0 if signed else 0.0
    a = (base + offset).astype(dtype)
    prop = step_property(threshold=30.0 + offset, opacity=0.3, shade=True, lo=offset, hi=100.0 + offset)
    s = Scene(volume_from_array(a), prop, 32, 32)
    s.mapper.SetDensityWindow(offset, 100.0 + offset)
    img = s.render()
    ref_prop = step_property(threshold=30.0, opacity=0.3, shade=True, lo=0.0, hi=100.0)
    ref = Scene(volume_from_array(base.astype(np.float32)), ref_prop, 32, 32)
    ref.mapper.SetDensityWindow(0.0, 100.0)
    np.testing.assert_allclose(img, ref.render(), atol=1e-6)
    assert img[..., 3].max() > 0.5


def test_select_scalar_array_renders_the_named_array():
    from vtkmodules.util.numpy_support import numpy_to_vtk

    a = ball_image()
    img = volume_from_array(np.zeros_like(a))  # the active scalars: empty
    other = numpy_to_vtk(a.ravel(), deep=1)
    other.SetName("density2")
    img.GetPointData().AddArray(other)
    prop = step_property(threshold=0.3, opacity=0.3)
    s = Scene(img, prop, 32, 32)
    s.mapper.SetDensityWindow(0.0, 1.0)
    assert s.render()[..., 3].max() == 0.0
    s.mapper.SetScalarModeToUsePointFieldData()
    s.mapper.SelectScalarArray("density2")
    chosen = s.render()
    ref = Scene(volume_from_array(a), prop, 32, 32)
    ref.mapper.SetDensityWindow(0.0, 1.0)
    np.testing.assert_array_equal(chosen, ref.render())


def test_nearest_interpolation_shows_whole_voxels():
    a = np.zeros((9, 9, 9), np.float32)
    a[4, 4, 4] = 1.0
    prop = step_property(threshold=0.1, opacity=1.0)
    s = Scene(volume_from_array(a), prop, 36, 36, centre=(4.0, 4.0, 4.0))
    s.cam.SetParallelScale(4.5)  # 4 pixels per voxel
    linear = s.render()[..., 3] > 0.5
    prop.SetInterpolationTypeToNearest()
    nearest = s.render()[..., 3] > 0.5
    # Nearest: the voxel's cell, x and z in [3.5, 4.5]: a 4 x 4 pixel square.
    assert nearest.sum() == 16
    rows, cols = np.nonzero(nearest)
    assert rows.max() - rows.min() == 3 and cols.max() - cols.min() == 3
    # Linear: where the tent exceeds 0.1 - a diamond-like blob, not that square.
    assert linear.sum() != 16


def test_settings_not_used_yet_are_named_once():
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    from test_physics import directional

    s = Scene(volume_from_array(ball_image()), step_property(threshold=0.3, opacity=0.3), 32, 32)
    warnings = []
    s.mapper.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    s.render()
    assert not warnings
    directional(s.ren, (0.0, 1.0, 0.0))
    directional(s.ren, (1.0, 0.0, 0.0))
    g = vtkPiecewiseFunction()
    g.AddPoint(0.0, 0.0)
    g.AddPoint(1.0, 1.0)
    s.vol.GetProperty().SetGradientOpacity(g)
    s.render()
    s.render()
    assert not warnings  # every light and the gradient opacity are used


ROT90Z = (0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # index x -> physical +y, index y -> physical -x


def directed_cube(direction, dims=(16, 24, 20), origin=(0.0, 0.0, 0.0)):
    img = volume_from_array(np.ones(dims[::-1], np.float32), origin=origin)
    img.SetDirectionMatrix(*direction)
    return img


def test_cropping_planes_are_in_physical_coordinates_with_a_direction_matrix():
    # A direction matrix turning the data 90 degrees about z, cropped to a box
    # in physical coordinates, is the image of the same data turned by the
    # vtkVolume and cropped to that box in the data's (unturned) coordinates.
    centre = (-11.5, 7.5, 9.5)  # the physical bounds' centre: x -23..0, y 0..15, z 0..19
    prop = step_property(threshold=0.5, opacity=0.3)
    directed = Scene(directed_cube(ROT90Z), prop, 48, 40, centre=centre)
    directed.mapper.CroppingOn()
    # (Planes off the voxels and pixel centres, which lie on whole numbers.)
    directed.mapper.SetCroppingRegionPlanes(-15.25, -5.75, 4.25, 9.75, 5.25, 13.75)
    directed.mapper.SetCroppingRegionFlagsToSubVolume()
    turned = Scene(directed_cube((1, 0, 0, 0, 1, 0, 0, 0, 1)), prop, 48, 40, centre=centre)
    turned.vol.RotateZ(90.0)
    turned.mapper.CroppingOn()
    turned.mapper.SetCroppingRegionPlanes(4.25, 9.75, 5.75, 15.25, 5.25, 13.75)
    turned.mapper.SetCroppingRegionFlagsToSubVolume()
    a, b = directed.render(), turned.render()
    np.testing.assert_allclose(a, b, atol=1e-5)
    cols = columns_with_alpha(a, 20)
    xs = [directed.pixel_x(i) for i in cols]
    assert (min(xs), max(xs)) == (-15.0, -6.0)
    rows = np.nonzero(a[:, cols[len(cols) // 2], 3] > 1e-4)[0]
    zs = [directed.pixel_z(j) for j in rows]
    assert (min(zs), max(zs)) == (6.0, 13.0)


@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")
def test_cropping_keeps_the_voxels_vtk_keeps_with_a_flipping_direction_matrix():
    # A direction turning the data 180 degrees about z: VTK 9.1 converts the
    # planes to voxels through the image's physical -> index map (its
    # fixed-point mapper reports them after a render), in reversed order
    # (so its own middle region is empty). The slit-light image shows the
    # voxels between them, at their physical places.
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

    origin = (30.0, 40.0, 0.0)
    img = directed_cube((-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0), origin=origin)  # x 15..30, y 17..40
    planes = (18.0, 26.0, 20.0, 38.0, 5.0, 14.0)
    fixed = vtkFixedPointVolumeRayCastMapper()
    s = Scene(img, step_property(threshold=0.5, opacity=0.3), 48, 40, centre=(22.5, 28.5, 9.5))
    for m in (s.mapper, fixed):
        m.CroppingOn()
        m.SetCroppingRegionPlanes(*planes)
        m.SetCroppingRegionFlagsToSubVolume()
    fixed.SetInputData(img)
    s.vol.SetMapper(fixed)
    s.win.Render()
    voxels = fixed.GetVoxelCroppingRegionPlanes()
    s.vol.SetMapper(s.mapper)
    a = s.render()
    cols = columns_with_alpha(a, 20)
    # Voxel i lies at physical x = 30 - i: x in [18, 26] is i in [4, 12].
    assert voxels == pytest.approx((12.0, 4.0, 20.0, 2.0, 5.0, 14.0))
    voxels = [sorted(voxels[a : a + 2])[k] for a in (0, 2, 4) for k in (0, 1)]
    assert min(s.pixel_x(i) for i in cols) == pytest.approx(origin[0] - voxels[1], abs=0.5)
    assert max(s.pixel_x(i) for i in cols) == pytest.approx(origin[0] - voxels[0], abs=0.5)
    rows = np.nonzero(a[:, cols[len(cols) // 2], 3] > 1e-4)[0]
    assert min(s.pixel_z(j) for j in rows) == pytest.approx(voxels[4], abs=0.5)
    assert max(s.pixel_z(j) for j in rows) == pytest.approx(voxels[5], abs=0.5)


def test_gradient_opacity_constant_one_or_disabled_changes_nothing():
    # VTK's mappers store a constant-1 gradient opacity in every property they
    # render (presets carry one too): as the fixed-point mapper, that is no
    # gradient opacity (the same image); a ramp changes it.
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    s = Scene(volume_from_array(ball_image()), step_property(threshold=0.3, opacity=0.3), 32, 32)
    warnings = []
    s.mapper.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
    one = vtkPiecewiseFunction()
    one.AddPoint(0.0, 1.0)
    one.AddPoint(255.0, 1.0)
    plain = s.render()
    s.vol.GetProperty().SetGradientOpacity(one)
    np.testing.assert_array_equal(s.render(), plain)
    s.vol.GetProperty().GetGradientOpacity()  # (what VTK's mappers call)
    np.testing.assert_array_equal(s.render(), plain)
    ramp = vtkPiecewiseFunction()
    ramp.AddPoint(0.0, 0.0)
    ramp.AddPoint(0.2, 1.0)
    s.vol.GetProperty().SetGradientOpacity(ramp)
    assert np.abs(s.render() - plain).max() > 0.05
    s.vol.GetProperty().DisableGradientOpacityOn()
    np.testing.assert_array_equal(s.render(), plain)
    assert not warnings


def test_gradient_opacity_hides_what_has_no_gradient():
    # A homogeneous slab (zero gradient everywhere, also at its one-sided
    # borders) under a gradient opacity that is 0 at magnitude 0 vanishes:
    # no colour, no opacity; without it the slab shows. Shaded or not.
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    for shade in (False, True):
        prop = step_property(threshold=0.5, opacity=0.3, shade=shade)
        s = Scene(volume_from_array(np.full((8, 12, 12), 0.7, np.float32)), prop, 16, 16)
        s.mapper.SetDensityWindow(0.0, 1.0)
        paper_scattering(s.mapper, 0.5)  # (so that the shaded slab returns light too)
        plain = s.render()
        assert plain[..., 3].max() > 0.5 and plain[..., :3].max() > 0.05
        g = vtkPiecewiseFunction()
        g.AddPoint(0.0, 0.0)
        g.AddPoint(0.1, 1.0)
        prop.SetGradientOpacity(g)
        hidden = s.render()
        assert hidden.max() == 0.0, shade
