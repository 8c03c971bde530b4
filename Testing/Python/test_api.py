"""vtkFixedPointVolumeRayCastMapper / vtkVolumeMapper API that VTK scripts
call on a CPU mapper: FinalColorWindow / FinalColorLevel,
LockSampleDistanceToInputSpacing, AverageIPScalarRange."""
import os

import numpy as np
import pytest
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

from slhelpers import Scene, step_property, volume_from_array
from test_dropin import scene


def test_final_color_window_level_is_the_fixed_point_formula():
    fixed = vtkFixedPointVolumeRayCastMapper()
    s = scene()
    assert (s.mapper.GetFinalColorWindow(), s.mapper.GetFinalColorLevel()) == (
        fixed.GetFinalColorWindow(),
        fixed.GetFinalColorLevel(),
    ) == (1.0, 0.5)
    plain = s.render()
    assert plain[..., 3].max() > 0.3
    for window, level in ((0.5, 0.4), (0.8, 0.3), (-1.0, 0.5), (2.0, 0.9)):
        s.mapper.SetFinalColorWindow(window)
        s.mapper.SetFinalColorLevel(level)
        img = s.render()
        scale, bias = 1.0 / window, 0.5 - level / window
        expected = np.clip(plain[..., :3] * scale + bias * plain[..., 3:], 0.0, 1.0)
        np.testing.assert_allclose(img[..., :3], expected, atol=1e-6)
        np.testing.assert_array_equal(img[..., 3], plain[..., 3])
        assert np.abs(img[..., :3] - plain[..., :3]).max() > 0.05
    s.mapper.SetFinalColorWindow(1.0)
    s.mapper.SetFinalColorLevel(0.5)
    np.testing.assert_array_equal(s.render(), plain)


@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")
def test_final_color_window_level_is_in_what_render_draws():
    from test_window import _keep, window_pixels
    from slitlight import scenes

    s = scene()
    _keep.append(s)
    s.mapper.SetFinalColorWindow(0.6)
    s.mapper.SetFinalColorLevel(0.2)
    head = scenes.to_rgb8(s.render()).astype(int)
    s.win.Render()
    assert np.abs(window_pixels(s.win) - head).max() == 0
    assert head.max() > 150


def spacing_adjusted(spacing, extent):
    """vtkVolumeMapper::SpacingAdjustedSampleDistance (VTK 9.1)."""
    dist = sum(spacing) / 6.0
    n = ((extent[1] - extent[0]) * (extent[3] - extent[2]) * (extent[5] - extent[4])) ** 0.333
    return dist * (0.01 + 0.99 * n / 100) if n < 100 else dist


@pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")
def test_lock_sample_distance_to_input_spacing_as_the_fixed_point_mapper():
    from test_window import _keep

    img = volume_from_array(np.ones((20, 30, 40), np.float32), spacing=(1.5, 2.0, 3.0))
    img.SetExtent(-5, 34, 2, 31, -8, 11)
    expected = spacing_adjusted((1.5, 2.0, 3.0), img.GetExtent())
    assert 0.1 < expected < 0.5 * 13 / 6  # (the small-volume reduction applies)
    s = Scene(img, step_property(opacity=0.2), 32, 32)
    _keep.append(s)
    assert s.mapper.GetLockSampleDistanceToInputSpacing() == 0
    s.mapper.SetSampleDistance(1.0)
    s.render()
    assert s.mapper.GetLastSampleDistance() == 1.0
    s.mapper.LockSampleDistanceToInputSpacingOn()
    s.vol.SetAllocatedRenderTime(10.0, s.ren)  # still
    s.render()
    assert s.mapper.GetLastSampleDistance() == pytest.approx(expected, rel=1e-12)
    assert s.mapper.GetSampleDistance() == pytest.approx(expected, rel=1e-12)
    assert s.mapper.GetInteractiveSampleDistance() == pytest.approx(2 * expected, rel=1e-12)
    s.vol.SetAllocatedRenderTime(0.1, s.ren)  # interactive
    s.render()
    assert s.mapper.GetLastSampleDistance() == pytest.approx(2 * expected, rel=1e-12)
    # The fixed-point mapper leaves the same SampleDistance behind.
    fixed = vtkFixedPointVolumeRayCastMapper()
    fixed.SetInputData(img)
    fixed.LockSampleDistanceToInputSpacingOn()
    s.vol.SetMapper(fixed)
    s.vol.SetAllocatedRenderTime(10.0, s.ren)
    s.win.Render()
    assert fixed.GetSampleDistance() == pytest.approx(expected, rel=1e-6)
    assert fixed.GetInteractiveSampleDistance() == pytest.approx(2 * expected, rel=1e-6)


def test_average_ip_scalar_range_averages_only_the_samples_in_range():
    # A slab with scalar s = y + x / 2 (y along the view, 0..40; x 0..31):
    # each column's average over the samples with s in [lo, hi] is the
    # mean of s over the part of its ray inside the range (numpy, finely
    # sampled), to half a sample step at either end.
    nx, ny, nz = 32, 41, 6
    x, y = np.meshgrid(np.arange(nx), np.arange(ny))
    s2d = (y + 0.5 * x).astype(np.float32)  # [y, x]
    img = volume_from_array(np.broadcast_to(s2d[None], (nz, ny, nx)).copy())
    prop = step_property(threshold=1e-3, lo=0.0, hi=60.0)
    o = prop.GetScalarOpacity()
    o.RemoveAllPoints()
    o.AddPoint(0.0, 0.0)
    o.AddPoint(60.0, 1.0)  # alpha = the averaged scalar / 60
    sc = Scene(img, prop, 40, 12)
    sc.mapper.SetDensityWindow(0.0, 60.0)
    sc.mapper.SetBlendModeToAverageIntensity()
    assert sc.mapper.GetAverageIPScalarRange() == pytest.approx((-1e38, 1e38), rel=1e-6)
    row = 6
    cols = [i for i in range(sc.width) if 0.5 < sc.pixel_x(i) < nx - 1.5]
    xs = np.array([sc.pixel_x(i) for i in cols])
    fine = np.linspace(0.0, ny - 1, 4001)

    def numpy_mean(lo, hi):
        v = fine[None, :] + 0.5 * xs[:, None]
        inside = (v >= lo) & (v <= hi)
        return np.where(inside.any(1), (v * inside).sum(1) / np.maximum(inside.sum(1), 1), np.nan)

    for lo, hi in ((-1e38, 1e38), (10.0, 30.0), (30.0, 10.0), (25.0, 55.0), (100.0, 200.0)):
        sc.mapper.SetAverageIPScalarRange(lo, hi)
        alpha = sc.render()[row, cols, 3]
        expected = numpy_mean(min(lo, hi), max(lo, hi))
        empty = np.isnan(expected)
        assert np.all(alpha[empty] == 0.0)
        np.testing.assert_allclose(alpha[~empty] * 60.0, expected[~empty], atol=0.6)
    # The range changes the image: without it column x averages 20 + x / 2.
    sc.mapper.SetAverageIPScalarRange(10.0, 30.0)
    ranged = sc.render()[row, cols, 3] * 60.0
    assert np.abs(ranged - (20.0 + 0.5 * xs)).max() > 5.0
