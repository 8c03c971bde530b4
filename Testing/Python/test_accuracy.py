"""The accuracy of the speed-and-accuracy knobs and presets against the
REFERENCE preset (docs/accuracy.md), on a small scene: the head phantom
48^3 (1 world unit per voxel) into 96x96, azimuth 10 degrees, the paper's
soft-tissue transfer functions, shading and shadows on, the headlight.

Errors are slitlight.quality.image_error's, in display terms (full scale 1).
The bounds were measured on this scene (values in the comments; the
measurements are deterministic: the image is the same bit for bit for any
number of threads) and carry a margin of about 1.5x.
"""
import math

import numpy as np
import pytest

from slitlight import scenes
from slitlight.quality import image_error

SIZE = 96
AZIMUTH = 10.0


class Scene:
    """The phantom, the paper's property and a renderer; renders with a preset and settings."""

    def __init__(self, elevation=0.0, light=None, volume=None):
        n = 48
        if volume is None:
            self.image = scenes.phantom((n, n, n), (1.0, 1.0, 1.0))
            self.prop, _ = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, shade=True)
        else:
            self.image, self.prop = volume
        self.ren, self.win = scenes.make_renderer(SIZE, SIZE)
        self.vol, self.mapper = scenes.volume_actor(self.image, self.prop)
        self.ren.AddVolume(self.vol)
        cam = scenes.look_at_volume(self.ren, self.image, azimuth=AZIMUTH, elevation=elevation)
        if light is not None:
            # A positional light (ahead, right) volume widths (n units) from the
            # centre, towards the camera and to its right.
            fp = np.array(cam.GetFocalPoint())
            dop = fp - np.array(cam.GetPosition())
            dop /= np.linalg.norm(dop)
            right = np.cross(dop, cam.GetViewUp())
            scenes.add_light(self.ren, position=tuple(fp + n * (-light[0] * dop + light[1] * right)))

    def render(self, preset, **settings):
        """The float RGBA image with SetPreset(preset), then Set<name>(value) for each setting."""
        m = self.mapper
        m.SetPreset(preset)
        m.SetShadows(1)
        m.SetAutoAdjustSampleDistances(0)
        for name, value in settings.items():
            getattr(m, "Set" + name)(value)
        out = m.RenderToImage(self.ren, self.vol)
        assert out is not None
        img = scenes.image_to_numpy(out)
        assert np.isfinite(img).all()
        return img


@pytest.fixture(scope="module")
def scene():
    return Scene()


@pytest.fixture(scope="module")
def reference(scene):
    return scene.render(scene.mapper.PRESET_REFERENCE)


def rms(image, ref):
    return image_error(image, ref)["rms"]


def test_the_reference_is_lit(reference):
    # a guard for the others: a black reference would make every error 0
    rgb = np.clip(reference[..., :3], 0.0, 1.0)
    assert (rgb.max(axis=2) > 0.05).mean() > 0.2
    assert 0.05 < rgb.mean() < 0.8


def test_the_reference_has_converged(scene, reference):
    # Halving the reference's step again (32 -> 64 samples per voxel) changes
    # it by less than 1/4096 = 2.4e-04 RMS (measured here at cb342aa: 5.3e-06).
    scene.mapper.SetPreset(scene.mapper.PRESET_REFERENCE)
    finer = scene.render(scene.mapper.PRESET_REFERENCE, SamplesPerVoxel=2 * scene.mapper.GetSamplesPerVoxel())
    assert rms(finer, reference) < 1.0 / 4096


# Measured RMS against the reference, everything else at the reference's
# settings, at 0.5, 1, 2, 4 samples per voxel: 9.0e-03, 1.0e-03, 2.3e-04,
# 5.9e-05 when the bound was set (an earlier reference); observed orders (log2 of
# successive ratios) 3.1, 2.1, 2.0. Against the 32-samples reference (cb342aa):
# 9.02e-03, 1.04e-03, 2.53e-04, 8.17e-05, orders 3.12, 2.04, 1.63. The bound
# is 1.3: with the densities no longer clamped before interpolation (the rings'
# fix, the table look-up clamps them, a kink in the opacity along each ray at
# the window's ends) and VTK's shading: 9.51e-03, 1.09e-03, 3.04e-04, 1.10e-04,
# orders 3.12, 1.85, 1.47 (first order would still fail it).
SAMPLES = (0.5, 1.0, 2.0, 4.0)
MIN_ORDER = 1.3


def test_error_falls_as_the_step_is_refined(scene, reference):
    errors = [rms(scene.render(scene.mapper.PRESET_REFERENCE, SamplesPerVoxel=n), reference) for n in SAMPLES]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert all(errors[i + 1] < errors[i] for i in range(len(errors) - 1)), errors
    assert min(orders) >= MIN_ORDER, f"errors {errors}, orders {orders}"


def smooth_blob(n=48):
    """A Gaussian blob (sigma 9 voxels) less 0.05, clipped at 0: nothing at
    the volume's faces, so the image has no edge; opacity 0.2 x density,
    shaded (Diffuse 0.7, Specular 0.3, power 10)."""
    from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction, vtkVolumeProperty
    from vtkmodules.util.numpy_support import numpy_to_vtk

    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    c = (n - 1) / 2.0
    blob = np.exp(-((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2) / (2 * 9.0 ** 2))
    image = vtkImageData()
    image.SetDimensions(n, n, n)
    image.GetPointData().SetScalars(numpy_to_vtk(np.clip(blob - 0.05, 0.0, None).astype(np.float32).ravel(), deep=1))
    prop = vtkVolumeProperty()
    opacity, colour = vtkPiecewiseFunction(), vtkColorTransferFunction()
    opacity.AddPoint(0.0, 0.0)
    opacity.AddPoint(1.0, 0.2)
    colour.AddRGBPoint(0.0, 1.0, 1.0, 1.0)
    colour.AddRGBPoint(1.0, 1.0, 1.0, 1.0)
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(0.0)
    prop.SetDiffuse(0.7)
    prop.SetSpecular(0.3)
    prop.SetSpecularPower(10.0)
    return image, prop


# The plane spacing: ImageSampleDistance h computes every h-th image row
# (one slice plane each) and column, resampled bilinearly onto the pixels;
# h = 1 is the reference's. Measured RMS against the reference at h = 8, 4, 2:
# smooth blob 1.64e-02, 4.59e-03, 1.39e-03 (orders 1.83, 1.72: towards the
# bilinear resampling's 2; 1.83, 1.69 with a positional light in front); the
# phantom, whose error sits on its edges (a band h wide, so RMS ~ h^(1/2)),
# 8.70e-02, 5.52e-02, 3.72e-02 (orders 0.66, 0.57). Bounds: three quarters
# of the smallest order.
PLANE_SPACINGS = (8.0, 4.0, 2.0)


@pytest.mark.parametrize("volume, min_order", [("smooth blob", 1.25), ("phantom", 0.4)])
def test_error_falls_as_the_plane_spacing_is_refined(volume, min_order):
    sc = Scene(volume=smooth_blob() if volume == "smooth blob" else None)
    ref = sc.render(sc.mapper.PRESET_REFERENCE)
    errors = [rms(sc.render(sc.mapper.PRESET_REFERENCE, ImageSampleDistance=h), ref) for h in PLANE_SPACINGS]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert all(errors[i + 1] < errors[i] for i in range(len(errors) - 1)), errors
    assert min(orders) >= min_order, f"errors {errors}, orders {orders}"


# Measured RMS against the reference: fast 3.58e-02, balanced 3.45e-02,
# accurate 2.3e-04 (2.52e-04 against the 32-samples reference, cb342aa); the
# bounds are 1.5x the first values. Fast and Balanced are close
# here: both use slice planes, whose bilinear resampling of the image (a
# voxel covers two pixels) dominates their error on this small scene.
PRESET_BOUNDS = {"FAST": 5.4e-02, "BALANCED": 5.2e-02, "ACCURATE": 3.5e-04}


def test_each_preset_is_within_its_bound_and_they_are_ordered(scene, reference):
    errors = {}
    for name, bound in PRESET_BOUNDS.items():
        errors[name] = rms(scene.render(getattr(scene.mapper, "PRESET_" + name)), reference)
        assert errors[name] <= bound, f"{name}: RMS {errors[name]:.2e} over its bound {bound:.2e}"
    assert errors["FAST"] >= errors["BALANCED"] >= errors["ACCURATE"], errors


@pytest.mark.parametrize("view", [
    pytest.param({}, id="headlight"),
    # in front, within 45 degrees of every view ray: one front-to-back pass, which skips blocks
    pytest.param({"light": (3.0, 0.5)}, id="positional-light-in-front"),
    # beside: the general traversal (the light swept over the plane first), which
    # skips per sample, not per block; it must stay exact too
    pytest.param({"light": (0.2, 1.5)}, id="positional-light-beside"),
    pytest.param({"nearest": True}, id="nearest-interpolation"),
    pytest.param({"elevation": 25.0}, id="elevated-in-place"),
    pytest.param({"elevation": 25.0, "reslice": True}, id="elevated-resliced"),
    pytest.param({"elevation": 25.0, "light": (3.0, 0.5)}, id="elevated-positional-light-resliced"),
])
def test_empty_space_skipping_is_exact(view):
    view = dict(view)
    nearest = view.pop("nearest", False)
    reslice = 1 if view.pop("reslice", False) else 0
    sc = Scene(**view)
    if nearest:
        sc.prop.SetInterpolationTypeToNearest()
    balanced = sc.mapper.PRESET_BALANCED
    on = sc.render(balanced, EmptySpaceSkipping=1, ResliceObliqueViews=reslice)
    # Oblique views are resliced when asked, or when the light needs more than one pass.
    resliced = "elevation" in view and (reslice or "light" in view)
    assert sc.mapper.GetLastRenderWasDirect() == (not resliced)
    off = sc.render(balanced, EmptySpaceSkipping=0, ResliceObliqueViews=reslice)
    assert np.array_equal(on, off), f"{np.abs(on - off).max():.3g} apart"
    assert (on[..., :3].max(axis=2) > 0.05).mean() > 0.1  # something to skip around


def test_double_accumulation_changes_balanced_very_little(scene):
    # Measured: RMS 1.7e-08 between float and double accumulation at Balanced.
    balanced = scene.mapper.PRESET_BALANCED
    single = scene.render(balanced, DoubleAccumulation=0)
    double = scene.render(balanced, DoubleAccumulation=1)
    assert 0.0 < rms(single, double) < 1e-5  # > 0: the knob is wired to the kernel
    exact = scene.render(balanced, DoublePrecision=1)  # and the exact specular power
    assert 0.0 < rms(double, exact) < 1e-5


def test_the_reference_keeps_its_sample_distances(scene):
    m = scene.mapper
    m.SetAutoAdjustSampleDistances(1)
    m.SetPresetToReference()
    assert m.GetAutoAdjustSampleDistances() == 0


def test_tilted_planes_in_place_match_the_planar_image():
    # A 0.001 degree elevation makes the planes oblique (no longer slices):
    # sampled in place (trilinear) the image must stay the planar one; the
    # resliced volume is interpolated twice and drifts further (measured on
    # CThead 128: RMS 2.6e-4 in place, 0.04 resliced).
    planar = Scene(elevation=0.0)
    tilted = Scene(elevation=0.001)
    accurate = planar.mapper.PRESET_ACCURATE
    ref = planar.render(accurate)
    assert planar.mapper.GetLastRenderWasDirect()
    in_place = tilted.render(accurate, ResliceObliqueViews=0)
    assert tilted.mapper.GetLastRenderWasDirect()  # in place: not resliced
    resliced = tilted.render(accurate, ResliceObliqueViews=1)
    assert not tilted.mapper.GetLastRenderWasDirect()
    e_in_place, e_resliced = rms(in_place, ref), rms(resliced, ref)
    assert e_in_place < 1e-3, e_in_place
    assert e_in_place < 0.5 * e_resliced, (e_in_place, e_resliced)


def light_off_the_view(sc, degrees, positional):
    """A light in the view plane `degrees` off the view direction, from the
    left: directional, or positional two volume widths (96 units) away."""
    from vtkmodules.vtkRenderingCore import vtkLight

    cam = sc.ren.GetActiveCamera()
    fp = np.array(cam.GetFocalPoint())
    dop = fp - np.array(cam.GetPosition())
    dop /= np.linalg.norm(dop)
    right = np.cross(dop, cam.GetViewUp())
    d = math.cos(math.radians(degrees)) * dop + math.sin(math.radians(degrees)) * right
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(1 if positional else 0)
    light.SetConeAngle(180.0)
    light.SetPosition(*(fp - (96.0 if positional else 1.0) * d))
    light.SetFocalPoint(*fp)
    sc.ren.AddLight(light)


# A light across the view reaches a sample's step through the columns beside
# it, not through the step's own material (Renderer::LitAcross): weighed by
# the step's self-shadowing 1 - alpha / 2 as a light along the view is, the
# lit side came out darker the longer the step. Balanced / Reference mean
# brightness, measured: 0.745 (directional) and 0.760 (positional) before
# the fix, 0.983 and 1.029 after.
@pytest.mark.parametrize("positional", [False, True], ids=["directional", "positional"])
def test_balanced_keeps_the_references_brightness_under_a_light_across_the_view(positional):
    sc = Scene()
    light_off_the_view(sc, 80.0, positional)
    ref = sc.render(sc.mapper.PRESET_REFERENCE)[..., :3].mean()
    balanced = sc.render(sc.mapper.PRESET_BALANCED)[..., :3].mean()
    assert ref > 0.02
    assert balanced / ref == pytest.approx(1.0, abs=0.05)
