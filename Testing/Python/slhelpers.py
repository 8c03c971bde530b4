"""Small scenes for the analytic tests: volumes from numpy arrays, a camera
whose pixels are one world unit wide, and a one-call render."""
import os

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkRenderingCore import vtkColorTransferFunction, vtkVolumeProperty

from slitlight import scenes

SOURCE_DIR = os.environ.get("SLITLIGHT_SOURCE_DIR") or os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir))


def load_fidelity():
    """bench/fidelity.py as a module (loaded once per process)."""
    import importlib.util
    import sys

    name = "slitlight_fidelity"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, os.path.join(SOURCE_DIR, "bench", "fidelity.py"))
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules[name] = module
    return sys.modules[name]


volume_from_array = scenes.volume_from_array


def exact_settings(mapper):
    """The settings the analytic tests hold the kernel's geometry and paths
    at: one plane per image row (pixel planes) and oblique views resliced.
    The mapper's defaults (Balanced's) put one plane per slice and resample
    the image, and sample tilted planes in place where that is exact; the
    fidelity tests hold those against VTK's mappers."""
    if hasattr(mapper, "SetPlaneSamplingToPixels"):  # (not VTK's mappers)
        mapper.SetPlaneSamplingToPixels()
        mapper.ResliceObliqueViewsOn()
    return mapper


def volume_actor(*args, **kwargs):
    """scenes.volume_actor with exact_settings."""
    vol, mapper = scenes.volume_actor(*args, **kwargs)
    exact_settings(mapper)
    return vol, mapper


def step_property(threshold=0.5, opacity=1.0, unit=1.0, shade=False, lo=0.0, hi=1.0):
    """Opacity 0 below threshold and `opacity` above it; white; scalars in [lo, hi]."""
    prop = vtkVolumeProperty()
    f = vtkPiecewiseFunction()
    f.AddPoint(lo, 0.0)
    f.AddPoint(threshold - 1e-6, 0.0)
    f.AddPoint(threshold, opacity)
    f.AddPoint(hi, opacity)
    c = vtkColorTransferFunction()
    c.AddRGBPoint(lo, 1.0, 1.0, 1.0)
    c.AddRGBPoint(hi, 1.0, 1.0, 1.0)
    prop.SetScalarOpacity(f)
    prop.SetColor(c)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    prop.SetShade(1 if shade else 0)
    prop.SetAmbient(0.0)
    prop.SetDiffuse(1.0)
    prop.SetSpecular(0.0)
    return prop


def pixel_camera(ren, width, height, centre, distance=1000.0):
    """Parallel camera looking along +y with view-up +z, one world unit per
    pixel, centred on `centre`: pixel i's centre is at x = centre[0] + i + 0.5 - width / 2."""
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    cam.SetFocalPoint(*centre)
    cam.SetPosition(centre[0], centre[1] - distance, centre[2])
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.SetParallelScale(height / 2.0)
    cam.SetClippingRange(1.0, 2 * distance)
    return cam


class Scene:
    """A renderer of a fixed size, a volume and a slit-light mapper."""

    def __init__(self, image, prop, width, height, centre=None, mapper_setup=None):
        self.ren, self.win = scenes.make_renderer(width, height)
        self.vol, self.mapper = volume_actor(image, prop)
        self.ren.AddVolume(self.vol)
        self.mapper.SetTerminationThreshold(0.0)
        self.mapper.SetSampleDistance(1.0)
        b = image.GetBounds()
        if centre is None:
            centre = ((b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2)
        self.centre = centre
        # (far enough back that no volume reaches the camera: it clips at the near plane)
        self.cam = pixel_camera(self.ren, width, height, centre,
                                max(1000.0, 2.0 * max(b[1] - b[0], b[3] - b[2], b[5] - b[4])))
        # The clipping range around the volume (the mapper clips to it, as VTK's ray casters do).
        self.ren.ResetCameraClippingRange(b)
        self.width, self.height = width, height
        if mapper_setup:
            mapper_setup(self.mapper)

    def pixel_x(self, i):
        return self.centre[0] + i + 0.5 - self.width / 2.0

    def pixel_z(self, j):
        return self.centre[2] + j + 0.5 - self.height / 2.0

    def render(self):
        out = self.mapper.RenderToImage(self.ren, self.vol)
        assert out is not None
        img = scenes.image_to_numpy(out)
        assert np.isfinite(img).all()
        return img


def ramp(n):
    f = vtkPiecewiseFunction()
    f.AddPoint(0.0, 0.0)
    f.AddPoint(1.0, 1.0)
    return f


def flat_plate(ren, origin, point1, point2, colour=(0.2, 0.8, 0.3)):
    """An opaque, unlit polygon (a vtkPlaneSource) added to the renderer; returns its actor."""
    from vtkmodules.vtkFiltersSources import vtkPlaneSource
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    plate = vtkPlaneSource()
    plate.SetOrigin(*origin)
    plate.SetPoint1(*point1)
    plate.SetPoint2(*point2)
    pm = vtkPolyDataMapper()
    pm.SetInputConnection(plate.GetOutputPort())
    actor = vtkActor()
    actor.SetMapper(pm)
    actor.GetProperty().SetColor(*colour)
    actor.GetProperty().LightingOff()
    ren.AddActor(actor)
    return actor


def paper_scattering(mapper, fs=1.0):
    """The paper's constant f_s (per ScalarOpacityUnitDistance), so that the
    slit light returns light where nothing reflects it (VTK's model without
    it: shaded samples return light by reflection only)."""
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    f = vtkPiecewiseFunction()
    f.AddPoint(-1e30, fs)
    f.AddPoint(1e30, fs)
    mapper.SetScatteringFunction(f)
    return f
