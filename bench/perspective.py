"""Perspective camera (VTK's default, the README example's): the slit-light
mapper at its defaults against vtkFixedPointVolumeRayCastMapper, shaded,
in one run (issue 13).

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
        /usr/bin/python3 bench/perspective.py [--size 400] [--frames 3]

Scenes: CThead 256x256x113 (soft tissue, the paper's transfer functions)
and lights.py's semi-transparent shells (128^3 unless --n). Camera: a
30 degree perspective view at the distance that frames the volume, azimuth
25. Lights: a positional side light (90 degrees to the side), a
directional light 45 degrees front-left, the headlight, and the side light
with shadows off. Printed: median seconds per frame of both mappers and
the ratio (fixed-point / slit-light: above 1 this mapper is faster).
"""
import argparse
import math
import os
import statistics
import sys
import time

from vtkmodules.vtkIOImage import vtkMetaImageReader

from slitlight import scenes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lights  # noqa: E402  (the shells scene and its light placement)

DATA = os.environ.get("SLITLIGHT_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
CASES = {  # name: (lights.place_light key, shadows)
    "side": ("side", True),
    "dir45": ("dir45", True),
    "headlight": ("headlight", True),
    "shadows off": ("side", False),
}


def cthead():
    reader = vtkMetaImageReader()
    reader.SetFileName(os.path.join(DATA, "cthead_256x256x113.mhd"))
    reader.Update()
    return reader.GetOutput()


def scene(kind, n):
    """The volume, its property maker and the mapper's density window (None: the scalar range)."""
    if kind == "cthead":
        return cthead(), (lambda: scenes.paper_property(scenes.CTHEAD_SOFT_TISSUE)[0]), scenes.CTHEAD_SOFT_TISSUE
    return lights.shells(n), (lambda: lights.property_of("semi")), None


def perspective(ren, image, azimuth, angle=30.0):
    """lights.py's view, turned perspective: the same framing at the distance it needs."""
    cam = scenes.look_at_volume(ren, image, azimuth=azimuth, up=(0.0, 0.0, 1.0))
    scale = cam.GetParallelScale()
    cam.ParallelProjectionOff()
    cam.SetViewAngle(angle)
    d = scale / math.tan(math.radians(angle / 2.0))
    f = cam.GetFocalPoint()
    dop = cam.GetDirectionOfProjection()
    cam.SetPosition(*(f[i] - d * dop[i] for i in range(3)))
    b = image.GetBounds()
    radius = 0.5 * math.hypot(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    cam.SetClippingRange(max(d - 2 * radius, 0.01 * d), d + 2 * radius)
    return cam


def timed(render, frames):
    times = []
    for _ in range(frames + 1):
        t0 = time.perf_counter()
        render()
        times.append(time.perf_counter() - t0)
    return statistics.median(times[1:])  # (the first frame builds the tables)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=400)
    ap.add_argument("--n", type=int, default=128, help="shells volume edge in voxels")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--azimuth", type=float, default=25.0)
    ap.add_argument("--scenes", default="cthead,shells")
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args()

    from vtkmodules.vtkRenderingCore import vtkRenderWindow, vtkRenderer
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the fixed-point mapper's window)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

    print(f"# {' '.join(sys.argv)}")
    print(f"# {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; {args.size}x{args.size}, perspective 30 deg, "
          f"azimuth {args.azimuth:g}; slit-light at its defaults; median of {args.frames} frames")
    print("\n| scene | light | fixed-point s | slit-light s | ratio |")
    print("|---|---|---:|---:|---:|")
    fpwin = vtkRenderWindow()
    fpwin.SetSize(args.size, args.size)
    fpwin.SetOffScreenRendering(1)
    fpren = vtkRenderer()
    fpwin.AddRenderer(fpren)
    for kind in args.scenes.split(","):
        image, make_prop, window = scene(kind, args.n)
        for case in args.cases.split(","):
            key, shadows = CASES[case]
            ren, win = scenes.make_renderer(args.size, args.size)
            vol, m = scenes.volume_actor(image, make_prop())
            if window:
                m.SetDensityWindow(*window)
            m.SetShadows(1 if shadows else 0)
            ren.AddVolume(vol)
            perspective(ren, image, args.azimuth)
            lights.place_light(ren, key, image)
            sl = timed(lambda: m.RenderToImage(ren, vol), args.frames)
            fpren.RemoveAllViewProps()
            fpren.RemoveAllLights()
            fpren.SetActiveCamera(ren.GetActiveCamera())
            fvol, _ = scenes.volume_actor(image, make_prop(), mapper=vtkFixedPointVolumeRayCastMapper())
            fpren.AddVolume(fvol)
            lights.place_light(fpren, key, image)
            fp = timed(fpwin.Render, args.frames)
            print(f"| {kind} | {case} | {fp:.3f} | {sl:.3f} | {fp / sl:.2f} |", flush=True)
            ren.RemoveAllViewProps()


if __name__ == "__main__":
    main()
