"""The stability issue's extremes: each test checks a property that holds
at the extreme (a closed form, a symmetry, linearity, monotonicity, scale
invariance, continuity), so that it fails when the behaviour breaks, not
only when the renderer crashes. docs/stability.md lists every case."""
import math
import time

import numpy as np
import pytest
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

from slhelpers import Scene, paper_scattering, step_property, volume_from_array
from test_bad_input import Errors
from test_physics import directional, edges, positional, shadow_scene, symmetric_volume

from slitlight import scenes

FLT_MAX = float(np.finfo(np.float32).max)


def constant_scattering(c):
    f = vtkPiecewiseFunction()
    f.AddPoint(0.0, c)
    f.AddPoint(1.0, c)
    return f


def slab(depth, opacity, x=16, z=8, value=1.0, dtype=np.float32):
    """A homogeneous block `depth` voxels deep along the view (+y)."""
    s = Scene(volume_from_array(np.full((z, depth, x), value, dtype)),
              step_property(threshold=0.5, opacity=opacity, unit=1.0), x, z)
    return s


# --- absorption ------------------------------------------------------------


def test_zero_absorption_is_scattering_only_and_casts_no_shadow():
    # f_a = 0 everywhere: no shadows, so the light's direction and the
    # Shadows switch change nothing, and a column of N samples scattering
    # f_s each returns N f_s (step = unit distance).
    s = shadow_scene()
    s.vol.GetProperty().GetScalarOpacity().RemoveAllPoints()
    s.vol.GetProperty().GetScalarOpacity().AddPoint(0.0, 0.0)
    s.mapper.SetScatteringFunction(constant_scattering(0.01))
    light = directional(s.ren, (math.sin(math.radians(20)), math.cos(math.radians(20)), 0.0))
    lit = s.render()
    assert lit[..., 3].max() == 0.0  # nothing absorbs
    light.SetFocalPoint(1.0, 0.2, 0.0)  # from the side
    # (to float rounding: the side light's sweep and the direct pass sum in
    # different orders and precisions; measured 1.8e-7 apart)
    np.testing.assert_allclose(s.render(), lit, rtol=1e-6, atol=0)
    s.mapper.ShadowsOff()
    np.testing.assert_allclose(s.render(), lit, rtol=1e-6, atol=0)
    c = slab(16, 0.0)
    c.mapper.SetScatteringFunction(constant_scattering(0.01))
    directional(c.ren, (0.0, 1.0, 0.0))
    assert c.render()[4, 8, 0] == pytest.approx(16 * 0.01, rel=1e-6)


@pytest.mark.parametrize("travel", [(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)], ids=["headlight", "from the left"])
def test_full_absorption_shows_and_lights_only_the_first_plane(travel):
    # f_a = 1 everywhere: the view sees the first sample only (alpha 1) and
    # the light lights only the first voxels it meets; an opaque step lit
    # along the view returns half its light (the self-shadowing within a
    # step, 1 - a/2); lit across the view, through the columns beside it
    # and not through its own step (Renderer::LitAcross), all of it.
    s = slab(16, 1.0)
    directional(s.ren, travel)
    img = s.render()
    assert (img[..., 3] == 1.0).all()
    row = img[4, :, 0]
    if travel[1] >= abs(travel[0]):
        np.testing.assert_allclose(img[..., 0], 0.5, rtol=1e-6)  # every front sample is lit
    else:
        # light from the left: the front plane's first column takes it all
        assert row[0] == pytest.approx(1.0, rel=1e-6)
        assert (row[2:] == 0.0).all()


def homogeneous_column(opacity, n, light_travel, threads=0, precision="reference"):
    """precision: "reference" (DoublePrecision), "default" (the mapper's
    defaults: double accumulation) or "float" (DoubleAccumulation off)."""
    a = np.ones((2, n, 2), np.float32)
    s = Scene(volume_from_array(a), step_property(threshold=0.5, opacity=opacity, unit=1.0), 2, 2)
    s.mapper.SetNumberOfThreads(threads)
    if precision == "reference":
        s.mapper.SetDoublePrecision(1)
    elif precision == "float":
        s.mapper.SetDoubleAccumulation(0)
    directional(s.ren, light_travel)
    return s


def tiny_opacity_errors(alpha, precision, n=10000):
    """Relative errors against log-space accumulation in double: of the
    column's opacity 1 - (1 - a)^N; of its colour with a headlight,
    sum_k a (1 - a/2) (1 - a)^(2k); of its colour lit from behind, where every
    sample gets (1 - a)^(N - 1) in all: N a (1 - a/2) (1 - a)^(N - 1)."""
    log_t = math.log1p(-alpha)
    k = np.arange(n, dtype=np.float64)
    lit = alpha * (1 - alpha / 2)
    px = homogeneous_column(alpha, n, (0.0, 1.0, 0.0), precision=precision).render()[0, 0]
    back = homogeneous_column(alpha, n, (0.0, -1.0, 0.0), precision=precision).render()[0, 0]
    return np.abs([px[3] / -math.expm1(n * log_t) - 1.0,
                   px[0] / float(np.sum(lit * np.exp(2.0 * k * log_t))) - 1.0,
                   back[0] / (n * lit * math.exp((n - 1) * log_t)) - 1.0])


@pytest.mark.parametrize("precision", ["reference", "default"])
@pytest.mark.parametrize("alpha", [1e-7, 1e-5, 1e-3])
def test_tiny_opacity_over_ten_thousand_planes_follows_the_closed_form(alpha, precision):
    # View rays in double (the default since DoubleAccumulation; the light
    # rays stay float): measured 1.6e-4 at most.
    assert tiny_opacity_errors(alpha, precision).max() < 3e-4


@pytest.mark.parametrize("alpha", [
    pytest.param(1e-7, marks=pytest.mark.xfail(strict=True, reason="float view rays: 1 - 1e-7 rounds to "
                                               "1 - 1.19e-7, the opacity comes out 19% high")),
    1e-3])
def test_tiny_opacity_with_float_accumulation(alpha):
    # The documented limit of DoubleAccumulation off.
    assert tiny_opacity_errors(alpha, "float").max() < 3e-4


def test_transmittance_underflow_does_not_slow_the_kernel():
    # 10,000 planes of opacity 0.1: the transmittances underflow after ~800
    # planes. Denormal floats (10 to 100 times slower to compute with) are
    # flushed to zero, so this costs no more than an almost transparent column.
    def seconds(alpha):
        s = homogeneous_column(alpha, 10000, (0.0, 1.0, 0.0), threads=1)
        s.mapper.SetTerminationThreshold(0.0)
        s.render()
        t0 = time.perf_counter()
        for _ in range(3):
            img = s.render()
        return time.perf_counter() - t0, img

    light, _ = seconds(1e-4)
    heavy, img = seconds(0.1)
    assert img[0, 0, 3] == 1.0
    assert heavy < 3.0 * light + 0.05, (heavy, light)


# --- scattering and reflection ----------------------------------------------


def face_scene(shade=True):
    """Opaque (f_a = 1) block filling y >= 8 over every x and z: its face
    samples have the normal -y exactly, the viewer's direction."""
    a = np.zeros((6, 16, 16), np.float32)
    a[:, 8:, :] = 1.0
    prop = step_property(threshold=0.5, opacity=1.0, unit=1.0, shade=shade)
    return Scene(volume_from_array(a), prop, 16, 6)


@pytest.mark.parametrize("power", [0.0, 1.0, 10000.0])
@pytest.mark.parametrize("degrees", [0.0, 30.0])
def test_phong_terms_at_a_face_match_the_closed_form(degrees, power):
    # The first sample is opaque, lit with intensity 1 (of which an opaque
    # step keeps half, 1 - a/2), of normal n = -y: pixel = (Diffuse n.L +
    # Specular (n.h)^power) / 2 = (D cos(th) + S cos(th / 2)^power) / 2, VTK's
    # terms (the viewer looks along -n, so Blinn's half vector h is th / 2 from n).
    th = math.radians(degrees)
    s = face_scene()
    directional(s.ren, (math.sin(th), math.cos(th), 0.0))
    prop = s.vol.GetProperty()
    prop.SetSpecularPower(power)
    for d in (0.0, 1.0):
        for sp in (0.0, 1.0):
            prop.SetDiffuse(d)
            prop.SetSpecular(sp)
            img = s.render()
            expected = 0.5 * (d * math.cos(th) + sp * math.cos(th / 2.0) ** power)
            # columns whose light came in through empty space only
            np.testing.assert_allclose(img[:, 6:, 0], expected, rtol=1e-5, atol=1e-6)


def test_grazing_light_adds_no_diffuse_and_no_specular():
    # Light exactly along the face (n.L = 0): Diffuse and Specular change
    # nothing, whatever the power (VTK adds specular only where n.L > 0), and
    # power 0 gives no NaN.
    s = face_scene()
    directional(s.ren, (1.0, 0.0, 0.0))
    prop = s.vol.GetProperty()
    prop.SetDiffuse(0.0)
    prop.SetSpecular(0.0)
    base = s.render()
    prop.SetDiffuse(1.0)
    prop.SetSpecular(1.0)
    for power in (1.0, 10000.0):
        prop.SetSpecularPower(power)
        np.testing.assert_array_equal(s.render(), base)
    prop.SetSpecularPower(0.0)
    with_one = s.render()
    assert np.isfinite(with_one).all()
    np.testing.assert_array_equal(with_one, base)


def test_one_voxel_spike_is_symmetric_and_finite():
    # Central differences vanish at the spike's own voxel (zero gradient: no
    # reflection, no NaN); its neighbours reflect symmetrically.
    a = np.zeros((9, 9, 9), np.float32)
    a[4, 4, 4] = 1.0
    prop = step_property(threshold=0.2, opacity=0.5, unit=1.0, shade=True)
    prop.SetSpecular(1.0)
    prop.SetSpecularPower(10000.0)
    s = Scene(volume_from_array(a), prop, 15, 15)
    s.mapper.SetSampleDistance(0.25)  # samples between the voxels, where the gradient is not 0
    img = s.render()  # the headlight
    assert img[..., 0].max() > 0.1
    np.testing.assert_allclose(img, img[:, ::-1], atol=1e-6)
    np.testing.assert_allclose(img, img[::-1], atol=1e-6)


# --- the light -----------------------------------------------------------------


@pytest.mark.parametrize("where, position", [
    ("in front", (20.0, -10.0, 6.0)),
    ("on the front face", (20.0, 0.0, 6.0)),
    ("on the side face", (0.0, 12.0, 6.0)),
    # The sweeps start at the first line beyond the slit and absorb the
    # partial step to it first (it jumped by a step's absorption, 0.019,
    # as the slit crossed a line of samples or a column).
    ("inside", (16.0, 16.0, 6.0)),
    ("inside, on a column", (16.0, 16.3, 6.0)),
    ("inside, on a line", (16.3, 16.0, 6.0)),
    ("on the back face", (10.0, 31.0, 6.0)),
    ("behind, on a column", (10.0, 40.0, 6.0)),
])
def test_light_exactly_on_voxel_centres_is_continuous(where, position):
    # Integer x and y put the slit exactly on a column and a line of samples
    # (and on the volume's faces): it renders as a light a hair away does,
    # no decision flips at the exact position. (Measured at most 8.5e-4,
    # inside: a sample on a wedge's diagonal through the slit changes sweep;
    # else 2e-7.) The threshold is 0.29, not 0.3: from a slit on a column,
    # light rays cross the lines exactly half-way between voxels, where the
    # circle's edge interpolates to 0.3 = 0.6 / 2, and a step function's
    # edge flips with rounding (0.0087, nothing to do with the slit).
    def render(offset):
        prop = step_property(threshold=0.29, opacity=0.3, unit=1.0, shade=True)
        s = Scene(symmetric_volume(), prop, 48, 16)
        paper_scattering(s.mapper)
        positional(s.ren, (position[0] + offset, position[1] + offset, position[2]))
        return s.render()

    exact = render(0.0)
    assert exact[..., 0].max() > 0.01
    for offset in (1e-7, -1e-7):
        np.testing.assert_allclose(render(offset), exact, atol=2e-3)


def test_light_at_the_camera_is_the_headlight():
    # A positional light at the eye of a camera 1000 voxels away: its rays
    # diverge by less than 1e-2, so the slab's closed form holds to that.
    alpha, n = 0.1, 16
    s = slab(n, alpha)
    positional(s.ren, s.cam.GetPosition())
    q = (1 - alpha) ** 2
    expected = alpha * (1 - alpha / 2) * (1 - q ** n) / (1 - q)
    assert s.render()[4, 8, 0] == pytest.approx(expected, rel=1e-3)


def test_far_positional_light_tends_to_the_directional_image():
    th = math.radians(20.0)
    travel = (math.sin(th), math.cos(th), 0.0)
    d = shadow_scene()
    directional(d.ren, travel)
    ref = d.render()

    def far(distance):
        s = shadow_scene()
        c = s.centre
        positional(s.ren, (c[0] - distance * travel[0], c[1] - distance * travel[1], c[2]))
        return s.render()

    def shadow_edges(img):
        row = img[3, :, 0]
        return np.array(edges(row[28:50], row[50], 0.0))

    ref_edges = shadow_edges(ref)
    assert len(ref_edges) == 2
    # Near, the shadow is magnified; far, the slit's rays tend to the
    # directional light's (placed alike on the grid, RayBundle::Diverging):
    # the edges differ by the rays' divergence across the volume, about
    # width x depth / distance. Measured 0.079, 7.4e-3 and 7.3e-4 px at 1e4,
    # 1e5 and 1e6 (the rays used to be placed about the slit's middle
    # slope: up to 0.6 px off at any distance).
    near = shadow_edges(far(30.0))
    assert len(near) == 2 and near[1] - ref_edges[1] > 2.0
    for r in (1e4, 1e5, 1e6):
        assert np.abs(shadow_edges(far(r)) - ref_edges).max() < 1e3 / r
    # Beyond 1e6 volume diagonals the light is the directional one: just
    # before, the image is already that to 1e-5 (measured 3.3e-6).
    b = d.vol.GetMapper().GetInput().GetBounds()
    switch = 1e6 * math.sqrt(sum((b[2 * i + 1] - b[2 * i]) ** 2 for i in range(3)))
    np.testing.assert_allclose(far(0.99 * switch), ref, atol=1e-5)
    for r in (1.01 * switch, 1e9, 1e20, 1e100):  # exactly the directional light
        np.testing.assert_allclose(far(r), ref, atol=1e-6)


@pytest.mark.parametrize("spacing", [0.25, 1.0, 1.5, 2.0])
def test_symmetric_light_stays_symmetric_at_any_light_ray_spacing(spacing):
    # Rays are anchored on the grid's first column (so a light along the
    # columns renders as one) only where that is symmetric about the middle
    # too, else at the middle (RayBundle::Anchor): anchored on the column
    # alone, spacing 1.5 and 2 broke the mirror symmetry by 0.13 and 0.14.
    for y in (-20.0, 60.0):  # in front, behind
        s = Scene(symmetric_volume(), step_property(threshold=0.3, opacity=0.3, unit=1.0, shade=True), 48, 16)
        s.mapper.SetLightRaySpacing(spacing)
        paper_scattering(s.mapper)
        positional(s.ren, (s.centre[0], y, 6.0))
        img = s.render()
        assert img[..., 0].max() > 0.05
        np.testing.assert_allclose(img, img[:, ::-1], atol=1e-5)


def test_light_behind_a_slab_matches_the_closed_form():
    # Lit from behind, every sample gets the light through the samples behind
    # it, and the viewer sees it through those in front: N a (1 - a/2) (1 - a)^(N - 1).
    alpha, n = 0.1, 16
    expected = n * alpha * (1 - alpha / 2) * (1 - alpha) ** (n - 1)
    s = slab(n, alpha)
    directional(s.ren, (0.0, -1.0, 0.0))
    assert s.render()[4, 8, 0] == pytest.approx(expected, rel=1e-5)
    p = slab(n, alpha)
    positional(p.ren, (7.5, 1e4, 3.5))  # far behind, on the axis
    assert p.render()[4, 8, 0] == pytest.approx(expected, rel=1e-3)


def test_light_from_the_side_decays_across_the_columns():
    # Travelling along +x, column i is lit through i columns at every depth:
    # (1 - (1-a)^N) (1-a)^i, with no self-shadowing of a sample's own step
    # (1 - a/2 is a light's along the view; Renderer::LitAcross).
    alpha, n = 0.1, 16
    s = slab(n, alpha)
    directional(s.ren, (1.0, 0.0, 0.0))
    row = s.render()[4, :, 0]
    expected = (1 - (1 - alpha) ** n) * (1 - alpha) ** np.arange(16)
    np.testing.assert_allclose(row, expected, rtol=1e-5)


def test_intensity_zero_is_black_and_huge_intensities_stay_linear_then_saturate():
    s = shadow_scene()
    paper_scattering(s.mapper)  # (unshaded, VTK's colour is the light's transmittance alone)
    light = directional(s.ren, (0.3, 1.0, 0.0))
    one = s.render()
    light.SetIntensity(0.0)
    zero = s.render()
    assert (zero[..., :3] == 0.0).all()
    np.testing.assert_array_equal(zero[..., 3], one[..., 3])  # the volume still absorbs
    for intensity in (1e6, 1e30):
        light.SetIntensity(intensity)
        np.testing.assert_allclose(s.render()[..., :3], intensity * one[..., :3], rtol=1e-6)
    light.SetIntensity(1e39)  # beyond the float range: saturated, never Inf or black
    huge = s.render()
    assert np.isfinite(huge).all()
    lit = one[..., 0] > 0.1
    assert (huge[..., 0][lit] >= 1e37).all()


# --- geometry ------------------------------------------------------------------


def scaled_render(scale, origin=(0.0, 0.0, 0.0)):
    """The symmetric test volume with spacing `scale`, camera, light, sample
    and unit distances scaled alike, everything shifted by `origin`."""
    # a smooth blob: no normal exactly across the view, where the two-sided
    # normal's flip would hang on rounding
    z, y, x = np.mgrid[0:12, 0:32, 0:32].astype(np.float64)
    blob = np.exp(-((x - 13.0) ** 2 + (y - 16.0) ** 2) / 60.0 - (z - 5.0) ** 2 / 20.0)
    a = volume_from_array(blob.astype(np.float32), spacing=(scale,) * 3, origin=origin)
    # a ramp, not a step: a sample on a step's edge would flip with rounding
    prop = step_property(unit=scale, shade=True)
    prop.GetScalarOpacity().RemoveAllPoints()
    prop.GetScalarOpacity().AddPoint(0.0, 0.0)
    prop.GetScalarOpacity().AddPoint(1.0, 0.4)
    prop.SetSpecular(0.5)
    s = Scene(a, prop, 48, 16)
    s.mapper.SetSampleDistance(scale)
    c = [o + scale * x for o, x in zip(origin, (15.5, 15.5, 5.5))]
    cam = s.cam
    cam.SetFocalPoint(*c)
    cam.SetPosition(c[0], c[1] - 1000.0 * scale, c[2])
    cam.SetParallelScale(8.0 * scale)
    cam.SetClippingRange(1.0 * scale, 2000.0 * scale)
    positional(s.ren, (c[0] + 9.0 * scale, c[1] - 35.0 * scale, c[2]))
    return s.render()


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_spacing_scales_the_image_with_the_camera(scale):
    ref = scaled_render(1.0)
    assert ref[..., 0].max() > 0.1
    np.testing.assert_allclose(scaled_render(scale), ref, atol=1e-4)


def test_origin_far_from_zero_renders_the_same_image():
    ref = scaled_render(1.0)
    np.testing.assert_allclose(scaled_render(1.0, origin=(1e7, -1e7, 1e7)), ref, atol=1e-4)


@pytest.mark.parametrize("shape, width", [((1, 1, 1), 15), ((1, 1, 8), 16), ((1, 8, 8), 16)],
                         ids=["1x1x1", "8x1x1", "one slice 8x8x1"])
def test_degenerate_dimensions_follow_the_closed_form(shape, width):
    # A lone slice is seen half a voxel deep; a lone sample along the view
    # is one step of opacity: a voxel and a line have alpha = the opacity,
    # a slice 8 deep has 1 - (1 - a)^8.
    a = volume_from_array(np.ones(shape, np.float32))
    s = Scene(a, step_property(threshold=0.5, opacity=0.5, unit=1.0), width, 4)
    errors = Errors(s.mapper)
    img = s.render()
    assert not errors.messages
    depth = shape[1]
    covered = img[..., 3] > 0
    assert covered.any()
    np.testing.assert_allclose(img[..., 3][covered], 1 - 0.5 ** depth, rtol=1e-6)
    assert covered.sum() == 2 * min(shape[2], width)  # two rows (z = +-0.5) by the samples along x


def test_sheet_one_voxel_thick_renders_from_the_side_and_obliquely():
    # 1 x N x M (x has one sample): seen along x it shows its N x M samples at
    # one step of opacity each; seen obliquely (resliced) it stays finite.
    a = volume_from_array(np.ones((8, 8, 1), np.float32))
    s = Scene(a, step_property(threshold=0.5, opacity=0.5, unit=1.0), 16, 16)
    s.cam.Azimuth(90.0)
    img = s.render()
    covered = img[..., 3] > 0
    assert covered.sum() >= 49
    np.testing.assert_allclose(img[..., 3][covered], 0.5, rtol=1e-6)
    s.cam.Elevation(30.0)
    s.cam.OrthogonalizeViewUp()
    assert np.isfinite(s.render()).all()


@pytest.mark.parametrize("view", ["direct", "perspective", "tilted in place"])
@pytest.mark.parametrize("lone", ["x", "z"])
def test_lone_sample_is_one_voxel_thick_edge_on(lone, view):
    # One sample across x (a 1 x N x M sheet) or z (one slice), seen edge-on
    # along y: drawn one voxel thick (+-0.5), as the perspective path always
    # drew it, so the pixel line at a quarter voxel off the samples shows
    # with the 8 samples along y (it used to be zero thick across x, shown
    # only where a pixel column passed within 1e-6 of it). VTK's GPU mapper
    # gives it no thickness (invisible edge-on), the fixed-point mapper draws
    # no 1-thick volume at all (docs/stability.md).
    shape = (8, 8, 1) if lone == "x" else (1, 8, 8)
    a = volume_from_array(np.ones(shape, np.float32))
    b = a.GetBounds()
    centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    centre[0 if lone == "x" else 2] += 0.25  # pixel centres at -0.25 and 0.75 across the sheet
    s = Scene(a, step_property(threshold=0.5, opacity=0.5, unit=1.0), 16, 16, centre=centre)
    if view == "perspective":
        s.cam.ParallelProjectionOff()
        s.cam.SetViewAngle(math.degrees(2 * math.atan(8.0 / 1000.0)))
    elif view == "tilted in place":
        s.mapper.SetResliceObliqueViews(0)
        s.cam.Elevation(20.0 if lone == "x" else 0.0)  # the x sheet stays edge-on
        s.cam.Azimuth(0.0 if lone == "x" else 20.0)    # so does the lone slice
        s.cam.OrthogonalizeViewUp()
    img = s.render()
    covered = img[..., 3] > 0
    line = covered.any(axis=0) if lone == "x" else covered.any(axis=1)
    assert line.sum() == 1 and line[7]  # the pixel line at -0.25, not the one at 0.75
    alpha = img[..., 3][covered]
    if view == "direct":
        np.testing.assert_allclose(alpha, 1 - 0.5 ** 8, rtol=1e-6)
    else:
        # 6 to 8 samples per ray (measured: the perspective rows' fans, or
        # tilted planes, place the samples otherwise), fewer where a ray
        # leaves through the sheet's top or bottom edge
        assert 1 - 0.5 ** 6 - 1e-6 <= np.median(alpha) <= 1 - 0.5 ** 8 + 1e-6


@pytest.mark.parametrize("size", [(1, 64), (64, 1), (256, 2)])
def test_extreme_image_aspect_ratios_render(size):
    s = Scene(symmetric_volume(), step_property(threshold=0.3, opacity=0.3, unit=1.0, shade=True), *size)
    img = s.render()
    assert img.shape[:2] == (size[1], size[0])
    assert img[..., 3].max() > 0.0


def test_extreme_volume_aspect_ratio_renders_along_the_slice_axis():
    # 1e-3 : 1 : 1e3 spacing, 2 x 4 x 512 voxels: the paper's views render
    # (the slab's closed form across y), an oblique view gives one error.
    a = volume_from_array(np.ones((4, 4, 512), np.float32), spacing=(1.0, 1.0, 1e3))
    s = Scene(a, step_property(threshold=0.5, opacity=0.2, unit=1.0), 32, 8)
    img = s.render()
    assert img[4, 16, 3] == pytest.approx(1 - 0.8 ** 4, rel=1e-5)
    errors = Errors(s.mapper)
    s.cam.Elevation(30.0)
    s.cam.OrthogonalizeViewUp()
    s.cam.SetClippingRange(1.0, 1e7)
    assert s.mapper.RenderToImage(s.ren, s.vol) is None
    assert len(errors.messages) == 1 and "reslices" in errors.messages[0]


def rod_render(dims, preset, view, light):
    """A constant rod of dims (x, y, z) with a preset (tilted planes in
    place), 4 pixels per unit: its mapper, image (or None) and errors."""
    a = volume_from_array(np.ones(dims[::-1], np.float32))
    s = Scene(a, step_property(threshold=0.5, opacity=0.2, unit=1.0, shade=True), 32, 32)
    m = s.mapper
    m.SetPreset(getattr(m, "PRESET_" + preset))
    s.cam.SetParallelScale(4.0)
    if view == "azimuth 30":
        s.cam.Azimuth(30.0)
    elif view == "elevation 30":
        s.cam.Elevation(30.0)
        s.cam.OrthogonalizeViewUp()
    elif view == "perspective":
        s.cam.ParallelProjectionOff()
        s.cam.SetViewAngle(math.degrees(2 * math.atan(4.0 / s.cam.GetDistance())))
    s.cam.SetClippingRange(1.0, 2e4)
    if light == "positional":
        positional(s.ren, (s.centre[0] + 3.0, s.centre[1] - 20.0, s.centre[2] + 2.0))
    errors = Errors(m)
    out = m.RenderToImage(s.ren, s.vol)
    return m, (scenes.image_to_numpy(out) if out is not None else None), errors.messages


@pytest.mark.parametrize("preset", ["BALANCED", "ACCURATE"])
@pytest.mark.parametrize("dims", [(2, 2, 4000), (4000, 2, 2), (2, 4000, 2)], ids=["2x2x4000", "4000x2x2", "2x4000x2"])
def test_extreme_aspect_volumes_render_with_the_presets(dims, preset):
    # Rods one unit thick and 4000 long, the presets' in-place oblique path
    # (ResliceObliqueViews off), a headlight and a positional light (which
    # falls back to reslicing oblique views). Each image is finite and
    # bounded, seen face-on it is the closed form, and the opacity does not
    # depend on the light (it did: the reslice's padding, density 0, is this
    # constant rod's material, and it filled the rotated box: alpha 1.0 for
    # 0.28; and the sweeps followed thousands of rays outside the rod: 12 s).
    # (Slice planes, one column per voxel, put the rod's two columns where
    # an oblique view's chords through it are shorter than Balanced's step of
    # a voxel, and Fast's step of 2 voxels steps over it: obliquely these may
    # show nothing of it, as any ray caster at the data's resolution.)
    step = {"BALANCED": 1.0, "ACCURATE": 0.5}[preset]
    for view in ("front", "azimuth 30", "elevation 30", "perspective"):
        alphas = {}
        for light in ("headlight", "positional"):
            m, img, messages = rod_render(dims, preset, view, light)
            if img is None:
                # an oblique rod resliced at its smallest spacing: one clear error
                assert view == "elevation 30" and light == "positional" and dims[2] == 2, (view, light)
                assert len(messages) == 1 and "reslices" in messages[0]
                continue
            assert not messages, messages
            assert np.isfinite(img).all()
            alpha = img[..., 3]
            assert (alpha >= 0).all() and (alpha <= 1 + 1e-6).all()
            assert (img[..., :3] >= 0).all() and (img[..., :3] <= 2 * alpha[..., None] + 1e-5).all()
            if preset == "ACCURATE" or view in ("front", "perspective"):
                assert alpha.max() > 0.19, (view, light)  # the rod shows
            alphas[light] = alpha
        if "positional" in alphas and alphas["headlight"].sum() > 0:
            # the same opacity in all (measured 1.000; the padding made it 3.5)
            ratio = alphas["positional"].sum() / alphas["headlight"].sum()
            assert 0.98 < ratio < 1.02, (view, ratio)
        if view == "front":
            # across y: 4000 units deep (opaque), or 1 unit, floor(1 / step) + 1 samples
            if dims[1] == 4000:  # the ray stops once its transmittance is below the termination
                assert alphas["headlight"].max() >= 1 - m.GetTerminationThreshold()
            else:
                depth = (math.floor(1.0 / step) + 1) * step
                assert alphas["headlight"].max() == pytest.approx(1 - 0.8 ** depth, rel=1e-5)


# --- data ------------------------------------------------------------------------


@pytest.mark.parametrize("view", ["direct", "resliced", "perspective", "maximum"])
def test_nan_and_inf_voxels_are_the_minimum_everywhere(view):
    # The policy: NaN, +Inf and -Inf voxels count as the window's minimum
    # (and are left out of the default window), on every path.
    base = np.rint(symmetric_volume_array() * 100.0)
    bad = base.copy()
    bad[6, 16, 10:13] = [np.nan, np.inf, -np.inf]
    bad[3, 5, 5] = np.nan
    fixed = base.copy()
    fixed[np.isnan(bad) | np.isinf(bad)] = base.min()

    def render(a):
        prop = step_property(threshold=30.0, opacity=0.3, unit=1.0, shade=True, lo=0.0, hi=100.0)
        s = Scene(volume_from_array(a.astype(np.float32)), prop, 48, 16)
        if view == "resliced":
            s.cam.Elevation(25.0)
            s.cam.OrthogonalizeViewUp()
        elif view == "perspective":
            s.cam.ParallelProjectionOff()
            s.cam.SetViewAngle(1.0)
        elif view == "maximum":
            s.mapper.SetBlendModeToMaximumIntensity()
        positional(s.ren, (20.0, -30.0, 6.0))
        return s.render()

    img = render(bad)
    np.testing.assert_array_equal(img, render(fixed))
    assert img[..., 3].max() > 0.1


def symmetric_volume_array():
    from vtkmodules.util.numpy_support import vtk_to_numpy

    img = symmetric_volume()
    return vtk_to_numpy(img.GetPointData().GetScalars()).reshape(12, 32, 32).astype(np.float64)


@pytest.mark.parametrize("dtype", ["uint8", "int16", "float64"])
def test_constant_volume_has_a_window_of_zero_width_and_no_division_by_zero(dtype):
    # Every voxel 7 (or -7): the window is [7, 7]; the transfer functions are
    # read at 7 and the volume renders as the homogeneous slab it is.
    value = -7 if np.dtype(dtype).kind in "if" else 7
    alpha, n = 0.1, 16
    a = np.full((8, n, 16), value, dtype)
    prop = step_property(threshold=value - 0.5, opacity=alpha, unit=1.0, lo=value - 1.0, hi=value + 1.0)
    s = Scene(volume_from_array(a), prop, 16, 8)
    directional(s.ren, (0.0, 1.0, 0.0))
    q = (1 - alpha) ** 2
    img = s.render()
    assert img[4, 8, 0] == pytest.approx(alpha * (1 - alpha / 2) * (1 - q ** n) / (1 - q), rel=1e-5)
    assert img[4, 8, 3] == pytest.approx(1 - (1 - alpha) ** n, rel=1e-5)


# --- monotonicity ------------------------------------------------------------------


def two_material_scene(block_opacity, light):
    """shadow_scene's block (density 0.5, opacity `block_opacity`) before the
    plate (density 1, opacity 0.9: an opaque step scatters no explicit f_s),
    nearest sampling so they never mix."""
    a = np.zeros((6, 48, 64), np.float32)
    a[:, 10:13, 20:29] = 0.5
    a[:, 40:42, :] = 1.0
    prop = step_property(threshold=0.5, opacity=1.0, unit=1.0)
    f = prop.GetScalarOpacity()
    f.RemoveAllPoints()
    for x, y in ((0.0, 0.0), (0.4, 0.0), (0.45, block_opacity), (0.55, block_opacity), (0.6, 0.9), (1.0, 0.9)):
        f.AddPoint(x, y)
    prop.SetInterpolationTypeToNearest()
    s = Scene(volume_from_array(a), prop, 64, 6, centre=(32.0, 24.0, 2.5))
    f_s = vtkPiecewiseFunction()  # 0.5 in the block and the plate, 0 in empty space
    for x, y in ((0.0, 0.0), (0.4, 0.0), (0.45, 0.5), (1.0, 0.5)):
        f_s.AddPoint(x, y)
    s.mapper.SetScatteringFunction(f_s)
    light(s.ren)
    return s.render()[3, :, 0]


LIGHTS = {
    "directional": lambda ren: directional(ren, (math.sin(math.radians(20)), math.cos(math.radians(20)), 0.0)),
    "positional": lambda ren: positional(ren, (0.0, -30.0, 3.0)),
}


@pytest.mark.parametrize("light", sorted(LIGHTS))
def test_more_absorption_never_brightens_the_shadow(light):
    # The plate seen beside the block (columns 29 on) gets the light through
    # the block: raising the block's opacity never brightens any of it.
    rows = [two_material_scene(a, LIGHTS[light])[29:63] for a in (0.0, 0.1, 0.3, 0.6, 0.9, 1.0)]
    for weaker, stronger in zip(rows, rows[1:]):
        assert (stronger <= weaker + 1e-6).all()
    assert rows[-1].min() < 0.1 * rows[0].max()  # and the shadow is there


def test_moving_the_light_away_never_darkens_the_outside_of_the_shadow():
    # A slit moving away from the block along a line through it: its shadow
    # shrinks towards the directional one, so what was lit stays lit.
    th = math.radians(15.0)
    rows = []
    for distance in (25.0, 40.0, 80.0, 200.0, 1e3, 1e5):
        s = shadow_scene()
        positional(s.ren, (24.0 - distance * math.sin(th), 11.0 - distance * math.cos(th), 3.0))
        rows.append(s.render()[3, 29:63, 0])
    for near, far in zip(rows, rows[1:]):
        outside = near >= 0.999 * near.max()
        assert (far[outside] >= near[outside] - 1e-6).all()
    assert (rows[0] < 0.05).sum() > (rows[-1] < 0.05).sum()  # and the shadow did shrink


# --- random volumes ------------------------------------------------------------------


def test_seeded_random_volumes_render_finite_and_bounded():
    # Small random volumes, transfer functions, lights and views within the
    # documented ranges: every pixel is finite, alpha in [0, 1], and the
    # colour in [0, I ((1 + Diffuse + Specular + Ambient) alpha + f_s L)]
    # (each sample returns at most its opacity times that).
    rng = np.random.default_rng(20240607)
    for case in range(30):
        shape = tuple(int(v) for v in rng.integers(1, 12, size=3))
        a = rng.random(shape).astype(np.float32) * float(rng.choice([1.0, 1000.0]))
        image = volume_from_array(a, spacing=tuple(float(v) for v in rng.uniform(0.3, 3.0, 3)))
        hi = float(a.max()) if a.max() > 0 else 1.0
        prop = step_property(threshold=float(rng.uniform(0.1, 0.9)) * hi, opacity=float(rng.uniform(0, 1)),
                             unit=float(rng.uniform(0.2, 3)), shade=bool(rng.integers(2)), lo=0.0, hi=hi)
        diffuse, specular, ambient = (float(v) for v in rng.uniform(0, 1, 3))
        prop.SetDiffuse(diffuse)
        prop.SetSpecular(specular)
        prop.SetAmbient(ambient)
        prop.SetSpecularPower(float(rng.choice([0.0, 1.0, 10.0, 128.0, 10000.0])))
        if rng.integers(2):
            prop.SetInterpolationTypeToNearest()
        w, h = (int(v) for v in rng.integers(1, 24, 2))
        s = Scene(image, prop, w, h)
        fs = float(rng.uniform(0, 1)) if rng.integers(2) else 0.0
        if fs:
            s.mapper.SetScatteringFunction(constant_scattering(fs))
        s.mapper.SetShadows(int(rng.integers(2)))
        s.mapper.SetSampleDistance(float(rng.uniform(0.2, 2.0)))
        s.mapper.SetTerminationThreshold(float(rng.choice([0.0, 0.002, 0.1])))
        s.mapper.SetNumberOfThreads(int(rng.integers(0, 3)))
        s.cam.Azimuth(float(rng.uniform(-180, 180)))
        s.cam.Elevation(float(rng.choice([0.0, rng.uniform(-60, 60)])))
        s.cam.OrthogonalizeViewUp()
        if rng.integers(3) == 0:
            s.cam.ParallelProjectionOff()
            s.cam.SetViewAngle(float(rng.uniform(1, 3)))
        intensity = float(rng.uniform(0, 5))
        b = image.GetBounds()
        size = math.sqrt(sum((b[2 * i + 1] - b[2 * i]) ** 2 for i in range(3)))
        if rng.integers(2):
            light = positional(s.ren, tuple(float(v) for v in
                                            np.array(s.centre) + rng.uniform(-2, 2, 3) * (size + 1)), intensity)
        else:
            light = directional(s.ren, tuple(float(v) for v in rng.normal(size=3)), intensity)
        light.SetDiffuseColor(*(float(v) for v in rng.uniform(0, 1, 3)))
        errors = Errors(s.mapper)
        out = s.mapper.RenderToImage(s.ren, s.vol)
        assert out is not None and not [m for m in errors.messages if "ERROR" in m], (case, errors.messages)
        img = scenes.image_to_numpy(out)
        assert np.isfinite(img).all(), case
        alpha = img[..., 3]
        assert (alpha >= 0).all() and (alpha <= 1 + 1e-6).all(), case
        # no ray is longer than the diagonal, plus a step at either end and a lone slice's half voxel
        path = size + 2 * s.mapper.GetSampleDistance() + 1.0
        bound = intensity * (1 + diffuse + specular + ambient) * alpha \
            + intensity * fs * path / prop.GetScalarOpacityUnitDistance() + 1e-5
        assert (img[..., :3] >= 0).all(), case
        assert (img[..., :3] <= bound[..., None]).all(), case
