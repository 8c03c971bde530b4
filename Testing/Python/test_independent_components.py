"""Several weighted independent components (IndependentComponents on, two to
four components of weight above 0), combined per sample as
vtkFixedPointVolumeRayCastMapper combines them: component c's interpolated
scalar through its own transfer functions, weight and material gives an
opacity a_c and the light it returns e_c; the sample's opacity is
sum(a_c^2) / sum(a_c), its light sum(e_c), clamped to 1. The slit light is
absorbed by the combined opacity (shadows). test_vtk_behaviours.py holds it
against the fixed-point mapper."""
import numpy as np
import pytest
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

from slhelpers import Scene, scenes, step_property
from test_bad_input import Errors
from test_dropin import ball_image

N = 20


def image_of(parts):
    """vtkImageData of components given as [z, y, x] arrays."""
    a = np.stack(parts, axis=-1).astype(np.float32)
    nz, ny, nx, n = a.shape
    img = vtkImageData()
    img.SetDimensions(nx, ny, nz)
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(a.reshape(-1, n)), deep=1))
    return img


def give(prop, c, opacity, rgb, weight, material=None, threshold=0.3):
    """Component c: opacity `opacity` above threshold (scalars 0..1), colour rgb."""
    o = vtkPiecewiseFunction()
    o.AddPoint(0.0, 0.0)
    o.AddPoint(threshold - 1e-6, 0.0)
    o.AddPoint(threshold, opacity)
    o.AddPoint(1.0, opacity)
    col = vtkColorTransferFunction()
    col.AddRGBPoint(0.0, *rgb)
    col.AddRGBPoint(1.0, *rgb)
    prop.SetScalarOpacity(c, o)
    prop.SetColor(c, col)
    prop.SetComponentWeight(c, weight)
    if material:
        ambient, diffuse, specular, power = material
        prop.SetAmbient(c, ambient)
        prop.SetDiffuse(c, diffuse)
        prop.SetSpecular(c, specular)
        prop.SetSpecularPower(c, power)


def independent(shade=False):
    p = step_property(threshold=0.3, opacity=0.3, shade=shade)
    p.IndependentComponentsOn()
    for c in range(4):
        p.SetComponentWeight(c, 0.0)
        p.SetShade(c, int(shade))  # (FP: component 0's decides; one weighted component: its own)
    return p


def light_beside(s):
    scenes.add_light(s.ren, position=(80.0, 0.0, 12.0))


def oblique(s):
    s.mapper.SetResliceObliqueViews(1)  # (as several components always do)
    s.cam.Azimuth(25.0)
    s.cam.Elevation(20.0)
    s.cam.OrthogonalizeViewUp()
    s.ren.ResetCameraClippingRange()


def render(image, prop, shadows=True, setup=None):
    def mapper_setup(m):
        m.SetShadows(int(shadows))

    s = Scene(image, prop, 40, 32, mapper_setup=mapper_setup)
    if setup:
        setup(s)
    return s.render(), s


# The light crosses the voxels' combined opacity, interpolated, where one
# component's light crosses the opacity of its interpolated scalar: where a
# light ray grazes the edge of the step function they differ (`edge`: the
# largest and the mean difference allowed, measured 0.023 / 1.7e-4 beside
# (0.014 / 1.5e-4 before the light rays were anchored on the plane's middle
# line: where a ray grazes the edge moved), 0.055 / 8.9e-4 resliced).
EXACT = (1e-4, 1e-5)
CASES = {
    "unshaded": dict(shadows=False),
    "headlight shadows": dict(),
    "shaded, headlight shadows": dict(shade=True),
    "shaded, light beside": dict(shade=True, setup=light_beside, edge=(0.03, 3e-4)),
    "oblique, resliced": dict(shade=True, setup=oblique, edge=(0.07, 1.5e-3)),
    "oblique, resliced, shadows off": dict(shade=True, setup=oblique, shadows=False),
    "nearest": dict(nearest=True, setup=light_beside),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_component_that_is_transparent_everywhere_changes_nothing(case):
    # (ball, 0) with both weighted is the ball alone (one weighted component):
    # the same opacity, light, shading and shadow, in every path.
    kw = CASES[case]
    ball = ball_image(N)
    mat = (0.2, 0.7, 0.4, 12.0)

    def prop(weights):
        p = independent(kw.get("shade", False))
        give(p, 0, 0.3, (1.0, 0.6, 0.3), weights[0], mat)
        give(p, 1, 0.8, (0.2, 0.5, 1.0), weights[1], (0.5, 0.1, 0.9, 3.0))
        if kw.get("nearest"):
            p.SetInterpolationTypeToNearest()
        return p

    image = image_of([ball, np.zeros_like(ball)])
    both, s = render(image, prop((0.7, 0.9)), kw.get("shadows", True), kw.get("setup"))
    one, _ = render(image, prop((0.7, 0.0)), kw.get("shadows", True), kw.get("setup"))
    assert one[..., 3].max() > 0.5
    assert s.mapper.GetLastRenderWasDirect() == (kw.get("setup") is not oblique)
    most, mean = kw.get("edge", EXACT)
    d = np.abs(both - one)
    assert d.max() <= most and d.mean() <= mean, (d.max(), d.mean())


def test_the_sample_combines_the_components_as_the_fixed_point_mapper():
    # Two overlapping slabs of constant opacity (step functions, step = unit
    # distance, unshaded, no shadows): every sample has opacity
    # a = (a0^2 + a1^2) / (a0 + a1) and light a0 c0 + a1 c1, so each pixel's
    # colour / alpha is (a0 c0 + a1 c1) / a and its alpha 1 - (1 - a)^n.
    slab = np.zeros((N, N, N), np.float32)
    slab[4:16, 5:15, 4:16] = 1.0
    a0, a1, w0, w1 = 0.4, 0.5, 1.0, 0.6
    c0, c1 = np.array([1.0, 0.2, 0.1]), np.array([0.1, 0.3, 0.9])
    p = independent()
    give(p, 0, a0, c0, w0)
    give(p, 1, a1, c1, w1)
    img, _ = render(image_of([slab, slab]), p, shadows=False)
    e0, e1 = a0 * w0, a1 * w1
    a = (e0 * e0 + e1 * e1) / (e0 + e1)
    colour = (e0 * c0 + e1 * c1) / a
    inside = img[..., 3] > 0.1
    assert inside.sum() > 50
    for c in range(3):
        np.testing.assert_allclose(img[..., c][inside] / img[..., 3][inside], colour[c], rtol=1e-4)
    # the slab is 10 samples deep (9 steps between its faces, and the partial ones)
    depths = np.log1p(-img[..., 3][inside]) / np.log1p(-a)
    assert np.abs(depths - np.rint(depths)).max() < 1e-3 and np.rint(depths).max() >= 9


def test_each_component_takes_its_own_functions_weight_and_material():
    # Two balls side by side, each its own component: every image column sees one
    # of them, as the one weighted component renders it (shaded, its own Ambient,
    # Diffuse, Specular, power, colour, opacity and weight).
    left, right = np.zeros((N, N, 2 * N), np.float32), np.zeros((N, N, 2 * N), np.float32)
    left[..., :N] = ball_image(N)
    right[..., N:] = ball_image(N)
    image = image_of([left, right])
    mats = ((0.3, 0.6, 0.0, 1.0), (0.05, 0.9, 0.7, 30.0))

    def prop(weights):
        p = independent(shade=True)
        give(p, 0, 0.3, (1.0, 0.6, 0.3), weights[0], mats[0])
        give(p, 1, 0.6, (0.2, 0.5, 1.0), weights[1], mats[1], threshold=0.5)
        return p

    def scene(weights):
        s = Scene(image, prop(weights), 64, 32, mapper_setup=lambda m: m.SetShadows(0))
        return s.render(), s

    both, s = scene((0.8, 0.5))
    first, _ = scene((0.8, 0.0))
    second, _ = scene((0.0, 0.5))
    x = np.array([s.pixel_x(i) for i in range(s.width)])
    for img, columns in ((first, x < N - 0.5), (second, x > N - 0.5)):
        assert img[:, columns, 3].max() > 0.3
        np.testing.assert_allclose(both[:, columns], img[:, columns], atol=2e-5)


def test_a_component_casts_its_shadow_on_another():
    # A dark slab (component 1) between a light beside and a ball (component
    # 0): the ball is darker than with the slab transparent, by the slab's
    # transmittance; with shadows off the slab changes nothing on the ball.
    ball = np.zeros((N, N, 2 * N), np.float32)
    ball[..., :N] = ball_image(N)
    slab = np.zeros_like(ball)
    slab[..., 26:30] = 1.0  # (all of y and z: every light ray to the ball crosses it)

    def lit(slab_opacity, shadows):
        p = independent(shade=True)
        give(p, 0, 0.3, (1.0, 1.0, 1.0), 1.0, (0.0, 1.0, 0.0, 1.0))
        give(p, 1, slab_opacity, (0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0, 1.0))
        s = Scene(image_of([ball, slab]), p, 64, 32, mapper_setup=lambda m: m.SetShadows(int(shadows)))
        scenes.add_light(s.ren, direction=(-1.0, 0.0, 0.0))  # from +x
        img = s.render()
        columns = np.array([s.pixel_x(i) < N - 0.5 for i in range(s.width)])
        return img[:, columns, :3].sum()

    bare, shadowed = lit(1e-6, True), lit(0.5, True)
    assert bare > 1.0
    # four voxels of opacity 0.5 at the unit distance transmit 1/16 (their faces: a little more)
    assert shadowed < 0.15 * bare
    assert lit(0.5, False) == pytest.approx(lit(1e-6, False), rel=1e-6)


def test_weights_can_change_between_renders():
    # The caches (densities, the combined opacity, tables, reslices) follow the
    # weights: one mapper's images are those of fresh mappers.
    ball = ball_image(N)
    image = image_of([ball, ball[::-1], ball[:, ::-1]])
    p = independent(shade=True)
    for c, rgb in enumerate([(1.0, 0.3, 0.3), (0.3, 1.0, 0.3), (0.3, 0.3, 1.0)]):
        give(p, c, 0.3, rgb, 0.0, (0.1, 0.8, 0.3, 10.0))

    def fresh():
        return render(image, p, setup=oblique)[0]

    s = Scene(image, p, 40, 32)
    oblique(s)
    for weights in ((1.0, 0.5, 0.0), (1.0, 0.0, 0.0), (0.2, 0.5, 1.0), (1.0, 0.5, 0.0), (0.0, 0.0, 0.7)):
        for c, w in enumerate(weights):
            p.SetComponentWeight(c, w)
        np.testing.assert_array_equal(s.render(), fresh(), err_msg=str(weights))


def test_four_components():
    ball = ball_image(N)
    parts = [ball * (np.arange(N) < 10), ball * (np.arange(N) >= 10), ball[::-1], ball[:, ::-1]]
    p = independent(shade=True)
    for c in range(4):
        give(p, c, 0.3, (1.0, 0.5, 0.25 * c), (1.0, 0.5, 0.8, 0.3)[c])
    img, _ = render(image_of(parts), p, setup=light_beside)
    assert img[..., 3].max() > 0.5 and np.isfinite(img).all()


def test_what_is_not_supported_yet_is_refused():
    ball = ball_image(N)
    p = independent()
    give(p, 0, 0.3, (1.0, 0.6, 0.3), 1.0)
    give(p, 1, 0.3, (0.2, 0.5, 1.0), 0.5)
    s = Scene(image_of([ball, ball[::-1]]), p, 16, 16)
    errors = Errors(s.mapper)
    s.mapper.SetBlendModeToMaximumIntensity()
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert "composite blend mode only" in errors.messages[-1]
    s.mapper.SetBlendModeToComposite()
    s.cam.ParallelProjectionOff()
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert "parallel camera only" in errors.messages[-1]
    s.cam.ParallelProjectionOn()
    g = vtkPiecewiseFunction()
    g.AddPoint(0.0, 0.2)
    g.AddPoint(1.0, 1.0)
    p.SetGradientOpacity(1, g)
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert "gradient opacity" in errors.messages[-1]
    p.SetComponentWeight(1, 0.0)  # one weighted component: its gradient opacity does not count
    assert s.mapper.RenderToImage(s.ren, s.vol) is not None
    p.SetComponentWeight(0, 0.0)
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert "all of weight 0" in errors.messages[-1]
