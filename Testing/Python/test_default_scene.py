"""The first picture: the command line's default scene (the phantom, no
scene arguments) shows a cast shadow a user sees, in VTK's look.

The phantom's nose casts its shadow onto the right cheek under the default
light (45 degrees beside the view, from the front left). Regions are in the
phantom's head coordinates (vtkSlitLightHeadPhantom: x to the viewer's
right, z up, 1 = 127 mm on the default 128 x 128 x 113 volume of 2 mm
voxels). The scene is built by the command line's own build_scene; the plane
sampling and reslicing are set explicitly so that the geometry does not
depend on the mapper's defaults. Measured values (256 x 256, commit of this
file) are in the comments.
"""
import numpy as np
import pytest

from slitlight import cli, scenes

SIZE = 256
HEAD_UNIT = 127.0  # mm per head coordinate on the default phantom
# Beside the nose at mid-height, right (in the shadow) and its mirror (lit).
RIGHT_CHEEK = (0.04, 0.10, -0.20, -0.05)
LEFT_CHEEK = (-0.10, -0.04, -0.20, -0.05)
# Where the shadow ends at the nose's mid-height (z = -0.12): the line along
# the 45-degree light that grazes the nose's section (x / 0.075)^2 +
# ((y + 0.80) / 0.15)^2 = 1 touches it at (0.034, -0.934) and meets the face
# (y = -0.821 (1 - (x / 0.72)^2)^(1/2)) at x = 0.157.
SHADOW_EDGE = 0.157


def light_direction(degrees):
    """The default light's direction, turned `degrees` towards the viewer's right
    (negative: from the front right)."""
    ren, _ = scenes.make_renderer(8, 8)
    return cli.default_light_direction(scenes.look_at_volume(ren, scenes.phantom()), degrees)


def render(shadows=True, degrees=None, ambient=None):
    """The default scene's grey image (row 0 at the bottom) and its renderer."""
    argv = ["render", "-o", "unused.png", "--size", str(SIZE), str(SIZE),
            "--shadows", "on" if shadows else "off"]
    if degrees is not None:
        argv += ["--light-direction", *map(str, light_direction(degrees))]
    if ambient is not None:
        argv += ["--ambient", str(ambient)]
    ren, _win, vol, mapper = cli.build_scene(cli.build_parser().parse_args(argv))
    mapper.SetPlaneSampling(mapper.PIXEL_PLANES)
    mapper.SetResliceObliqueViews(1)
    image = mapper.RenderToImage(ren, vol)
    assert image is not None
    return scenes.image_to_numpy(image)[..., :3].mean(-1), ren


def region(img, ren, box):
    """Mean of img over the head-coordinate box (x0, x1, z0, z1)."""
    x0, x1, z0, z1 = box
    s = ren.GetActiveCamera().GetParallelScale()

    def pixel(h):  # the view is centred on the head's centre and spans +- s (mm) over SIZE pixels
        return int(round((HEAD_UNIT * h + s) / (2 * s) * SIZE))

    rows, cols = slice(pixel(z0), pixel(z1)), slice(pixel(x0), pixel(x1))
    part = img[rows, cols]
    assert part.size >= 20
    return float(part.mean())


@pytest.fixture(scope="module")
def direct():
    """The light's own terms (Ambient 0), shadows on and off, light from either side."""
    return {(on, deg): render(on, deg, ambient=0.0) for on in (True, False) for deg in (45.0, -45.0)}


def test_the_nose_casts_a_shadow_on_the_cheek(direct):
    on, ren = direct[True, 45.0]
    off, _ = direct[False, 45.0]
    # Shadows off the right cheek faces the light (not an attached shadow):
    # measured 0.386 of direct light.
    assert region(off, ren, RIGHT_CHEEK) > 0.25
    # Shadows on, the nose takes it all (measured 0.001: < 1 % of it) ...
    assert region(on, ren, RIGHT_CHEEK) < 0.05 * region(off, ren, RIGHT_CHEEK)
    # ... while the lit cheek keeps its light, less the skin's own absorption
    # (a surface lit by the light it absorbs returns about half: 0.514 / 0.890).
    assert region(on, ren, LEFT_CHEEK) > 0.45 * region(off, ren, LEFT_CHEEK)
    # and the shadow ends where the grazing ray meets the face (measured 0.159 either side; 0.099 with the light at 30 degrees).
    assert shadow_edge(on, ren, +1) == pytest.approx(SHADOW_EDGE, abs=0.025)


def shadow_edge(img, ren, side):
    """|head x| where the direct light beside the nose (side +1: to the right,
    -1: to the left) first rises to half of what it is just beyond the
    shadow, at the nose's mid-height."""
    s = ren.GetActiveCamera().GetParallelScale()
    x = ((np.arange(SIZE) + 0.5) / SIZE * 2 * s - s) / HEAD_UNIT  # pixel centres
    rows = slice(*(int(round((HEAD_UNIT * z + s) / (2 * s) * SIZE)) for z in (-0.14, -0.10)))
    light = img[rows].mean(0)
    d = side * x
    beyond = light[(d > SHADOW_EDGE + 0.02) & (d < SHADOW_EDGE + 0.06)].max()
    candidates = np.flatnonzero((d > 0.04) & (light > 0.5 * beyond))
    return float(np.min(d[candidates]))


def test_the_shadow_moves_with_the_light(direct):
    """The phantom is left-right symmetric: a light from the front right casts
    the nose's shadow on the left cheek and lights the right one."""
    on, ren = direct[True, -45.0]
    off, _ = direct[False, -45.0]
    assert region(on, ren, LEFT_CHEEK) < 0.05 * region(off, ren, LEFT_CHEEK)
    assert region(on, ren, RIGHT_CHEEK) > 0.45 * region(off, ren, RIGHT_CHEEK)
    assert shadow_edge(on, ren, -1) == pytest.approx(SHADOW_EDGE, abs=0.025)
    # the mirror image of the other side's (to a pixel's rounding of the boxes)
    mirrored = direct[True, 45.0][0][:, ::-1]
    assert np.abs(on - mirrored).mean() < 0.01


def test_the_shadow_is_not_black_and_the_lit_side_is_brighter():
    """VTK's look: the ambient term is unshadowed, so the shadow shows the cheek
    (measured 0.201, Ambient 0.2 of an opaque white surface) and the lit cheek
    beside it is several times brighter (0.714)."""
    img, ren = render()
    shadow, lit = region(img, ren, RIGHT_CHEEK), region(img, ren, LEFT_CHEEK)
    assert 0.15 < shadow < 0.25
    assert lit > 2.5 * shadow
    assert np.isfinite(img).all()
