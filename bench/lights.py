"""Light placement x view: the slit-light mapper at its defaults (or a preset)
against vtkFixedPointVolumeRayCastMapper, shaded, in one run.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
        /usr/bin/python3 bench/lights.py [--n 256] [--size 512] [--preset defaults]

The scene is issue 13's: an n^3 uint16 volume of nested shells (spacing 1),
semi-transparent (an opacity ramp that lets the light through) or opaque
(the outer shell stops every ray), 512x512, parallel camera. For each
elevation and light the medians over an azimuth sweep are printed: seconds
per frame of both mappers, their ratio (fixed-point / slit-light: above 1
this mapper is faster) and the slowest light's time over the headlight's
at that view (the "cliff" column).
"""
import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

from slitlight import scenes
from slitlight.quality import apply_preset

LIGHTS = {
    "headlight": None,
    "dir45": "directional, 45 deg front-left",
    "side": "positional, 90 deg to the side",
    "behind": "positional, behind",
    "inside": "positional, inside",
    "near": "positional, 0.6 diagonals front-left",
    "far": "positional, 10 diagonals front-left",
}


def shells(n):
    """Nested spherical shells (uint16): densities 1000, 1500, 2000 from outside in."""
    x = (np.arange(n) - (n - 1) / 2.0) / (n / 2.0)
    r = np.sqrt(x[None, None, :] ** 2 + x[None, :, None] ** 2 + x[:, None, None] ** 2)
    a = np.zeros((n, n, n), np.float32)
    for radius, value in ((0.9, 1000.0), (0.6, 1500.0), (0.3, 2000.0)):
        # a shell 0.08 thick, edges smooth over ~2 voxels (band-limited)
        a = np.maximum(a, value * np.clip((0.08 - np.abs(r - radius + 0.04)) * n / 4.0 + 0.5, 0, 1))
    a[r < 0.3] = 2000.0
    return scenes.volume_from_array(a.astype(np.uint16))


def property_of(kind):
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction, vtkVolumeProperty
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction

    prop = vtkVolumeProperty()
    op = vtkPiecewiseFunction()
    if kind == "semi":
        op.AddPoint(500, 0.0)
        op.AddPoint(1000, 0.02)
        op.AddPoint(1500, 0.05)
        op.AddPoint(2000, 0.3)
    else:
        op.AddPoint(500, 0.0)
        op.AddPoint(900, 1.0)
    col = vtkColorTransferFunction()
    col.AddRGBPoint(500, 0.9, 0.6, 0.5)
    col.AddRGBPoint(1500, 1.0, 1.0, 0.9)
    col.AddRGBPoint(2000, 1.0, 1.0, 1.0)
    prop.SetScalarOpacity(op)
    prop.SetColor(col)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(0.1)
    prop.SetDiffuse(0.8)
    prop.SetSpecular(0.3)
    prop.SetSpecularPower(20.0)
    return prop


def place_light(ren, key, image):
    from vtkmodules.vtkRenderingCore import vtkLight

    if key == "headlight":
        return
    b = image.GetBounds()
    c = np.array([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])
    diag = math.sqrt((b[1] - b[0]) ** 2 + (b[3] - b[2]) ** 2 + (b[5] - b[4]) ** 2)
    cam = ren.GetActiveCamera()
    dop = np.array(cam.GetDirectionOfProjection())
    up = np.array(cam.GetViewUp())
    right = np.cross(dop, up)
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    if key == "dir45":
        d = (dop + right) / math.sqrt(2.0)  # travels 45 deg off the view, from the front-left
        light.SetPositional(0)
        light.SetPosition(*(c - d))
        light.SetFocalPoint(*c)
    else:
        where = {"side": c - right * diag, "behind": c + dop * diag, "inside": c,
                 "near": c + 0.6 * diag * (-dop - right) / math.sqrt(2.0),
                 "far": c + 10.0 * diag * (-dop - right) / math.sqrt(2.0)}[key]
        light.SetPositional(1)
        light.SetConeAngle(180.0)
        light.SetPosition(*where)
        light.SetFocalPoint(*(c + 0.01 * dop if key == "inside" else c))
    ren.AddLight(light)


def time_frames(render, frames):
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        render()
        times.append(time.perf_counter() - t0)
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=256, help="volume edge in voxels")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--preset", default="defaults", help="defaults, fast, balanced, accurate, reference")
    ap.add_argument("--lights", default="headlight,dir45,side,behind,inside,near,far")
    ap.add_argument("--scenes", default="semi,opaque")
    ap.add_argument("--elevations", default="0,30,60")
    ap.add_argument("--azimuths", default="10,25,40")
    ap.add_argument("--no-fixed-point", dest="fixed", action="store_false")
    args = ap.parse_args()

    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
    from vtkmodules.vtkRenderingCore import vtkRenderWindow, vtkRenderer
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the fixed-point mapper's window)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

    image = shells(args.n)
    lights = args.lights.split(",")
    azimuths = [float(a) for a in args.azimuths.split(",")]
    print(f"# {' '.join(sys.argv)}")
    print(f"# {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; shells {args.n}^3 uint16 -> "
          f"{args.size}x{args.size}; slit-light at {args.preset}; medians over azimuths {args.azimuths}")
    keep = []
    fpwin = vtkRenderWindow()
    fpwin.SetSize(args.size, args.size)
    fpwin.SetOffScreenRendering(1)
    fpren = vtkRenderer()
    fpwin.AddRenderer(fpren)
    keep.append(fpwin)
    print("\n| scene | elevation | light | fixed-point s | slit-light s | ratio | x headlight |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for kind in args.scenes.split(","):
        for el in [float(e) for e in args.elevations.split(",")]:
            head = None
            for key in lights:
                fp_t, sl_t = [], []
                for az in azimuths:
                    ren, win = scenes.make_renderer(args.size, args.size)
                    keep.append((ren, win))
                    vol, m = scenes.volume_actor(image, property_of(kind))
                    if args.preset != "defaults":
                        apply_preset(m, args.preset)
                    ren.AddVolume(vol)
                    scenes.look_at_volume(ren, image, azimuth=az, elevation=el)
                    place_light(ren, key, image)
                    sl_t.append(statistics.median(time_frames(lambda: m.RenderToImage(ren, vol), 2)[1:] or [0]))
                    if args.fixed:
                        fpren.RemoveAllViewProps()
                        fpren.RemoveAllLights()
                        fpren.SetActiveCamera(ren.GetActiveCamera())
                        fm = vtkFixedPointVolumeRayCastMapper()
                        fvol, _ = scenes.volume_actor(image, property_of(kind), mapper=fm)
                        fpren.AddVolume(fvol)
                        place_light(fpren, key, image)
                        fp_t.append(statistics.median(time_frames(fpwin.Render, 3)[1:]))
                    ren.RemoveAllViewProps()
                s = statistics.median(sl_t)
                f = statistics.median(fp_t) if fp_t else float("nan")
                head = s if key == "headlight" else head
                rel = s / head if head else float("nan")
                print(f"| {kind} | {el:g} | {key} | {f:.3f} | {s:.3f} | {f / s:.2f} | {rel:.2f} |", flush=True)


if __name__ == "__main__":
    main()
