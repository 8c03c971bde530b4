#!/usr/bin/python3
"""Speed of vtkSlitLightVolumeMapper against vtkFixedPointVolumeRayCastMapper.

Both mappers render the same volume with the same vtkVolumeProperty (the
paper's transfer functions, shading on) and the same camera, frame by frame
over an azimuth sweep about the slice axis, in the same process:

- slit-light: shadows and shading on, headless RenderToImage() (no OpenGL);
- fixed-point: vtkFixedPointVolumeRayCastMapper in a real render window of
  the same size, its default still-render settings (ImageSampleDistance 1,
  SampleDistance 1; the window's desired update rate is 0.0001 so that the
  volume's allocated render time never drops it to interactive sampling).

Seconds per frame are wall clock around RenderToImage() and around
renWin.Render(); the mappers' own timers (GetLastRenderTime(),
GetTimeToDraw()) are reported beside them. The first frame of each mapper
(preprocessing: normalization and gradients) is reported on its own and left
out of the median and the minimum.

Needs an X display for the fixed-point window, e.g.
  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" /usr/bin/python3 bench/bench.py
with PYTHONPATH pointing at the build's lib/python3/dist-packages.
"""
import argparse
import datetime
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time

SLIT = "slit-light"
FIXED = "fixed-point"


def parse_sizes(text):
    """'512' or '512x384,256' -> [(512, 512), (512, 384), (256, 256)]."""
    sizes = []
    for part in text.split(","):
        part = part.strip().lower()
        if not part:
            continue
        w, _, h = part.partition("x")
        w = int(w)
        h = int(h) if h else w
        if w < 1 or h < 1:
            raise argparse.ArgumentTypeError(f"bad image size: {part}")
        sizes.append((w, h))
    if not sizes:
        raise argparse.ArgumentTypeError("no image size given")
    return sizes


def parse_azimuths(text):
    """'0:90:10' (start:stop:step, stop included) or '0,15,30' -> list of degrees."""
    text = text.strip()
    if ":" in text:
        parts = [float(p) for p in text.split(":")]
        if len(parts) != 3 or parts[2] <= 0:
            raise argparse.ArgumentTypeError("azimuth range is START:STOP:STEP with STEP > 0")
        start, stop, step = parts
        out, a = [], start
        while a <= stop + 1e-9:
            out.append(round(a, 6))
            a += step
    else:
        out = [float(p) for p in text.split(",") if p.strip()]
    if not out:
        raise argparse.ArgumentTypeError("no azimuth given")
    return out


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_revision():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (rev + (" (modified tree)" if dirty else "")) if rev else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def machine_lines(threads):
    from vtkmodules.vtkCommonCore import vtkSMPTools, vtkVersion

    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        usable = os.cpu_count()
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return [
        f"date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}",
        f"command: {shlex.join([sys.executable] + sys.argv)}",
        f"machine: nproc {usable} (cpu_count {os.cpu_count()}), CPU {cpu_model()}",
        f"VTK {vtkVersion.GetVTKVersion()}, vtkSMPTools backend {vtkSMPTools.GetBackend()}, "
        f"Python {platform.python_version()}, source {git_revision()}",
        f"threads: {threads if threads > 0 else 'each mapper default'}; load average at start: {load}",
    ]


def build_scenes(args):
    """[(name, image, window, view_up)], with printed notes for skipped scenes."""
    from slitlight import scenes

    out, notes = [], []
    if "cthead" in args.scenes:
        if args.quick:
            notes.append("CThead skipped (--quick).")
        else:
            path = scenes.data_file("cthead_256x256x113.mhd")
            if path is None:
                notes.append(f"CThead skipped: cthead_256x256x113.mhd not found in the shared data "
                             f"folder ({scenes.DATA_DIR or 'unset'}; set SLITLIGHT_DATA).")
            else:
                image = scenes.read_volume(path)
                d = image.GetDimensions()
                out.append((f"CThead {d[0]}x{d[1]}x{d[2]}", image, scenes.CTHEAD_SOFT_TISSUE, (0.0, 0.0, -1.0)))
    if "phantom" in args.scenes:
        n = 64 if args.quick else args.phantom_size
        image = scenes.phantom((n, n, n), (1.0, 1.0, 1.0))
        out.append((f"phantom {n}^3", image, scenes.PHANTOM_SOFT_TISSUE, (0.0, 0.0, 1.0)))
    return out, notes


class Windows:
    """One real render window (and renderer) per image size, kept alive to the end.

    Destroying an offscreen window and creating another in the same process
    was seen to give the fixed-point mapper a wrong aspect, so windows are
    reused and never finalized before exit.
    """

    def __init__(self):
        self.by_size = {}
        self.keep = []  # the slit-light renderers and their (never initialized) windows

    def get(self, width, height):
        from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL window)
        import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401  (display helper)

        key = (width, height)
        if key not in self.by_size:
            win = vtkRenderWindow()
            win.SetSize(width, height)
            win.SetWindowName(f"bench {width}x{height}")
            ren = vtkRenderer()
            ren.SetBackground(0.0, 0.0, 0.0)
            win.AddRenderer(ren)
            win.SetDesiredUpdateRate(0.0001)  # still renders: allocated time 1 / 0.0001 s
            win.Render()  # create the OpenGL context now, outside any timing
            self.by_size[key] = (win, ren)
        return self.by_size[key]


def window_rgb(win, width, height):
    """The front buffer as a (height, width, 3) uint8 array, row 0 at the bottom."""
    from vtkmodules.vtkCommonCore import vtkUnsignedCharArray
    from vtkmodules.util.numpy_support import vtk_to_numpy

    arr = vtkUnsignedCharArray()
    win.GetPixelData(0, 0, width - 1, height - 1, 1, arr, 0)
    return vtk_to_numpy(arr).reshape(height, width, 3).copy()


def silhouette_iou(a_rgb, b_rgb, level=3):
    """Intersection over union of the non-black pixels of two uint8 images."""
    import numpy as np

    a = a_rgb.max(axis=2) >= level
    b = b_rgb.max(axis=2) >= level
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0


def bench_scene(name, image, window, up, size, args, windows, log):
    """Renders the sweep with both mappers; returns a list of result dicts."""
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
    from slitlight import scenes

    width, height = size
    prop, _ = scenes.paper_property(window, shade=True)

    # Slit-light: a renderer in a window that is never initialized (no OpenGL).
    sl_ren, sl_win = scenes.make_renderer(width, height)
    sl_vol, sl_mapper = scenes.volume_actor(image, prop)
    sl_mapper.SetShadows(1)
    sl_mapper.SetNumberOfThreads(args.threads)
    sl_ren.AddVolume(sl_vol)
    windows.keep.append((sl_ren, sl_win))

    # Fixed-point: the real window of this size, same camera object.
    fp_win, fp_ren = windows.get(width, height)
    fp_ren.RemoveAllViewProps()
    fp_mapper = vtkFixedPointVolumeRayCastMapper()
    if args.threads > 0:
        fp_mapper.SetNumberOfThreads(args.threads)
    fp_vol, _ = scenes.volume_actor(image, prop, mapper=fp_mapper)
    fp_ren.AddVolume(fp_vol)
    cam = fp_ren.GetActiveCamera()
    sl_ren.SetActiveCamera(cam)

    frames = {SLIT: [], FIXED: []}
    own = {SLIT: [], FIXED: []}
    direct = []
    still = []
    sl_rgb = fp_rgb = None
    label = f"{name} {width}x{height}"
    for n, az in enumerate(args.azimuths):
        scenes.look_at_volume(fp_ren, image, azimuth=az, up=up)
        fp_ren.ResetCameraClippingRange()

        t0 = time.perf_counter()
        out = sl_mapper.RenderToImage(sl_ren, sl_vol)
        t_sl = time.perf_counter() - t0
        if out is None:
            raise RuntimeError(f"{label}: slit-light RenderToImage failed at azimuth {az}")
        frames[SLIT].append(t_sl)
        own[SLIT].append(sl_mapper.GetLastRenderTime())
        direct.append(bool(sl_mapper.GetLastRenderWasDirect()))
        if n == len(args.azimuths) - 1:
            sl_rgb = scenes.to_rgb8(scenes.image_to_numpy(out))
            if args.save_images:
                scenes.write_png(scenes.image_to_numpy(out),
                                 os.path.join(args.save_images, f"{slug(label)}_az{az:g}_slitlight.png"))

        t0 = time.perf_counter()
        fp_win.Render()
        t_fp = time.perf_counter() - t0
        frames[FIXED].append(t_fp)
        own[FIXED].append(fp_mapper.GetTimeToDraw())
        still.append((fp_mapper.GetImageSampleDistance(), fp_vol.GetAllocatedRenderTime()))
        if n == len(args.azimuths) - 1:
            fp_rgb = window_rgb(fp_win, width, height)
            if args.save_images:
                save_rgb(fp_rgb, os.path.join(args.save_images, f"{slug(label)}_az{az:g}_fixedpoint.png"))
        log(f"  {label} azimuth {az:6.1f}: {SLIT} {t_sl:8.3f} s   {FIXED} {t_fp:8.3f} s")

    interactive = [s for s in still if s[0] != 1.0 or s[1] < 1.0]
    if interactive:
        log(f"  WARNING {label}: fixed-point rendered with ImageSampleDistance/allocated time "
            f"{interactive[0]} on {len(interactive)} frames (not still-render settings)")
    iou = silhouette_iou(sl_rgb, fp_rgb)
    log(f"  {label}: same-view check, non-black pixels agree (IoU) {iou:.3f} at azimuth "
        f"{args.azimuths[-1]:g}; slit-light frames direct (no reslice): {sum(direct)}/{len(direct)}; "
        f"fixed-point ImageSampleDistance {still[-1][0]:g}, allocated render time {still[-1][1]:g} s")
    fp_ren.RemoveVolume(fp_vol)

    threads = {SLIT: args.threads if args.threads > 0 else _smp_threads(),
               FIXED: fp_mapper.GetNumberOfThreads()}
    results = []
    for mapper in (SLIT, FIXED):
        f = frames[mapper]
        steady = f[1:] if len(f) > 1 else f
        results.append(dict(scene=name, size=size, mapper=mapper, first=f[0],
                             median=statistics.median(steady), min=min(steady),
                             own=statistics.median(own[mapper][1:] if len(f) > 1 else own[mapper]),
                             frames=len(steady), threads=threads[mapper], iou=iou))
    return results


def _smp_threads():
    from vtkmodules.vtkCommonCore import vtkSMPTools

    return vtkSMPTools.GetEstimatedNumberOfThreads()


def slug(text):
    return "".join(c if c.isalnum() else "_" for c in text).strip("_").lower()


def save_rgb(rgb, path):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter

    h, w, _ = rgb.shape
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    img.GetPointData().SetScalars(numpy_to_vtk(rgb.reshape(-1, 3), deep=1))
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(img)
    writer.Write()


HEADER = ("| scene | image | mapper | threads | first frame (s) | median (s/frame) | min (s) "
          "| mapper's own timer, median (s) | frames in median | fixed-point / slit-light |")
RULE = "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"


def table(results):
    lines = [HEADER, RULE]
    by_key = {}
    for r in results:
        by_key.setdefault((r["scene"], r["size"]), {})[r["mapper"]] = r
    for r in results:
        ratio = ""
        if r["mapper"] == FIXED:
            pair = by_key[(r["scene"], r["size"])]
            ratio = f"{pair[FIXED]['median'] / pair[SLIT]['median']:.3g}"
        w, h = r["size"]
        lines.append(f"| {r['scene']} | {w}x{h} | {r['mapper']} | {r['threads']} | {r['first']:.3f} "
                     f"| {r['median']:.3f} | {r['min']:.3f} | {r['own']:.3f} | {r['frames']} | {ratio} |")
    return lines


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="tiny run for CI: 64^3 phantom, 128x128, 2 azimuths, CThead skipped")
    p.add_argument("--sizes", type=parse_sizes, default=None,
                   help="image sizes, e.g. 512 or 512x512,1024 (default 512; --quick 128)")
    p.add_argument("--azimuths", type=parse_azimuths, default=None,
                   help="degrees about the slice axis, START:STOP:STEP (stop included) or a list "
                        "(default 0:90:10; --quick 0,10)")
    p.add_argument("--threads", type=int, default=0,
                   help="threads for both mappers (0: each mapper's default, all cores)")
    p.add_argument("--scenes", default="cthead,phantom",
                   help="comma-separated subset of cthead,phantom (default both)")
    p.add_argument("--phantom-size", type=int, default=256, help="phantom edge in voxels (default 256)")
    p.add_argument("--output", metavar="FILE.md", help="also write the machine lines and table as Markdown")
    p.add_argument("--save-images", metavar="DIR", help="write both mappers' last frames as PNG into DIR")
    args = p.parse_args(argv)
    args.scenes = {s.strip().lower() for s in args.scenes.split(",") if s.strip()}
    unknown = args.scenes - {"cthead", "phantom"}
    if unknown:
        p.error(f"unknown scene(s): {', '.join(sorted(unknown))}")
    if args.sizes is None:
        args.sizes = [(128, 128)] if args.quick else [(512, 512)]
    if args.azimuths is None:
        args.azimuths = [0.0, 10.0] if args.quick else parse_azimuths("0:90:10")
    if args.threads < 0:
        p.error("--threads must be >= 0")
    if args.save_images:
        os.makedirs(args.save_images, exist_ok=True)
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        print("bench: no DISPLAY: the fixed-point mapper needs a real render window; run under\n"
              '  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" /usr/bin/python3 bench/bench.py ...',
              file=sys.stderr)
        return 2

    def log(line):
        print(line, flush=True)

    head = machine_lines(args.threads)
    busy = os.getloadavg()[0]
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if busy > 0.5 * usable:
        head.append(f"note: the machine is busy (1-minute load {busy:.2f} on {usable} cores): "
                    "timings are inflated and noisy")
    for line in head:
        log(line)
    log("")
    scene_list, notes = build_scenes(args)
    for note in notes:
        log(f"note: {note}")
    if not scene_list:
        log("bench: nothing to render")
        return 1

    windows = Windows()
    results = []
    for name, image, window, up in scene_list:
        for size in args.sizes:
            results += bench_scene(name, image, window, up, size, args, windows, log)

    lines = table(results)
    speed = []
    for r in results:
        if r["mapper"] == SLIT:
            fp = next(x for x in results if x["mapper"] == FIXED and x["scene"] == r["scene"] and x["size"] == r["size"])
            speed.append(f"{r['scene']} {r['size'][0]}x{r['size'][1]}: slit-light takes "
                         f"{r['median'] / fp['median']:.3g}x the fixed-point median")
    footer = [
        "",
        "; ".join(speed) + ".",
        f"azimuths (degrees): {', '.join(f'{a:g}' for a in args.azimuths)}; the first frame of each "
        "mapper is left out of the median and the minimum.",
        "Seconds are wall clock: slit-light around RenderToImage() (headless, no display), "
        "fixed-point around renWin.Render() (ray casting, texture display and buffer swap). "
        "\"Mapper's own timer\" is GetLastRenderTime() / GetTimeToDraw().",
        f"load average at end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}",
    ]
    log("")
    for line in lines + footer:
        log(line)
    if args.output:
        with open(args.output, "w") as f:
            f.write("# Slit-light vs fixed-point benchmark\n\n")
            f.write("".join(f"- {line}\n" for line in head))
            f.write("".join(f"- note: {n}\n" for n in notes))
            f.write("\n" + "\n".join(lines) + "\n" + "\n".join(footer) + "\n")
        log(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
