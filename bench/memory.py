"""Peak memory beyond the input, the slit-light mapper (its defaults) beside
vtkFixedPointVolumeRayCastMapper, per scene and view, each case in its own
process:

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
        /usr/bin/python3 bench/memory.py [--n 256] [--size 512]

A case builds its volume, resets the process's peak resident set
(/proc/self/clear_refs), renders, and reports the peak (VmHWM) minus the
resident set before the render, in MiB and as a multiple of the input's
bytes. Views: native (elevation 0), oblique (elevation 30), and "turning"
(elevation 30, then a second orientation: the peak while a new
orientation's data replaces the old one).
"""
import argparse
import json
import os
import subprocess
import sys

VIEWS = {"native": [(25.0, 0.0)], "oblique": [(25.0, 30.0)], "turning": [(25.0, 30.0), (60.0, 45.0)]}


def status(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(field)


def one_case(mapper_kind, n, size, view, light):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import lights
    from slitlight import scenes

    image = lights.shells(n)
    nbytes = image.GetPointData().GetScalars().GetNumberOfValues() * image.GetPointData().GetScalars().GetDataTypeSize()
    prop = lights.property_of("semi")
    if mapper_kind == "fixed":
        from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
        from vtkmodules.vtkRenderingCore import vtkRenderWindow, vtkRenderer
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401

        win = vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetSize(size, size)
        ren = vtkRenderer()
        win.AddRenderer(ren)
        vol, _ = scenes.volume_actor(image, prop, mapper=vtkFixedPointVolumeRayCastMapper())
        render = win.Render
    else:
        ren, win = scenes.make_renderer(size, size)
        vol, m = scenes.volume_actor(image, prop)
        render = lambda: m.RenderToImage(ren, vol)  # noqa: E731
    ren.AddVolume(vol)
    import gc

    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    before = status("VmRSS")
    for az, el in VIEWS[view]:
        ren.RemoveAllLights()
        scenes.look_at_volume(ren, image, azimuth=az, elevation=el)
        lights.place_light(ren, light, image)
        render()
    peak = status("VmHWM")
    return {"extra": peak - before, "input": nbytes}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--views", default="native,oblique,turning")
    ap.add_argument("--light", default="side", help="bench/lights.py's light names")
    ap.add_argument("--case", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.case:
        kind, view = args.case.split(":")
        print(json.dumps(one_case(kind, args.n, args.size, view, args.light)))
        return
    print(f"# {' '.join(sys.argv)}")
    print(f"# shells {args.n}^3 uint16, {args.size}x{args.size}, light {args.light}, the slit-light mapper's defaults")
    print("\n| view | slit-light extra MiB | x input | fixed-point extra MiB | x input |")
    print("|---|---:|---:|---:|---:|")
    for view in args.views.split(","):
        row = []
        for kind in ("slit", "fixed"):
            out = subprocess.run([sys.executable, __file__, "--n", str(args.n), "--size", str(args.size),
                                  "--light", args.light, "--case", f"{kind}:{view}"],
                                 capture_output=True, text=True)
            if out.returncode != 0:
                row += ["failed", ""]
                sys.stderr.write(out.stderr[-2000:])
                continue
            r = json.loads(out.stdout.strip().splitlines()[-1])
            row += [f"{r['extra'] / 2**20:.0f}", f"{r['extra'] / r['input']:.2f}"]
        print(f"| {view} | " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()
