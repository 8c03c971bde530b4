"""Drop-in fidelity: our mapper (Shadows off) against vtkFixedPointVolumeRayCastMapper,
with VTK's GPU mapper as the yardstick of "equal up to discretization".

    xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \\
      env PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 bench/fidelity.py \\
      [--size 256] [--scenes SUBSTR[,SUBSTR...]] [--data-dir DIR] [--output table.md] [--list]

Every scene is rendered by three mappers in one process, on one renderer
(same camera, same lights, same window size, background black):

- ours: vtkSlitLightVolumeMapper, SetShadows(0), everything else its defaults
  (RenderToImage; float RGBA -> 8 bit as Render() shows it: rgb clamped to
  [0, 1], x 255, rounded; the image is composited over black already);
- FP: vtkFixedPointVolumeRayCastMapper, ImageSampleDistance 1,
  AutoAdjustSampleDistances off, SampleDistance = ours' (the smallest spacing);
- GPU: vtkOpenGLGPUVolumeRayCastMapper (Mesa llvmpipe), AutoAdjustSampleDistances
  off, SampleDistance = ours'.

The VTK images are read back with vtkWindowToImageFilter (row 0 at the
bottom, as RenderToImage's); check_orientation() renders a small asymmetric
volume at an oblique view and fails loudly unless the unflipped images agree
best.

Measures, in grey levels of 255, over the mask M = the union of the three
silhouettes: the pixels where any of the three 8-bit images has a channel
> 0 (so a pixel only one mapper draws counts, at its full error):
  RMS(X - FP) = sqrt(mean over M and over r, g, b of (X - FP)^2)
  bright(X)/FP = mean over M of (r + g + b) of X / the same of FP.
PASS: RMS(ours - FP) <= max(RMS(GPU - FP), FLOOR) and |bright(ours)/FP - 1| <= 10%.

Transfer functions: 3D Slicer's VolumeRenderingPresets (CT-AAA, CT-Bone,
CT-Muscle, CT-Soft-Tissue, MR-Default, MR-MIP), points written from memory
(close to, not byte-for-byte, Slicer's), in their own units (Hounsfield for
CT), then moved to the data's units: CThead and headsq store HU + 1024 and
about HU + 1000 (CThead: air 0, soft tissue ~1050, bone 1400-2600;
headsq: VTK's examples' skin 500 / bone 1150 isovalues), so CT points are
shifted by +1024 (CThead) and +1000 (headsq); MR-Default is kept as is on
headmr (0..255), MR-MIP's ramp (98..417 over a ~0..800 MR) is scaled by 0.32.
The phantom (skin 900, brain 1100, skull 2400) takes the CT presets with
+1024 as well. Points below the data's minimum are kept (a transfer function
may extend past the data).
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkRenderingCore import (
    vtkColorTransferFunction,
    vtkLight,
    vtkVolume,
    vtkVolumeProperty,
    vtkWindowToImageFilter,
)

from slitlight import scenes, vtkSlitLightVolumeMapper

#: Grey levels below which any RMS passes (the silhouette's half-pixel
#: offset and 8-bit rounding alone give about this much).
FLOOR = 3.0
#: Largest allowed |mean brightness ratio - 1|.
BRIGHTNESS_TOLERANCE = 0.10

# ---------------------------------------------------------------- presets
# (scalar, opacity) and (scalar, r, g, b) in the preset's own units, and the
# preset's material (ambient, diffuse, specular, power, shade).
PRESETS = {
    "CT-AAA": dict(
        opacity=[(-3024, 0.0), (143.556, 0.0), (166.222, 0.686275), (214.389, 0.696078), (419.736, 0.833333),
                 (3071, 0.803922)],
        colour=[(-3024, 0, 0, 0), (143.556, 0.615686, 0.356863, 0.184314), (166.222, 0.882353, 0.603922, 0.290196),
                (214.389, 1, 1, 1), (419.736, 1, 0.937033, 0.954531), (3071, 0.827451, 0.658824, 1)],
        material=(0.1, 0.9, 0.2, 10.0, True)),
    "CT-Bone": dict(
        opacity=[(-3024, 0.0), (-16.4458, 0.0), (641.385, 0.715686), (3071, 0.705882)],
        colour=[(-3024, 0, 0, 0), (-16.4458, 0.729412, 0.254902, 0.301961), (641.385, 0.905882, 0.815686, 0.552941),
                (3071, 1, 1, 1)],
        material=(0.1, 0.9, 0.2, 10.0, True)),
    "CT-Muscle": dict(
        opacity=[(-3024, 0.0), (-155.407, 0.0), (217.641, 0.676471), (419.736, 0.833333), (3071, 0.803922)],
        colour=[(-3024, 0, 0, 0), (-155.407, 0.54902, 0.25098, 0.14902), (217.641, 0.882353, 0.603922, 0.290196),
                (419.736, 1, 0.937033, 0.954531), (3071, 0.827451, 0.658824, 1)],
        material=(0.1, 0.9, 0.2, 10.0, True)),
    "CT-Soft-Tissue": dict(
        opacity=[(-2048, 0.0), (-167.01, 0.0), (-160, 0.0556), (240, 0.3667), (3661, 0.5)],
        colour=[(-2048, 0, 0, 0), (-167.01, 0, 0, 0), (-160, 0.0556, 0, 0), (240, 1, 0.6, 0.4),
                (3661, 1, 1, 1)],
        material=(0.2, 1.0, 0.0, 1.0, True)),
    "MR-Default": dict(
        opacity=[(0, 0.0), (20, 0.0), (40, 0.15), (120, 0.3), (220, 0.375), (1024, 0.5)],
        colour=[(0, 0, 0, 0), (20, 0.168627, 0, 0), (40, 0.403922, 0.145098, 0.0784314),
                (120, 0.780392, 0.607843, 0.380392), (220, 0.847059, 0.835294, 0.788235), (1024, 1, 1, 1)],
        material=(0.2, 1.0, 0.0, 1.0, True)),
    "MR-MIP": dict(
        opacity=[(0, 0.0), (98.3725, 0.0), (416.637, 1.0), (2800, 1.0)],
        colour=[(0, 0, 0, 0), (98.3725, 0, 0, 0), (416.637, 1, 1, 1), (2800, 1, 1, 1)],
        material=(0.2, 1.0, 0.0, 1.0, False)),
}

#: value = scale * preset + offset, per data set.
UNITS = {
    "cthead128": (1.0, 1024.0), "cthead256": (1.0, 1024.0), "headsq": (1.0, 1000.0),
    "phantom": (1.0, 1024.0), "headmr": (1.0, 0.0), "headmr-mip": (0.32, 0.0),
}


def preset_property(name, units=(1.0, 0.0), grey=False, shade=None, material=None, unit_distance=1.0,
                    gradient_opacity=None):
    """A vtkVolumeProperty from a preset; material = (ambient, diffuse, specular, power) overrides."""
    p = PRESETS[name]
    scale, offset = units
    prop = vtkVolumeProperty()
    o = vtkPiecewiseFunction()
    for x, a in p["opacity"]:
        o.AddPoint(scale * x + offset, a)
    c = vtkColorTransferFunction()
    for x, r, g, b in p["colour"]:
        if grey:
            r = g = b = 0.2126 * r + 0.7152 * g + 0.0722 * b
        c.AddRGBPoint(scale * x + offset, r, g, b)
    prop.SetScalarOpacity(o)
    prop.SetColor(c)
    amb, dif, spe, power, sh = p["material"]
    if material is not None:
        amb, dif, spe, power = material
    prop.SetAmbient(amb)
    prop.SetDiffuse(dif)
    prop.SetSpecular(spe)
    prop.SetSpecularPower(power)
    prop.SetShade(int(sh if shade is None else shade))
    prop.SetInterpolationTypeToLinear()
    prop.SetScalarOpacityUnitDistance(unit_distance)
    if gradient_opacity is not None:
        g = vtkPiecewiseFunction()
        for x, a in gradient_opacity:
            g.AddPoint(x, a)
        prop.SetGradientOpacity(g)
    return prop


def ramp_property(lo, hi, rgb_lo=(1, 1, 1), rgb_hi=(1, 1, 1), max_opacity=1.0, shade=True,
                  material=(0.1, 0.9, 0.3, 20.0), unit_distance=1.0, gradient_opacity=None):
    prop = vtkVolumeProperty()
    if gradient_opacity is not None:
        g = vtkPiecewiseFunction()
        for x, a in gradient_opacity:
            g.AddPoint(x, a)
        prop.SetGradientOpacity(g)
    o = vtkPiecewiseFunction()
    o.AddPoint(lo, 0.0)
    o.AddPoint(hi, max_opacity)
    c = vtkColorTransferFunction()
    c.AddRGBPoint(lo, *rgb_lo)
    c.AddRGBPoint(hi, *rgb_hi)
    prop.SetScalarOpacity(o)
    prop.SetColor(c)
    prop.SetAmbient(material[0])
    prop.SetDiffuse(material[1])
    prop.SetSpecular(material[2])
    prop.SetSpecularPower(material[3])
    prop.SetShade(int(shade))
    prop.SetInterpolationTypeToLinear()
    prop.SetScalarOpacityUnitDistance(unit_distance)
    return prop


# ---------------------------------------------------------------- volumes
volume_from_array = scenes.volume_from_array


def sphere(n=64):
    """An analytic ball: 1000 inside radius 0.35 n, falling linearly to 0 over 4 voxels (float)."""
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2.0
    r = np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)
    return volume_from_array((np.clip((0.35 * n - r) / 4.0 + 0.5, 0.0, 1.0) * 1000.0).astype(np.float32))


def asymmetric(n=(20, 28, 36)):
    """An L of two bars in a box of unequal sides, plus a blob in one corner."""
    nx, ny, nz = n
    a = np.zeros((nz, ny, nx), np.float32)
    a[4:nz - 4, 4:10, 4:10] = 1.0  # a vertical bar near x = 0
    a[4:10, 4:10, 4:nx - 4] = 1.0  # a foot along +x at the bottom
    a[nz - 10:nz - 4, ny - 10:ny - 4, nx - 8:nx - 3] = 0.6  # a dimmer blob top right, at the back
    return volume_from_array(a)


def read_mhd(path):
    from vtkmodules.vtkIOImage import vtkMetaImageReader

    r = vtkMetaImageReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


DATA_FILES = {
    "cthead128": "cthead_128x128x113.mhd",
    "cthead256": "cthead_256x256x113.mhd",
    "headsq": "headsq_64x64x93.mhd",
    "headmr": "headmr_48x62x42.mhd",
}

_volumes = {}


def volume(key, data_dir):
    """The named volume (cached); None when its file is absent."""
    if key not in _volumes:
        if key in DATA_FILES:
            path = os.path.join(data_dir or "", DATA_FILES[key])
            _volumes[key] = read_mhd(path) if data_dir and os.path.exists(path) else None
        elif key == "phantom":
            _volumes[key] = scenes.phantom((128, 128, 113), (2.0, 2.0, 2.0))
        elif key == "phantom64":
            _volumes[key] = scenes.phantom((64, 64, 56), (4.0, 4.0, 4.0))
        elif key == "sphere":
            _volumes[key] = sphere(64)
        elif key == "sphere48":
            _volumes[key] = sphere(48)
        elif key == "asymmetric":
            _volumes[key] = asymmetric()
        else:
            raise KeyError(key)
    return _volumes[key]


# ---------------------------------------------------------------- lights
def camera_frame(ren):
    cam = ren.GetActiveCamera()
    dop = np.array(cam.GetDirectionOfProjection())
    up = np.array(cam.GetViewUp())
    right = np.cross(dop, up)
    return np.array(cam.GetFocalPoint()), dop, up, right


def set_lights(ren, mode):
    """none: VTK's automatic headlight; side45: a directional scene light 45 degrees to the
    right of the view; kit: vtkLightKit; coloured: a directional scene light from the upper
    left with coloured diffuse and specular colours."""
    ren.RemoveAllLights()
    if mode == "none":
        return
    fp, dop, up, right = camera_frame(ren)
    if mode == "side45":
        l = vtkLight()
        l.SetLightTypeToSceneLight()
        l.SetPositional(0)
        # travels from position to focal point: from the front-right, 45 degrees off the view
        d = math.cos(math.radians(45)) * dop - math.sin(math.radians(45)) * right
        l.SetPosition(*(fp - 100.0 * d))
        l.SetFocalPoint(*fp)
        ren.AddLight(l)
    elif mode == "kit":
        from vtkmodules.vtkRenderingCore import vtkLightKit

        vtkLightKit().AddLightsToRenderer(ren)
    elif mode == "coloured":
        l = vtkLight()
        l.SetLightTypeToSceneLight()
        l.SetPositional(0)
        d = dop + 0.5 * right - 0.5 * up
        d /= np.linalg.norm(d)
        l.SetPosition(*(fp - 100.0 * d))
        l.SetFocalPoint(*fp)
        l.SetDiffuseColor(1.0, 0.75, 0.5)
        l.SetSpecularColor(0.5, 0.8, 1.0)
        l.SetIntensity(0.9)
        ren.AddLight(l)
    else:
        raise ValueError(mode)


# ---------------------------------------------------------------- scenes
def S(name, data, prop, lights="none", azimuth=0.0, elevation=0.0, blend="composite", fast=False):
    return dict(name=name, data=data, prop=prop, lights=lights, azimuth=azimuth, elevation=elevation, blend=blend,
                fast=fast)


def scene_list():
    """The bench's scenes; prop is a function of nothing (a fresh property per scene)."""
    U = UNITS
    L = []
    # CThead 128 (spacing 2): Slicer presets, their own materials, headlight.
    for p in ("CT-AAA", "CT-Bone", "CT-Muscle", "CT-Soft-Tissue"):
        L.append(S(f"cthead128 {p} shade headlight", "cthead128",
                   lambda p=p: preset_property(p, U["cthead128"], unit_distance=2.0)))
    L += [
        S("cthead128 CT-Bone noshade", "cthead128", lambda: preset_property("CT-Bone", U["cthead128"], shade=False,
                                                                            unit_distance=2.0)),
        S("cthead128 CT-Bone shade side45", "cthead128",
          lambda: preset_property("CT-Bone", U["cthead128"], unit_distance=2.0), lights="side45"),
        S("cthead128 CT-Bone shade lightkit", "cthead128",
          lambda: preset_property("CT-Bone", U["cthead128"], unit_distance=2.0), lights="kit"),
        S("cthead128 CT-Bone shade coloured-light", "cthead128",
          lambda: preset_property("CT-Bone", U["cthead128"], unit_distance=2.0), lights="coloured"),
        S("cthead128 CT-Bone grey a.3 d.6 s.5 p40 u1", "cthead128",
          lambda: preset_property("CT-Bone", U["cthead128"], grey=True, material=(0.3, 0.6, 0.5, 40.0))),
        S("cthead128 CT-Muscle d1 s.5 p20 side45 az30 el20", "cthead128",
          lambda: preset_property("CT-Muscle", U["cthead128"], material=(0.1, 1.0, 0.5, 20.0), unit_distance=2.0),
          lights="side45", azimuth=30.0, elevation=20.0),
        S("cthead128 CT-AAA noshade az90", "cthead128",
          lambda: preset_property("CT-AAA", U["cthead128"], shade=False, unit_distance=2.0), azimuth=90.0),
        S("cthead128 CT-Bone gradient-opacity", "cthead128",
          lambda: preset_property("CT-Bone", U["cthead128"], unit_distance=2.0,
                                  gradient_opacity=[(0, 0.0), (100, 1.0)])),
        S("cthead128 CT-Soft-Tissue noshade gradient-opacity", "cthead128",
          lambda: preset_property("CT-Soft-Tissue", U["cthead128"], shade=False, unit_distance=2.0,
                                  gradient_opacity=[(0, 0.0), (150, 1.0)])),
        # CThead 256 (spacing 1 1 2), one shaded and one unshaded.
        S("cthead256 CT-Bone shade headlight", "cthead256",
          lambda: preset_property("CT-Bone", U["cthead256"], unit_distance=1.0)),
        S("cthead256 CT-Soft-Tissue noshade", "cthead256",
          lambda: preset_property("CT-Soft-Tissue", U["cthead256"], shade=False, unit_distance=1.0)),
        # headsq (3.2 3.2 1.5)
        S("headsq CT-Bone shade headlight", "headsq",
          lambda: preset_property("CT-Bone", U["headsq"], unit_distance=1.5), fast=True),
        S("headsq CT-Muscle shade lightkit", "headsq",
          lambda: preset_property("CT-Muscle", U["headsq"], unit_distance=1.5), lights="kit", fast=True),
        S("headsq CT-Bone noshade", "headsq",
          lambda: preset_property("CT-Bone", U["headsq"], shade=False, unit_distance=1.5), fast=True),
        # headmr (4 4 4)
        S("headmr MR-Default shade headlight", "headmr",
          lambda: preset_property("MR-Default", U["headmr"], unit_distance=4.0), fast=True),
        S("headmr MR-Default shade side45", "headmr",
          lambda: preset_property("MR-Default", U["headmr"], unit_distance=4.0), lights="side45", fast=True),
        S("headmr MR-Default noshade", "headmr",
          lambda: preset_property("MR-Default", U["headmr"], shade=False, unit_distance=4.0), fast=True),
        S("headmr MR-MIP-like ramp composite", "headmr",
          lambda: preset_property("MR-MIP", U["headmr-mip"], unit_distance=4.0), fast=True),
        S("headmr MR-MIP grey maximum-intensity", "headmr",
          lambda: preset_property("MR-MIP", U["headmr-mip"], unit_distance=4.0), blend="maximum", fast=True),
        # the embedded phantom
        S("phantom CT-Bone shade headlight", "phantom",
          lambda: preset_property("CT-Bone", U["phantom"], unit_distance=2.0)),
        S("phantom CT-Muscle shade lightkit", "phantom",
          lambda: preset_property("CT-Muscle", U["phantom"], unit_distance=2.0), lights="kit"),
        S("phantom64 CT-Soft-Tissue shade headlight", "phantom64",
          lambda: preset_property("CT-Soft-Tissue", U["phantom"], unit_distance=4.0), fast=True),
        S("phantom64 CT-Bone noshade", "phantom64",
          lambda: preset_property("CT-Bone", U["phantom"], shade=False, unit_distance=4.0), fast=True),
        # the analytic sphere (0..1000, surface at 500)
        S("sphere white shade headlight", "sphere48", lambda: ramp_property(300, 700, shade=True), fast=True),
        S("sphere white shade side45", "sphere48", lambda: ramp_property(300, 700, shade=True), lights="side45",
          fast=True),
        S("sphere colour s.5 p40 coloured-light", "sphere48",
          lambda: ramp_property(300, 700, (0.9, 0.4, 0.2), (1.0, 0.9, 0.6), material=(0.2, 0.7, 0.5, 40.0)),
          lights="coloured", fast=True),
        S("sphere colour semi noshade u3", "sphere48",
          lambda: ramp_property(200, 900, (0.2, 0.4, 1.0), (1.0, 0.9, 0.5), max_opacity=0.3, shade=False,
                                unit_distance=3.0), fast=True),
        S("sphere semi noshade gradient-opacity", "sphere48",
          lambda: ramp_property(100, 1000, max_opacity=0.3, shade=False, gradient_opacity=[(0, 0.0), (40, 1.0)]),
          fast=True),
        S("sphere white shade gradient-opacity", "sphere48",
          lambda: ramp_property(300, 700, shade=True, gradient_opacity=[(0, 0.0), (60, 1.0)]), fast=True),
        S("sphere white semi noshade ambient0", "sphere48",
          lambda: ramp_property(100, 1000, max_opacity=0.1, shade=False, material=(0.0, 1.0, 0.0, 1.0)), fast=True),
        S("sphere white semi shade lightkit", "sphere48",
          lambda: ramp_property(200, 900, max_opacity=0.2, shade=True, material=(0.3, 0.8, 0.2, 10.0)),
          lights="kit", fast=True),
    ]
    return L


# ---------------------------------------------------------------- rendering
def window_pixels(win):
    return scenes.window_rgb(win).astype(np.uint8)


class Harness:
    """One window and renderer per image size (kept until the process ends); fresh mappers
    for every scene. (Reusing a fixed-point mapper is not safe: after a shaded render has
    computed its gradients, turning gradient opacity on leaves the space-leaping table's
    gradient-magnitude maxima unfilled (UpdateMinMaxVolume sets bit 0x04 only when the
    gradients are newer than the min-max volume), so every block is skipped and the image
    is black.)"""

    _windows = {}

    def __init__(self, size, planes="default"):
        self.planes = planes  # "pixels": PlaneSampling PIXEL_PLANES (VTK's one ray per pixel)
        if size not in Harness._windows:
            ren, win = scenes.make_renderer(size, size)
            win.SetMultiSamples(0)
            Harness._windows[size] = (ren, win)
        self.ren, self.win = Harness._windows[size]
        self.size = size
        self.mappers = {}

    def _mappers(self, key, image):
        self.mappers.clear()
        if key not in self.mappers:
            from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
            from vtkmodules.vtkRenderingVolumeOpenGL2 import vtkOpenGLGPUVolumeRayCastMapper

            ours = vtkSlitLightVolumeMapper()
            ours.SetShadows(0)
            if self.planes == "pixels":
                ours.SetPlaneSamplingToPixels()
            sd = min(image.GetSpacing())  # ours' default (SampleDistance 0, SamplesPerVoxel 1)
            fp = vtkFixedPointVolumeRayCastMapper()
            fp.SetAutoAdjustSampleDistances(0)
            fp.SetImageSampleDistance(1.0)
            fp.SetSampleDistance(sd)
            gpu = vtkOpenGLGPUVolumeRayCastMapper()
            gpu.SetAutoAdjustSampleDistances(0)
            gpu.SetSampleDistance(sd)
            vols = {}
            for name, m in (("ours", ours), ("fp", fp), ("gpu", gpu)):
                m.SetInputData(image)
                v = vtkVolume()
                v.SetMapper(m)
                vols[name] = (v, m)
            self.mappers[key] = vols
        return self.mappers[key]

    def render(self, image, key, prop, lights="none", azimuth=0.0, elevation=0.0, blend="composite"):
        """{ours, fp, gpu: (h, w, 3) uint8} of one scene."""
        vols = self._mappers(key, image)
        ren, win = self.ren, self.win
        ren.RemoveAllViewProps()
        scenes.look_at_volume(ren, image, azimuth=azimuth, elevation=elevation)
        set_lights(ren, lights)
        out = {}
        for name in ("fp", "gpu", "ours"):  # a VTK render first: it makes the automatic headlight
            v, m = vols[name]
            v.SetProperty(prop)
            if blend == "maximum":
                m.SetBlendModeToMaximumIntensity()
            else:
                m.SetBlendModeToComposite()
            if name == "ours":
                out[name] = scenes.to_rgb8(scenes.image_to_numpy(m.RenderToImage(ren, v)))
            else:
                ren.AddVolume(v)
                ren.ResetCameraClippingRange()
                win.Render()
                out[name] = window_pixels(win)
                ren.RemoveVolume(v)
        return out


# ---------------------------------------------------------------- measures
def silhouette_union(*images):
    """Pixels where any of the 8-bit images has a channel > 0."""
    m = np.zeros(images[0].shape[:2], bool)
    for im in images:
        m |= im.max(axis=-1) > 0
    return m


def rms(a, b, mask):
    d = a[mask].astype(np.float64) - b[mask].astype(np.float64)
    return float(np.sqrt(np.mean(d * d))) if d.size else 0.0


def brightness(a, mask):
    return float(a[mask].astype(np.float64).sum(axis=-1).mean()) if mask.any() else 0.0


def measure(imgs, floor=FLOOR, tolerance=BRIGHTNESS_TOLERANCE):
    ours, fp, gpu = imgs["ours"], imgs["fp"], imgs["gpu"]
    mask = silhouette_union(ours, fp, gpu)
    bf = brightness(fp, mask)
    r = dict(
        pixels=int(mask.sum()),
        rms_ours=rms(ours, fp, mask),
        rms_gpu=rms(gpu, fp, mask),
        bright_ours=brightness(ours, mask) / bf if bf > 0 else float("nan"),
        bright_gpu=brightness(gpu, mask) / bf if bf > 0 else float("nan"),
        fp_mean=bf / 3.0,
    )
    r["rms_ok"] = r["rms_ours"] <= max(r["rms_gpu"], floor)
    r["bright_ok"] = abs(r["bright_ours"] - 1.0) <= tolerance
    r["pass"] = bool(r["rms_ok"] and r["bright_ok"] and r["pixels"] > 0)
    return r


def check_orientation(harness):
    """Renders an asymmetric volume obliquely; returns {variant: (rms ours-FP, rms GPU-FP)} and
    raises if an unflipped image is not the best match."""
    image = volume("asymmetric", None)
    prop = ramp_property(0.3, 0.7, (1.0, 0.3, 0.1), (0.2, 0.6, 1.0), max_opacity=1.0, shade=False)
    imgs = harness.render(image, "asymmetric", prop, azimuth=35.0, elevation=25.0)
    fp = imgs["fp"]
    variants = {"as is": lambda a: a, "flip rows": lambda a: a[::-1], "flip columns": lambda a: a[:, ::-1],
                "flip both": lambda a: a[::-1, ::-1]}
    res = {}
    for k, f in variants.items():
        o, g = f(imgs["ours"]), f(imgs["gpu"])
        mask = silhouette_union(o, g, fp)
        res[k] = (rms(o, fp, mask), rms(g, fp, mask))
    best_ours = min(res, key=lambda k: res[k][0])
    best_gpu = min(res, key=lambda k: res[k][1])
    if best_ours != "as is" or best_gpu != "as is" or fp.max() == 0:
        raise RuntimeError(f"images are not aligned: {res}")
    return res


def run(scene_filter=None, size=256, data_dir=None, fast_only=False, log=None):
    """Renders the scenes; returns [(scene dict, measure dict or None when skipped, seconds)]."""
    h = Harness(size)
    rows = []
    for sc in scene_list():
        if fast_only and not sc["fast"]:
            continue
        if scene_filter and not any(f.lower() in sc["name"].lower() for f in scene_filter):
            continue
        image = volume(sc["data"], data_dir)
        if image is None:
            rows.append((sc, None, 0.0))
            continue
        t = time.time()
        imgs = h.render(image, sc["data"], sc["prop"](), sc["lights"], sc["azimuth"], sc["elevation"], sc["blend"])
        r = measure(imgs)
        dt = time.time() - t
        rows.append((sc, r, dt))
        if log:
            print(f"  {sc['name']}: {dt:.1f} s", file=log, flush=True)
    return rows


def table(rows, size):
    lines = [
        f"Image {size}x{size}, parallel camera; grey levels of 255 over the union of the three silhouettes "
        f"(any channel > 0 in any image); PASS: RMS(ours-FP) <= max(RMS(GPU-FP), {FLOOR:g}) and "
        f"|ours/FP brightness - 1| <= {BRIGHTNESS_TOLERANCE:.0%}.",
        "",
        "| scene | pixels | FP mean | RMS ours-FP | RMS GPU-FP | bright ours/FP | bright GPU/FP | result |",
        "|---|---|---|---|---|---|---|---|",
    ]
    n = passed = 0
    for sc, r, _ in rows:
        if r is None:
            lines.append(f"| {sc['name']} | | | | | | | skipped (no data) |")
            continue
        n += 1
        passed += r["pass"]
        why = [] if r["pass"] else (["rms"] if not r["rms_ok"] else []) + (["brightness"] if not r["bright_ok"] else [])
        lines.append(f"| {sc['name']} | {r['pixels']} | {r['fp_mean']:.1f} | {r['rms_ours']:.2f} | {r['rms_gpu']:.2f} "
                     f"| {r['bright_ours']:.3f} | {r['bright_gpu']:.3f} | "
                     f"{'PASS' if r['pass'] else 'FAIL (' + ', '.join(why) + ')'} |")
    lines += ["", f"{passed} of {n} scenes pass."]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--scenes", default="", help="comma-separated substrings of scene names (default: all)")
    ap.add_argument("--data-dir", default=scenes.DATA_DIR)
    ap.add_argument("--output", default="", help="also write the Markdown table here")
    ap.add_argument("--fast", action="store_true", help="only the small scenes the tests use")
    ap.add_argument("--planes", choices=("default", "pixels"), default="default",
                    help="ours at its default plane sampling (slice planes) or at pixel planes")
    ap.add_argument("--list", action="store_true", help="list the scenes and exit")
    args = ap.parse_args(argv)
    if args.list:
        for sc in scene_list():
            print(sc["name"])
        return 0
    if not os.environ.get("DISPLAY"):
        print("fidelity: needs an X display (run under xvfb-run)", file=sys.stderr)
        return 2
    t0 = time.time()
    h = Harness(args.size, args.planes)
    o = check_orientation(h)
    print(f"orientation check (asymmetric volume, azimuth 35, elevation 25): RMS ours-FP / GPU-FP as is "
          f"{o['as is'][0]:.1f} / {o['as is'][1]:.1f}, rows flipped {o['flip rows'][0]:.1f} / {o['flip rows'][1]:.1f}, "
          f"columns flipped {o['flip columns'][0]:.1f} / {o['flip columns'][1]:.1f}: aligned", file=sys.stderr)
    filt = [f.strip() for f in args.scenes.split(",") if f.strip()]
    rows = run(filt, args.size, args.data_dir, args.fast, log=sys.stderr)
    text = f"# {' '.join(['bench/fidelity.py'] + (argv if argv is not None else sys.argv[1:]))}\n\n" + table(rows, args.size)
    text += f"\n\nTotal {time.time() - t0:.0f} s."
    print(text)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
