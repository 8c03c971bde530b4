"""Scenes for the plugin's pvbatch tests: the same volume, transfer functions,
camera and lights shown by ParaView's "Slit Light" representation and by the
mapper in a plain VTK render window (outside ParaView's views)."""
import os

import numpy as np
from paraview import servermanager, simple
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
from vtkmodules.vtkRenderingCore import vtkLight

from slitlight import scenes

SIZE = (240, 200)
OUTPUT = os.environ.get("SLITLIGHT_OUTPUT_DIR", ".")
_loaded = []


def load_plugin():
    """Loads the plugin once (its path: SLITLIGHT_PLUGIN, set by ctest), unless
    PV_PLUGIN_PATH loaded it at start-up on every rank (as the MPI runs do)."""
    if not _loaded:
        definitions = servermanager.ProxyManager().SMProxyManager.GetProxyDefinitionManager()
        if not definitions.HasDefinition("representations", "SlitLightRepresentation"):
            simple.LoadPlugin(os.environ["SLITLIGHT_PLUGIN"], remote=False, ns=globals())
        # The camera a scene sets stays: no reset at the first render.
        simple._DisableFirstRenderCameraReset()
        _loaded.append(True)


def write_vti(image, name):
    """Writes image to OUTPUT/name.vti (what ParaView's reader reads), its
    scalars named "density", and returns the path."""
    os.makedirs(OUTPUT, exist_ok=True)
    image.GetPointData().GetScalars().SetName("density")  # what Scene colours by
    path = os.path.join(OUTPUT, name + ".vti")
    w = vtkXMLImageDataWriter()
    w.SetFileName(path)
    w.SetInputData(image)
    w.Write()
    return path


def camera_of(image, azimuth=30.0, up=(0.0, 0.0, 1.0)):
    """The project's native view (scenes.look_at_volume: view-up the slice axis)."""
    ren, _ = scenes.make_renderer(*SIZE)
    cam = scenes.look_at_volume(ren, image, azimuth=azimuth, up=up)
    return {"position": cam.GetPosition(), "focal": cam.GetFocalPoint(), "up": cam.GetViewUp(),
            "scale": cam.GetParallelScale()}


class Scene:
    """One volume shown in a ParaView render view as "Slit Light"."""

    def __init__(self, vti, window, shade=True, opacity_unit=4.0, camera=None, light_kit=True):
        load_plugin()
        self.window = window
        self.reader = simple.XMLImageDataReader(FileName=[vti])
        self.view = v = simple.CreateRenderView()
        v.ViewSize = list(SIZE)
        v.OrientationAxesVisibility = 0
        v.UseColorPaletteForBackground = 0
        v.Background = [0.0, 0.0, 0.0]
        v.UseLight = 1 if light_kit else 0
        self.display = d = simple.Show(self.reader, v)
        d.Representation = "Slit Light"
        # ParaView colours by an array by itself only for "Volume" (a
        # hard-coded name): done here.
        simple.ColorBy(d, ("POINTS", "density"))
        lo, hi = window
        lut = simple.GetColorTransferFunction("density")
        lut.AutomaticRescaleRangeMode = "Never"
        lut.RGBPoints = [lo, 1.0, 1.0, 1.0, hi, 1.0, 1.0, 1.0]
        pwf = simple.GetOpacityTransferFunction("density")
        pwf.Points = [lo, 0.0, 0.5, 0.0, hi, 1.0, 0.5, 0.0]
        # scenes.paper_property's material
        d.Shade = 1 if shade else 0
        d.Ambient, d.Diffuse, d.Specular, d.SpecularPower = 0.0, 0.8, 0.3, 20.0
        d.ScalarOpacityUnitDistance = opacity_unit
        d.InterpolationType = "Linear"
        self.shade, self.opacity_unit = shade, opacity_unit
        if camera:
            v.CameraPosition, v.CameraFocalPoint = camera["position"], camera["focal"]
            v.CameraViewUp, v.CameraParallelScale = camera["up"], camera["scale"]
            v.CameraParallelProjection = 1

    def add_side_light(self, azimuth_deg=70.0, intensity=1.0):
        """A directional scene light beside the view, in the slice planes
        (the mapper's exact case), turned azimuth_deg about the view-up."""
        light = simple.AddLight(view=self.view)
        light.Coords = "Scene"
        light.Type = "Directional"
        light.Intensity = intensity
        cam = self.view.GetRenderer().GetActiveCamera()
        f = np.array(cam.GetFocalPoint())
        back = np.array(cam.GetPosition()) - f
        up = np.array(cam.GetViewUp())
        a = np.radians(azimuth_deg)
        side = np.cross(up, back)
        pos = f + np.cos(a) * back + np.sin(a) * side
        light.Position = list(pos)
        light.FocalPoint = list(f)
        return light

    def mapper(self):
        """The representation's vtkSlitLightVolumeMapper (builtin session)."""
        rep = self.display.GetClientSideObject().GetActiveRepresentation()
        return rep.GetActor().GetMapper()

    def render(self, name):
        """ParaView's image as (height, width, 3) uint8, row 0 at the bottom."""
        path = os.path.join(OUTPUT, name + ".png")
        self.render_to(path)
        return scenes.read_png(path)

    def render_to(self, path):
        """Renders and saves ParaView's image as a PNG."""
        simple.Render(self.view)
        simple.SaveScreenshot(path, self.view, ImageResolution=list(SIZE), TransparentBackground=0)

    def reference(self, image, scattering=None, **settings):
        """The same scene by the mapper in a plain VTK window: the property
        built by scenes.paper_property, ParaView's camera and lights copied."""
        ren, win = scenes.make_renderer(*SIZE)
        prop, _ = scenes.paper_property(self.window, shade=self.shade, opacity_unit=self.opacity_unit)
        vol, m = scenes.volume_actor(image, prop, scattering=scattering)
        for key, value in settings.items():
            getattr(m, "Set" + key)(value)
        ren.AddVolume(vol)
        ren.GetActiveCamera().DeepCopy(self.view.GetRenderer().GetActiveCamera())
        lights = self.view.GetRenderer().GetLights()
        lights.InitTraversal()
        for _ in range(lights.GetNumberOfItems()):
            copy = vtkLight()
            copy.DeepCopy(lights.GetNextItem())
            ren.AddLight(copy)
        win.Render()
        return scenes.window_rgb(win)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        simple.Delete(self.display)
        simple.Delete(self.view)
        simple.Delete(self.reader)


def difference(a, b):
    """(max, RMS) of the grey-level difference of two uint8 images."""
    d = a.astype(np.int32) - b.astype(np.int32)
    return int(np.abs(d).max()), float(np.sqrt(np.mean(d.astype(np.float64) ** 2)))


def assert_matches(got, want, what, bound):
    """ParaView's image within bound grey levels of the mapper's, both finite and printed."""
    assert np.isfinite(got).all() and np.isfinite(want).all()
    worst, rms = difference(got, want)
    print(f"{what}: ParaView vs the mapper outside it: max {worst} RMS {rms:.3f}")
    assert worst <= bound, f"{what}: ParaView's image is {worst} grey levels from the mapper's (RMS {rms:.3f})"
