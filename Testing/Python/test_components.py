"""Dependent components (IndependentComponents off), as
vtkFixedPointVolumeRayCastMapper: 4 components are RGB + the opacity's
scalar, 2 components the colour function's scalar + the opacity's. The
colour tints every term but the specular highlight, so an image of a
constant colour c is c times the image of the opacity component alone with a
white colour function, in every path (shadows, shading, perspective,
oblique views resliced or tilted, nearest)."""
import numpy as np
import pytest
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction

from slhelpers import Scene, step_property, volume_from_array
from test_bad_input import Errors

RGB = (200, 100, 50)


def slab_alpha():
    """A block of alpha 255 in a zero border, indexed [z, y, x]."""
    a = np.zeros((12, 14, 16), np.uint8)
    a[2:-2, 3:-3, 2:-2] = 255
    return a


def image_of(components):
    """vtkImageData of a [z, y, x, n] array."""
    nz, ny, nx, n = components.shape
    img = vtkImageData()
    img.SetDimensions(nx, ny, nz)
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(components.reshape(-1, n)), deep=1))
    return img


def rgba_slab():
    a = slab_alpha()
    rgb = [np.full_like(a, v) for v in RGB]
    return image_of(np.stack(rgb + [a], axis=-1))


def dependent(prop):
    prop.IndependentComponentsOff()
    return prop


def alpha_property(shade=False):
    """Opacity 0.3 from alpha 128 up (scalars 0..255), white."""
    return step_property(threshold=128.0, opacity=0.3, shade=shade, lo=0.0, hi=255.0)


def render(image, prop, setup=None, camera=None):
    s = Scene(image, prop, 40, 32, mapper_setup=setup)
    if camera:
        camera(s.cam)
        s.ren.ResetCameraClippingRange()
    return s.render()


def no_shadows(m):
    m.SetShadows(0)


def test_rgba_slab_is_its_colour_times_its_opacity():
    # VTK's unshaded emission-absorption (shadows off): rgb = c (1 - T), alpha = 1 - T.
    img = render(rgba_slab(), dependent(alpha_property()), no_shadows)
    alpha = img[..., 3]
    assert alpha.max() > 0.5
    for c in range(3):
        np.testing.assert_allclose(img[..., c], RGB[c] / 255.0 * alpha, atol=1e-4)
    # the opacity is the fourth component's, as one component
    one = render(volume_from_array(slab_alpha()), alpha_property(), no_shadows)
    np.testing.assert_allclose(alpha, one[..., 3], atol=1e-6)


def oblique(cam):
    cam.Azimuth(25.0)
    cam.Elevation(20.0)
    cam.OrthogonalizeViewUp()


def perspective(cam):
    cam.ParallelProjectionOff()
    cam.SetViewAngle(30.0)
    cam.Azimuth(15.0)
    cam.Elevation(10.0)
    cam.Dolly(30.0)


def light_beside(s):
    """Shadows from a positional light beside the volume (the swept pass)."""
    from vtkmodules.vtkRenderingCore import vtkLight

    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(1)
    light.SetPosition(60.0, 6.0, 6.0)
    light.SetFocalPoint(7.5, 6.5, 5.5)
    s.ren.AddLight(light)


CASES = {
    "unshaded": dict(),
    "shadows": dict(shadows=True),
    "shaded shadows": dict(shade=True, shadows=True),
    "shaded, shadows off": dict(shade=True),
    "nearest": dict(shadows=True, nearest=True),
    "oblique, tilted in place": dict(shade=True, camera=oblique),
    "oblique, resliced": dict(shade=True, shadows=True, camera=oblique, reslice=True),
    "perspective": dict(shade=True, shadows=True, camera=perspective),
    "light beside": dict(shade=True, shadows=True, light=True),
    "gradient opacity": dict(shade=True, shadows=True, go=True),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_constant_colour_tints_the_opacity_components_white_image(case):
    # Every term but the specular (0 here) is times the colour; the colour
    # does not change the light's absorption (shadows).
    kw = CASES[case]

    def setup(m):
        m.SetShadows(1 if kw.get("shadows") else 0)
        m.SetResliceObliqueViews(1 if kw.get("reslice") else 0)

    def prop():
        p = alpha_property(shade=kw.get("shade", False))
        p.SetAmbient(0.2)
        if kw.get("nearest"):
            p.SetInterpolationTypeToNearest()
        if kw.get("go"):
            g = vtkPiecewiseFunction()  # of the last component's gradient
            g.AddPoint(0.0, 0.2)
            g.AddPoint(60.0, 1.0)
            p.SetGradientOpacity(g)
        return p

    images = []
    for image, p in ((rgba_slab(), dependent(prop())), (volume_from_array(slab_alpha()), prop())):
        s = Scene(image, p, 40, 32, mapper_setup=setup)
        if kw.get("camera"):
            kw["camera"](s.cam)
            s.ren.ResetCameraClippingRange()
        if kw.get("light"):
            light_beside(s)
        images.append(s.render())
        assert s.mapper.GetLastRenderWasDirect() == (not kw.get("reslice")), case
    coloured, white = images
    assert white[..., 3].max() > 0.2
    np.testing.assert_allclose(coloured[..., 3], white[..., 3], atol=1e-6)
    for c in range(3):
        np.testing.assert_allclose(coloured[..., c], RGB[c] / 255.0 * white[..., c], atol=1e-4)


def test_the_specular_highlight_is_not_tinted():
    # Colour (1, 0, 0): green is the specular term alone, as in the one-component
    # image of the specular term alone (Ambient and Diffuse 0).
    a = slab_alpha()
    red = image_of(np.stack([np.full_like(a, 255), 0 * a, 0 * a, a], axis=-1))

    def prop(diffuse):
        p = alpha_property(shade=True)
        p.SetAmbient(0.0)
        p.SetDiffuse(diffuse)
        p.SetSpecular(0.5)
        p.SetSpecularPower(10.0)
        return p

    coloured = render(red, dependent(prop(0.8)))
    specular = render(volume_from_array(a), prop(0.0))
    assert specular[..., 1].max() > 0.01
    np.testing.assert_allclose(coloured[..., 1], specular[..., 1], atol=1e-5)
    assert (coloured[..., 0] >= coloured[..., 1] - 1e-6).all()


def test_two_components_take_the_colour_function_of_component_0():
    # Component 0 runs 0..1 across x, component 1 is a slab: each column's
    # colour (rgb / alpha) is the colour function at its x.
    nx = 16
    a = slab_alpha().astype(np.float32) / 255.0
    x = np.broadcast_to(np.arange(nx, dtype=np.float32) / (nx - 1), a.shape)
    p = step_property(threshold=0.5, opacity=0.3)
    c = p.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 0.0, 0.2, 1.0)
    c.AddRGBPoint(1.0, 1.0, 0.2, 0.0)
    s = Scene(image_of(np.stack([x, a], axis=-1)), dependent(p), 40, 32, mapper_setup=no_shadows)
    img = s.render()
    seen = 0
    for i in range(s.width):
        xi = s.pixel_x(i)
        column = img[:, i]
        lit = column[:, 3] > 0.05
        if not (0.0 <= xi <= nx - 1) or not lit.any():
            continue
        f = xi / (nx - 1)
        expected = np.array([f, 0.2, 1.0 - f])
        np.testing.assert_allclose(column[lit, :3] / column[lit, 3:4], np.broadcast_to(expected, (lit.sum(), 3)),
                                   atol=1e-3)
        seen += 1
    assert seen >= 10


def test_other_dependent_counts_and_projection_blends_are_refused():
    a = slab_alpha()
    s = Scene(image_of(np.stack([a, a, a], axis=-1)), dependent(alpha_property()), 8, 8)
    errors = Errors(s.mapper)
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert "2 (colour, opacity) or 4 (RGB, opacity)" in errors.messages[-1]
    s = Scene(rgba_slab(), dependent(alpha_property()), 8, 8)
    errors = Errors(s.mapper)
    for blend in ("AverageIntensity", "Additive"):
        getattr(s.mapper, "SetBlendModeTo" + blend)()
        assert s.mapper.RenderToImage(s.ren, s.vol) is None
        assert "composite, maximum and minimum intensity blend modes only" in errors.messages[-1]
    s.mapper.SetBlendModeToComposite()
    assert s.mapper.RenderToImage(s.ren, s.vol) is not None


@pytest.mark.parametrize("blend", ["MaximumIntensity", "MinimumIntensity"])
def test_projections_take_the_colour_of_the_chosen_sample(blend):
    # Alpha 130 in front (y < 7), colour RGB; 255 behind, colour reversed. Both
    # are of opacity 0.3 (unlit, uncorrected): the maximum shows the back's colour,
    # the minimum the front's.
    a = np.full((12, 14, 16), 255, np.uint8)
    a[:, :7] = 130
    rgb = np.stack([np.full_like(a, v) for v in RGB], axis=-1)
    rgb[:, 7:] = rgb[:, 7:, :, ::-1]
    image = image_of(np.concatenate([rgb, a[..., None]], axis=-1))
    img = render(image, dependent(alpha_property()), lambda m: getattr(m, "SetBlendModeTo" + blend)())
    inside = img[..., 3] > 0
    assert inside.sum() > 100
    np.testing.assert_allclose(img[..., 3][inside], 0.3, atol=1e-6)
    colour = RGB[::-1] if blend == "MaximumIntensity" else RGB
    for c in range(3):
        np.testing.assert_allclose(img[..., c][inside], colour[c] / 255.0 * 0.3, atol=1e-4)


@pytest.mark.parametrize("camera", [oblique, perspective])
def test_projections_carry_the_colour_resliced_and_in_perspective(camera):
    def setup(m):
        m.SetBlendModeToMaximumIntensity()

    img = render(rgba_slab(), dependent(alpha_property()), setup, camera)
    inside = img[..., 3] > 0.29
    assert inside.sum() > 20
    for c in range(3):
        np.testing.assert_allclose(img[..., c][inside], RGB[c] / 255.0 * img[..., 3][inside], atol=1e-4)


def test_the_colour_follows_the_colour_function_and_the_property_between_renders():
    # The colour array is cached: rebuilt when the colour function changes, dropped
    # when the property turns independent again.
    a = slab_alpha().astype(np.float32) / 255.0
    p = step_property(threshold=0.5, opacity=0.3)
    s = Scene(image_of(np.stack([np.full_like(a, 0.5), a], axis=-1)), dependent(p), 40, 32, mapper_setup=no_shadows)
    c = p.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 1.0, 0.0, 0.0)
    c.AddRGBPoint(1.0, 1.0, 0.0, 0.0)
    red = s.render()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 0.0, 1.0, 0.0)
    c.AddRGBPoint(1.0, 0.0, 1.0, 0.0)
    green = s.render()
    assert red[..., 0].max() > 0.2 and red[..., 1].max() == 0.0
    np.testing.assert_array_equal(green[..., 1], red[..., 0])
    assert green[..., 0].max() == 0.0
    p.IndependentComponentsOn()
    p.SetScalarOpacity(1, p.GetScalarOpacity(0))  # (independent: component 1's own functions)
    p.SetColor(1, c)
    p.SetComponentWeight(0, 0.0)
    p.SetComponentWeight(1, 1.0)
    np.testing.assert_array_equal(s.render()[..., 1], green[..., 1])  # the slab, now in the green function
