"""Hostile inputs to the lights, gradient opacity, final colour window and
components (found by a hostile-user review of the drop-in shading): each
gives a defined, finite image or a clear error, never a crash or NaN."""
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction

from slhelpers import Scene, paper_scattering, step_property, volume_from_array
from test_bad_input import Errors
from test_physics import directional, positional


def ball(n=24):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2.0
    return np.clip(1.5 - np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2) / (0.4 * n), 0.0, 1.0)


def scene(a=None, shade=True):
    s = Scene(volume_from_array(ball() if a is None else a), step_property(threshold=0.3, opacity=0.5, shade=shade),
              32, 32)
    s.mapper.SetDensityWindow(0.0, 1.0)
    return s


def test_positional_light_at_nan_is_left_out_with_a_warning():
    for perspective in (False, True):
        s = scene()
        if perspective:
            s.ren.GetActiveCamera().ParallelProjectionOff()
            s.ren.ResetCamera()
        reference = s.render()  # no light: the headlight
        assert reference[..., 3].max() > 0.5
        warnings = []
        s.mapper.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
        positional(s.ren, (s.centre[0] - 40.0, s.centre[1] - 40.0, float("nan")))
        img = s.render()  # (crashed in the light sweep)
        assert np.isfinite(img).all()
        np.testing.assert_array_equal(img, reference)
        assert len(warnings) == 1


def test_perspective_light_at_1e300_is_a_directional_light():
    s = scene()
    s.ren.GetActiveCamera().ParallelProjectionOff()
    s.ren.ResetCamera()
    positional(s.ren, (s.centre[0] - 1e300, s.centre[1] - 0.7e300, s.centre[2]))
    img = s.render()  # (crashed: the length of its distance overflowed)
    assert np.isfinite(img).all() and img[..., :3].max() > 0.05


def test_a_far_positional_light_shades_as_the_directional_light_it_stands_for():
    # Beyond 1e6 volume diagonals it is taken as directional: shaded along its
    # own direction too (it was shaded as a headlight).
    def render(light):
        s = scene()
        light(s)
        return s.render()

    d = np.array([-1.0, -0.7, 0.0])
    far = render(lambda s: positional(s.ren, tuple(np.array(s.centre) + 1e9 * d)))
    direction = render(lambda s: directional(s.ren, tuple(-d)))
    headlight = render(lambda s: None)
    np.testing.assert_allclose(far, direction, atol=1e-5)
    assert np.abs(far - headlight).max() > 0.05


def test_final_colour_window_zero_or_nan_is_an_error_and_no_nan():
    s = scene()
    plain = s.render()
    errors = Errors(s.mapper)
    for window, level in [(0.0, 0.5), (float("nan"), 0.5), (1.0, float("nan")), (1.0, float("inf"))]:
        s.mapper.SetFinalColorWindow(window)
        s.mapper.SetFinalColorLevel(level)
        img = s.render()
        assert np.isfinite(img).all()
        np.testing.assert_array_equal(img, plain)  # left as rendered
    assert len(errors.messages) == 4 and "FinalColorWindow" in errors.messages[0]


def test_gradient_opacity_of_a_constant_volume_is_its_value_at_0():
    # No gradient anywhere: the function's value at magnitude 0 (here 0: nothing shows), as VTK.
    s = scene(np.full((12, 12, 12), 0.8, np.float32), shade=False)
    s.mapper.SetDensityWindow(0.0, 0.0)  # (the default: the data's range, of width 0)
    g = vtkPiecewiseFunction()
    g.AddPoint(0.0, 0.0)
    g.AddPoint(0.05, 1.0)
    s.vol.GetProperty().SetGradientOpacity(g)
    assert s.render().max() == 0.0


def test_gradient_opacity_spans_the_data_range_not_the_window():
    # The fixed-point mapper reads the function over a quarter of the data's
    # range: narrowing the density window must not rescale the magnitudes.
    a = 1000.0 * ball()
    g = vtkPiecewiseFunction()
    g.AddPoint(0.0, 0.0)
    g.AddPoint(400.0, 1.0)
    images = []
    for window in ((0.0, 1000.0), (0.0, 400.0)):
        s = Scene(volume_from_array(a), step_property(threshold=100.0, opacity=0.3, lo=0.0, hi=1000.0), 32, 32)
        s.vol.GetProperty().SetGradientOpacity(g)
        s.mapper.SetDensityWindow(*window)
        images.append(s.render())
    # (the densities past 400 clamp, the opacity is a step at 100: the same image)
    np.testing.assert_allclose(images[0], images[1], atol=2e-3)


def test_nan_in_the_scattering_function_counts_as_0():
    # (vtkPiecewiseFunction with a NaN point returns NaN everywhere)
    s = scene(shade=True)
    paper_scattering(s.mapper, 0.0)
    zero = s.render()
    f = vtkPiecewiseFunction()
    f.AddPoint(0.0, float("nan"))
    f.AddPoint(1.0, 0.2)
    s.mapper.SetScatteringFunction(f)
    img = s.render()
    assert np.isfinite(img).all() and img[..., :3].max() > 0.05
    np.testing.assert_array_equal(img, zero)


def two_components(a0, a1):
    a = np.stack([a0, a1], axis=-1).astype(np.float32)
    img = vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.GetPointData().SetScalars(numpy_to_vtk(a.reshape(-1, 2), deep=1))
    return img


def test_the_weighted_component_uses_its_own_functions_and_weight():
    b = ball()
    alone = Scene(volume_from_array(0.5 * b), step_property(threshold=0.15, opacity=0.4), 32, 32)
    alone.mapper.SetDensityWindow(0.0, 1.0)
    reference = alone.render()
    prop = step_property(threshold=0.6, opacity=1.0)  # component 0's: would show another ball
    one = step_property(threshold=0.15, opacity=0.4)
    prop.SetIndependentComponents(1)
    prop.SetScalarOpacity(1, one.GetScalarOpacity())
    prop.SetColor(1, one.GetRGBTransferFunction())
    prop.SetComponentWeight(0, 0.0)
    prop.SetComponentWeight(1, 1.0)
    s = Scene(two_components(b, 0.5 * b), prop, 32, 32)
    s.mapper.SetDensityWindow(0.0, 1.0)
    np.testing.assert_allclose(s.render(), reference, atol=1e-6)
    prop.SetComponentWeight(1, 0.5)  # half the opacity
    half = Scene(volume_from_array(0.5 * b), step_property(threshold=0.15, opacity=0.2), 32, 32)
    half.mapper.SetDensityWindow(0.0, 1.0)
    np.testing.assert_allclose(s.render(), half.render(), atol=1e-6)


def test_command_line_window_in_exponent_notation():
    from test_cli import run_cli

    result = run_cli("render", "-o", "/dev/null", "--size", "16", "16", "--window", "-1e3", "3e2")
    assert "expected 2 arguments" not in result.stderr
    result = run_cli("render", "-o", "/dev/null", "--size", "16", "16", "--window", "-inf", "3")
    assert result.returncode == 2 and "not a finite number" in result.stderr


def test_a_light_without_a_direction_or_with_nan_is_left_out_with_a_warning():
    # A directional light from a point to itself, at NaN or Inf, or with a
    # NaN intensity or colour: left out as a NaN positional light is (it was
    # taken as a headlight with an unrelated warning, or shaded black).
    from vtkmodules.vtkRenderingCore import vtkLight

    def zero(l):
        l.SetPosition(1.0, 1.0, 1.0)
        l.SetFocalPoint(1.0, 1.0, 1.0)

    nan = float("nan")
    breaks = [zero, lambda l: l.SetPosition(nan, 0.0, 0.0), lambda l: l.SetFocalPoint(float("inf"), 0, 0),
              lambda l: l.SetIntensity(nan), lambda l: l.SetColor(nan, 1.0, 1.0)]
    reference = scene().render()  # the headlight
    for brk in breaks:
        s = scene()
        warnings = []
        s.mapper.AddObserver(vtkCommand.WarningEvent, lambda o, e: warnings.append(e))
        light = vtkLight()
        light.SetLightTypeToSceneLight()
        light.SetPositional(0)
        light.SetPosition(0.0, -1.0, 0.0)
        light.SetFocalPoint(0.0, 0.0, 0.0)
        brk(light)
        s.ren.AddLight(light)
        img = s.render()
        np.testing.assert_array_equal(img, reference)
        assert len(warnings) == 1


def test_a_tiny_light_direction_is_a_direction():
    # (1e-320, 0, 0) is along x: normalized after scaling (its length underflowed to 0)
    lit = []
    for scale in (1.0, 1e-320):
        s = scene()
        directional(s.ren, (scale, 0.0, 0.0))
        lit.append(s.render())
    np.testing.assert_array_equal(lit[0], lit[1])
