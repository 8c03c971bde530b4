"""Renders one scene spec of fuzz_cases.api_case (argv[1], JSON) with the
Python API and prints one JSON line: the errors and warnings the mapper
reported and the image's range (test_fuzz.py runs it in a subprocess)."""
import json
import math
import sys

import numpy as np
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction, vtkPlane
from vtkmodules.vtkRenderingCore import vtkLight, vtkVolume

from fuzz_cases import ball
from slitlight import scenes, vtkSlitLightVolumeMapper


class Scene:
    def __init__(self, spec):
        a = ball(spec["dims"], spec["dtype"]).reshape(spec["dims"][::-1])
        self.image = scenes.volume_from_array(a)
        lo, hi = float(a.min()), float(a.max())
        self.prop, _ = scenes.paper_property((lo, hi) if hi > lo else (lo - 0.5, lo + 0.5))
        self.ren, self.win = scenes.make_renderer(*spec["size"])
        self.vol, self.mapper = scenes.volume_actor(self.image, self.prop)
        self.ren.AddVolume(self.vol)
        self.errors, self.warnings = [], []
        for obj in (self.mapper,):
            obj.AddObserver(vtkCommand.ErrorEvent, self.on_error)
            obj.AddObserver(vtkCommand.WarningEvent, self.on_warning)
        self.perspective = spec["perspective"]
        self.place_camera()

    def place_camera(self, azimuth=0.0, elevation=0.0):
        cam = scenes.look_at_volume(self.ren, self.image, azimuth, elevation)
        if self.perspective:
            cam.ParallelProjectionOff()
            self.ren.ResetCamera(self.image.GetBounds())
        return cam

    def on_error(self, obj, event, data=None):
        self.errors.append(str(data).strip().splitlines()[-1])

    def on_warning(self, obj, event, data=None):
        self.warnings.append(str(data).strip().splitlines()[-1])

    on_error.CallDataType = "string0"
    on_warning.CallDataType = "string0"

    def centre_and_diagonal(self):
        b = self.image.GetBounds()
        return [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2], math.hypot(b[1] - b[0], b[3] - b[2],
                                                                                  b[5] - b[4]) + 1.0


def add_light(s, spec):
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(1 if spec["positional"] else 0)
    light.SetConeAngle(180.0)
    position = spec["position"]
    if "far" in spec:
        c, d = s.centre_and_diagonal()
        position = [c[0] - 0.6 * spec["far"] * d, c[1] - 0.8 * spec["far"] * d, c[2]]
    light.SetPosition(*position)
    light.SetFocalPoint(*spec["focal"])
    light.SetIntensity(spec["intensity"])
    light.SetColor(*spec["colour"])
    s.ren.AddLight(light)


def change_scalars(s, how):
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    a = vtk_to_numpy(s.image.GetPointData().GetScalars()).astype(np.float64)
    if how == "some_nan":
        a[::3] = np.nan
    elif how == "some_inf":
        a[::5] = np.inf
        a[1::7] = -np.inf
    elif how == "constant":
        a[:] = 7.0
    elif how == "all_nan":
        a[:] = np.nan
    elif how == "huge":
        a = a / max(a.max(), 1.0) * 3e38
    else:
        a = np.where(a > a.mean(), 1.7e308, -1.7e308)
    arr = numpy_to_vtk(a if how != "huge" else a.astype(np.float32), deep=1)
    s.image.GetPointData().SetScalars(arr)


def shared_scalars(s, dims):
    # a second image of other dims on the same array: rendered, then the first again
    n = s.image.GetNumberOfPoints()
    if dims[0] * dims[1] * dims[2] > n:
        return None
    other = vtkImageData()
    other.SetDimensions(*dims)
    other.GetPointData().SetScalars(s.image.GetPointData().GetScalars())
    return other


def apply(s, name, value):
    cam = s.ren.GetActiveCamera()
    if name == "azimuth":
        s.place_camera(value, 0.0)
    elif name == "elevation":
        cam.Elevation(value)
        cam.OrthogonalizeViewUp()
    elif name == "spacing":
        s.image.SetSpacing(*value)
        s.place_camera()
    elif name == "origin":
        s.image.SetOrigin(*value)
    elif name == "direction":
        s.image.SetDirectionMatrix(*value)
    elif name == "vol_scale":
        s.vol.SetScale(*value)
    elif name == "vol_position":
        s.vol.SetPosition(*value)
    elif name == "headlight_at":
        c, d = s.centre_and_diagonal()
        p = cam.GetPosition()
        f = cam.GetFocalPoint()
        n = math.dist(p, f)
        add_light(s, {"positional": True, "focal": list(c), "intensity": 1.0, "colour": [1, 1, 1],
                      "position": [c[i] + (p[i] - f[i]) / n * value * d for i in range(3)]})
    elif name.startswith("cam_"):
        what = name[4:]
        if what == "position":
            cam.SetPosition(*value)
        elif what == "focal":
            cam.SetFocalPoint(*value)
        elif what == "viewup":
            cam.SetViewUp(*value)
        elif what == "scale":
            cam.SetParallelScale(value)
        elif what == "clip":
            cam.SetClippingRange(*value)
        elif what == "angle":
            cam.SetViewAngle(value)
        elif what == "at_focal":
            cam.SetPosition(*cam.GetFocalPoint())
        elif what == "up_along_view":
            f, p = cam.GetFocalPoint(), cam.GetPosition()
            cam.SetViewUp(*[f[i] - p[i] for i in range(3)])
        elif what == "far":
            f, p = cam.GetFocalPoint(), cam.GetPosition()
            cam.SetPosition(*[f[i] + (p[i] - f[i]) * value for i in range(3)])
    elif name == "light":
        add_light(s, value)
    elif name == "prop":
        getattr(s.prop, "Set" + value[0])(value[1])
    elif name.startswith("node_"):
        what = name[5:]
        x = value[0] * (s.prop.GetScalarOpacity().GetRange()[1] or 1.0)
        if what == "opacity":
            s.prop.GetScalarOpacity().AddPoint(x, value[1])
        elif what == "colour":
            s.prop.GetRGBTransferFunction().AddRGBPoint(x, value[1], 1.0, 1.0)
        elif what == "gradient":
            g = vtkPiecewiseFunction()
            g.AddPoint(0.0, 0.0)
            g.AddPoint(x, value[1])
            s.prop.SetGradientOpacity(g)
        else:
            f = vtkPiecewiseFunction()
            f.AddPoint(x, value[1])
            s.mapper.SetScatteringFunction(f)
    elif name == "mapper":
        getattr(s.mapper, "Set" + value[0])(value[1])
    elif name == "interactive":
        s.mapper.AutoAdjustSampleDistancesOn()
        s.vol.SetAllocatedRenderTime(value, None)
    elif name == "clip":
        p = vtkPlane()
        p.SetOrigin(*value[0])
        p.SetNormal(*value[1])
        s.mapper.AddClippingPlane(p)
    elif name == "crop":
        s.mapper.CroppingOn()
        s.mapper.SetCroppingRegionPlanes(*value)
    elif name == "scalars":
        change_scalars(s, value)
    elif name == "window":
        s.mapper.SetDensityWindow(*value)
    elif name == "viewport":
        s.ren.SetViewport(*value)
    elif name == "shared":
        return shared_scalars(s, value)
    return None


def stats(out):
    if out is None:
        return {"image": False}
    img = scenes.image_to_numpy(out)
    finite = bool(np.isfinite(img).all())
    return {"image": True, "finite": finite, "amin": float(np.nanmin(img[..., 3])), "amax": float(np.nanmax(img[..., 3])),
            "cmin": float(np.nanmin(img[..., :3])), "cmax": float(np.nanmax(img[..., :3]))}


def main():
    spec = json.loads(sys.argv[1])
    s = Scene(spec)
    second = None
    for name, value in spec["changes"]:
        second = apply(s, name, value) or second
    result = stats(s.mapper.RenderToImage(s.ren, s.vol))
    if second is not None and result["image"]:
        # the shared-scalars image, then the first again: each as a fresh mapper renders it
        first_image = scenes.image_to_numpy(s.mapper.RenderToImage(s.ren, s.vol)).copy()
        s.mapper.SetInputData(second)
        s.mapper.RenderToImage(s.ren, s.vol)
        s.mapper.SetInputData(s.image)
        again = s.mapper.RenderToImage(s.ren, s.vol)
        result["stale"] = float(np.abs(scenes.image_to_numpy(again) - first_image).max()) if again else 0.0
    result.update(errors=s.errors, warnings=s.warnings)
    print("RESULT " + json.dumps(result))


if __name__ == "__main__":
    main()
