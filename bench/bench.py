#!/usr/bin/python3
"""Speed targets of vtkSlitLightVolumeMapper, beside vtkFixedPointVolumeRayCastMapper.

Every section renders headless with the slit-light mapper (shadows and
shading on, the --preset, default Balanced) over a short azimuth sweep about
the slice axis and prints one Markdown table, with the project's target
beside each measured ratio and whether it is met:

- speed: slit-light against vtkFixedPointVolumeRayCastMapper (shading on, its
  default still-render settings, a real render window of the same size),
  interleaved frame by frame, on semi-transparent scenes (phantom with
  PHANTOM_SOFT_TISSUE, CThead soft tissue) and an opaque one (CThead bone),
  at elevation 0 (views perpendicular to Z: no resampling) and 30 degrees
  (the slit-light mapper reslices the volume for every new orientation);
- threads: the slit-light mapper at 1 and 2 (all) threads;
- voxels: seconds per frame and per voxel for phantoms of growing size;
- terms: what shadows, shading, specular, the light, an explicit
  scattering function and the interpolation cost, relative to the base.

Seconds are wall clock around RenderToImage() and around renWin.Render().
The first frame of each mapper and orientation (preprocessing; the reslice)
is reported on its own and left out of the median.

Needs an X display for the fixed-point window (sections speed and voxels), e.g.
  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" /usr/bin/python3 bench/bench.py
with PYTHONPATH pointing at the build's lib/python3/dist-packages.
"""
import argparse
import datetime
import gc
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time

SLIT = "slit-light"
FIXED = "fixed-point"
SECTIONS = ("speed", "threads", "voxels", "terms")
SCENES = ("phantom", "cthead", "cthead-bone")
PRESETS = ("fast", "balanced", "accurate", "reference")

#: (scene class, view) -> required fixed-point / slit-light ratio of the medians.
SPEED_TARGETS = {
    ("semi-transparent", "perpendicular to Z"): 10.0,
    ("semi-transparent", "oblique"): 3.0,
    ("opaque", "perpendicular to Z"): 3.0,
    ("opaque", "oblique"): 1.5,
}
#: Required speed-up of the slit-light mapper at 2 threads over 1 thread.
THREAD_TARGET = 1.8
THREAD_TARGET_AT = 2


def parse_size(text):
    """'512' or '640x480' -> (width, height)."""
    part = text.strip().lower()
    w, _, h = part.partition("x")
    try:
        w = int(w)
        h = int(h) if h else w
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad image size: {text}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"bad image size: {text}")
    return (w, h)


def parse_numbers(text):
    """'0:10:2' (start:stop:step, stop included) or '0,15,30' -> list of floats."""
    text = text.strip()
    if ":" in text:
        try:
            parts = [float(p) for p in text.split(":")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad range: {text}") from None
        if len(parts) != 3 or parts[2] <= 0:
            raise argparse.ArgumentTypeError("a range is START:STOP:STEP with STEP > 0")
        start, stop, step = parts
        out, a = [], start
        while a <= stop + 1e-9:
            out.append(round(a, 6))
            a += step
    else:
        try:
            out = [float(p) for p in text.split(",") if p.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad list: {text}") from None
    if not out:
        raise argparse.ArgumentTypeError("empty list")
    return out


parse_azimuths = parse_numbers


def parse_ints(text):
    """'64,128,256' -> [64, 128, 256] (each >= 1)."""
    try:
        out = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad list of integers: {text}") from None
    if not out or min(out) < 1:
        raise argparse.ArgumentTypeError(f"want positive integers: {text}")
    return out


def parse_choices(text, allowed, what):
    out = []
    for s in text.split(","):
        s = s.strip().lower()
        if s and s not in out:
            out.append(s)
    unknown = [s for s in out if s not in allowed]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown {what}: {', '.join(unknown)} (choose from {', '.join(allowed)})")
    if not out:
        raise argparse.ArgumentTypeError(f"no {what} given")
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


def machine_lines(threads, settings=""):
    """The header lines of a bench run; settings ("...; ") goes before the load average."""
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
        f"threads: {threads if threads > 0 else 'each mapper default'}; {settings}load average at start: {load}",
    ] + busy_note()


def busy_note():
    """[a note that timings are inflated] when the 1-minute load is over half the cores, else []."""
    busy = os.getloadavg()[0]
    usable = usable_cores()
    if busy > 0.5 * usable:
        return [f"note: the machine is busy (1-minute load {busy:.2f} on {usable} cores): "
                "timings are inflated and noisy"]
    return []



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



def usable_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        return os.cpu_count() or 1


def steady(values):
    """The frames after the first (the first includes preprocessing), or all if there is one."""
    return values[1:] if len(values) > 1 else values


def fmt_s(x):
    return "" if x is None else f"{x:.3f}"


def fmt_ratio(x):
    return "" if x is None else f"{x:.3g}"


def met(value, target):
    return "yes" if value >= target else "no"


def md_table(header, rows):
    """Markdown table lines; header is [(title, align)] with align '' or ':'."""
    lines = ["| " + " | ".join(h for h, _ in header) + " |",
             "|" + "|".join("---:" if a == ":" else "---" for _, a in header) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(str(c) for c in r) + " |")
    return lines


class Bench:
    """What the sections share: options, the camera, the volumes, the fixed-point window."""

    def __init__(self, args, log):
        from vtkmodules.vtkRenderingCore import vtkRenderer

        self.args = args
        self.log = log
        self.windows = Windows()
        self.cam_ren = vtkRenderer()  # never rendered: it only owns the shared camera
        self.cam = self.cam_ren.GetActiveCamera()
        self.fp_ren = None
        self.images = {}
        self.notes = []  # printed once, under the header
        self.sections = []  # (title, table lines, notes)
        self.targets = []  # (section, case, measured, target) for the summary

    # --- volumes -----------------------------------------------------------
    def phantom(self, n):
        from slitlight import scenes

        key = ("phantom", n)
        if key not in self.images:
            t0 = time.perf_counter()
            self.images[key] = scenes.phantom((n, n, n), (1.0, 1.0, 1.0))
            self.log(f"  (phantom {n}^3 generated in {time.perf_counter() - t0:.1f} s)")
        return self.images[key]

    def cthead(self):
        """CThead's vtkImageData, or None (with a note) when it is not available or --quick."""
        from slitlight import scenes

        if "cthead" not in self.images:
            image = None
            if self.args.quick:
                self.notes.append("CThead skipped (--quick).")
            else:
                path = scenes.data_file("cthead_256x256x113.mhd")
                if path is None:
                    self.notes.append("CThead skipped: cthead_256x256x113.mhd not found in the shared data "
                                      f"folder ({scenes.DATA_DIR or 'unset'}; set SLITLIGHT_DATA).")
                else:
                    image = scenes.read_volume(path)
            self.images["cthead"] = image
        return self.images["cthead"]

    def scene(self, key):
        """dict(name, image, window, up, cls) for a scene key, or None when it is skipped."""
        from slitlight import scenes

        n = self.args.phantom_size
        if key == "phantom":
            return dict(name=f"phantom {n}^3 soft tissue", image=self.phantom(n),
                        window=scenes.PHANTOM_SOFT_TISSUE, up=(0.0, 0.0, 1.0), cls="semi-transparent")
        image = self.cthead()
        if image is not None:
            d = image.GetDimensions()
            soft = key == "cthead"
            return dict(name=f"CThead {d[0]}x{d[1]}x{d[2]} {'soft tissue' if soft else 'bone'}", image=image,
                        window=scenes.CTHEAD_SOFT_TISSUE if soft else scenes.CTHEAD_BONE,
                        up=(0.0, 0.0, -1.0), cls="semi-transparent" if soft else "opaque")
        if key == "cthead-bone":
            # The opaque class still gets a row: the phantom's bone window stands in.
            return dict(name=f"phantom {n}^3 bone (stand-in for CThead bone)", image=self.phantom(n),
                        window=scenes.PHANTOM_BONE, up=(0.0, 0.0, 1.0), cls="opaque")
        return None

    # --- camera --------------------------------------------------------------
    def look(self, image, azimuth, elevation, up):
        from slitlight import scenes

        scenes.look_at_volume(self.cam_ren, image, azimuth=azimuth, elevation=elevation, up=up)
        if self.fp_ren is not None and self.fp_ren.GetVolumes().GetNumberOfItems():
            self.fp_ren.ResetCameraClippingRange()

    def add(self, title, lines, notes=()):
        self.sections.append((title, lines, list(notes)))
        self.log("")
        self.log(f"## {title}")
        self.log("")
        for line in lines:
            self.log(line)
        if notes:
            self.log("")
            for n in notes:
                self.log(n)
        self.log("")


class Slit:
    """A slit-light mapper in its own headless renderer, on the bench's camera."""

    def __init__(self, bench, image, prop, scattering=None, threads=None, shadows=True):
        from slitlight import scenes
        from slitlight.quality import apply_preset

        w, h = bench.args.size
        self.ren, self.win = scenes.make_renderer(w, h)
        self.vol, self.mapper = scenes.volume_actor(image, prop, scattering)
        apply_preset(self.mapper, bench.args.preset)
        self.mapper.SetShadows(1 if shadows else 0)
        self.mapper.SetNumberOfThreads(bench.args.threads if threads is None else threads)
        self.ren.AddVolume(self.vol)
        self.ren.SetActiveCamera(bench.cam)
        bench.windows.keep.append((self.ren, self.win))
        self.out = None

    def render(self):
        """(seconds, direct) of one RenderToImage()."""
        t0 = time.perf_counter()
        out = self.mapper.RenderToImage(self.ren, self.vol)
        t = time.perf_counter() - t0
        if out is None:
            raise RuntimeError("slit-light RenderToImage failed")
        if self.mapper.GetLastImageSampleDistance() != 1.0:
            raise RuntimeError(f"slit-light rendered with ImageSampleDistance "
                               f"{self.mapper.GetLastImageSampleDistance()} (not a still render)")
        self.out = out
        return t, bool(self.mapper.GetLastRenderWasDirect())

    def rgb(self):
        from slitlight import scenes

        return scenes.to_rgb8(scenes.image_to_numpy(self.out))

    def save(self, path):
        from slitlight import scenes

        scenes.write_png(scenes.image_to_numpy(self.out), path)

    def close(self):
        """Drops the mapper (and its prepared volume); the never-initialized window stays alive."""
        self.ren.RemoveAllViewProps()
        self.vol = self.mapper = self.out = None


class Fixed:
    """vtkFixedPointVolumeRayCastMapper in the bench's one real window, on the bench's camera.

    It gets its own copy of the slit-light mapper's property: rendering makes
    vtkVolumeProperty create a default (constant) gradient opacity, which the
    slit-light mapper would warn about.
    """

    def __init__(self, bench, image, prop):
        from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
        from slitlight import scenes

        w, h = bench.args.size
        self.size = (w, h)
        self.win, self.ren = bench.windows.get(w, h)
        self.ren.RemoveAllViewProps()
        self.ren.SetActiveCamera(bench.cam)
        bench.fp_ren = self.ren
        self.mapper = vtkFixedPointVolumeRayCastMapper()
        if bench.args.threads > 0:
            self.mapper.SetNumberOfThreads(bench.args.threads)
        self.vol, _ = scenes.volume_actor(image, prop, mapper=self.mapper)
        self.ren.AddVolume(self.vol)
        self.still = []  # (ImageSampleDistance, allocated render time) per frame

    def render(self):
        t0 = time.perf_counter()
        self.win.Render()
        t = time.perf_counter() - t0
        self.still.append((self.mapper.GetImageSampleDistance(), self.vol.GetAllocatedRenderTime()))
        return t

    def not_still(self):
        return [s for s in self.still if s[0] != 1.0 or s[1] < 1.0]

    def rgb(self):
        return window_rgb(self.win, *self.size)

    def close(self):
        self.ren.RemoveAllViewProps()
        self.vol = self.mapper = None


def still_note(bench, label, fixed):
    bad = fixed.not_still()
    if bad:
        bench.log(f"  WARNING {label}: fixed-point rendered with ImageSampleDistance/allocated time "
                  f"{bad[0]} on {len(bad)} frames (not still-render settings)")
        return [f"WARNING {label}: {len(bad)} fixed-point frames were not still renders."]
    return []


# --- sections ---------------------------------------------------------------------


def sweep(args):
    """The speed and threads sections' azimuths: the sweep, args.sweeps times over."""
    return list(args.azimuths) * args.sweeps


def sweeps_text(args):
    if args.sweeps == 1:
        return "one sweep"
    return f"the sweep run {args.sweeps} times, medians over all its frames but the first"


def section_speed(b):
    """Slit-light against fixed-point, per scene and orientation."""
    from slitlight import scenes

    args = b.args
    rows, notes, extra = [], [], []
    for key in args.scenes:
        spec = b.scene(key)
        if spec is None:
            continue
        image, up = spec["image"], spec["up"]
        slit = Slit(b, image, scenes.paper_property(spec["window"], shade=True)[0])
        fixed = Fixed(b, image, scenes.paper_property(spec["window"], shade=True)[0])
        for elevation in args.elevations:
            view = "perpendicular to Z" if elevation == 0 else "oblique"
            label = f"{spec['name']}, elevation {elevation:g}"
            sl, rep, fp, direct = [], [], [], []
            for az in sweep(args):
                b.look(image, az, elevation, up)
                t_sl, d = slit.render()
                sl.append(t_sl)
                direct.append(d)
                msg = f"  {label}, azimuth {az:5.1f}: {SLIT} {t_sl:7.3f} s"
                if not d:
                    # The same orientation again: the resliced volume is reused.
                    t_rep, _ = slit.render()
                    rep.append(t_rep)
                    msg += f" (again, reslice reused: {t_rep:7.3f} s)"
                t_fp = fixed.render()
                fp.append(t_fp)
                b.log(msg + f"   {FIXED} {t_fp:7.3f} s")
            notes += still_note(b, label, fixed)
            iou = silhouette_iou(slit.rgb(), fixed.rgb())
            if args.save_images:
                stem = os.path.join(args.save_images, f"{slug(label)}_az{args.azimuths[-1]:g}")
                slit.save(stem + "_slitlight.png")
                save_rgb(fixed.rgb(), stem + "_fixedpoint.png")
            sl_med, fp_med = statistics.median(steady(sl)), statistics.median(steady(fp))
            ratio = fp_med / sl_med
            target = SPEED_TARGETS[(spec["cls"], view)]
            rep_med = statistics.median(steady(rep)) if rep else None
            resliced = sum(1 for d in direct if not d)
            rows.append([spec["name"], spec["cls"], f"{view} (elevation {elevation:g})", fmt_s(sl[0]),
                         fmt_s(sl_med), f"{resliced}/{len(direct)}", fmt_s(rep_med), fmt_s(fp[0]), fmt_s(fp_med),
                         fmt_ratio(ratio), f">= {target:g}", met(ratio, target), f"{iou:.3f}"])
            b.targets.append(("speed", f"{spec['name']}, {view} (elevation {elevation:g})", ratio, target))
            if rep_med is not None:
                extra.append(f"{label}: every frame resliced ({resliced}/{len(direct)}); the reslice costs about "
                             f"{sl_med - rep_med:.3f} s of the {sl_med:.3f} s median frame; re-rendering the same "
                             f"orientation (reslice reused) takes {rep_med:.3f} s: fixed-point / slit-light "
                             f"{fp_med / rep_med:.3g} (the target is judged on the per-frame median, reslice "
                             "included).")
            b.log(f"  {label}: same-view check, non-black pixels agree (IoU) {iou:.3f}; fixed-point "
                  f"ImageSampleDistance {fixed.still[-1][0]:g}, allocated render time {fixed.still[-1][1]:g} s")
        slit.close()
        fixed.close()
        gc.collect()
    if not rows:
        b.add("speed: slit-light vs fixed-point", ["(no scene)"])
        return
    header = [("scene", ""), ("class", ""), ("view", ""), ("slit-light first frame (s)", ":"),
              ("slit-light median (s/frame)", ":"), ("frames resliced", ":"),
              ("slit-light again, reslice reused (s/frame)", ":"), ("fixed-point first frame (s)", ":"),
              ("fixed-point median (s/frame)", ":"), ("fixed-point / slit-light", ":"), ("target", ":"),
              ("met", ""), ("same-view IoU", ":")]
    notes = [
        f"Image {args.size[0]}x{args.size[1]}, azimuths {fmt_list(args.azimuths)} degrees about the slice axis "
        f"({sweeps_text(args)}); "
        f"slit-light preset {args.preset}, shadows and shading on, headlight; fixed-point shading on, "
        "ImageSampleDistance 1, SampleDistance 1 (still renders). Medians leave out the first frame of each "
        "orientation (the first at elevation 0 includes both mappers' preprocessing; at other elevations the "
        "slit-light first frame includes the first reslice).",
        "At elevation 0 the slit-light mapper renders straight from the slices. At any other elevation a change "
        "of azimuth is a new orientation: with ResliceObliqueViews on it reslices the volume (vtkImageReslice) "
        "on every frame of the sweep and the median includes the reslice (\"again, reslice reused\" renders the "
        "same orientation a second time: what a transfer function or light edit costs); the presets turn it "
        "off and sample the tilted planes in place (\"frames resliced\" 0).",
    ] + extra + notes
    b.add("speed: slit-light vs fixed-point", md_table(header, rows), notes)


def section_threads(b):
    """The slit-light mapper at 1 and N threads, interleaved."""
    from slitlight import scenes

    args = b.args
    counts = args.thread_counts
    spec = b.scene("phantom")
    image, up = spec["image"], spec["up"]
    prop, _ = scenes.paper_property(spec["window"], shade=True)
    runs = [(n, Slit(b, image, prop, threads=n)) for n in counts]
    rows, notes = [], []
    load = os.getloadavg()[0]
    if load > 0.5 * usable_cores():
        notes.append(f"The 1-minute load was {load:.2f} on {usable_cores()} cores when this section started: the "
                     "extra threads competed with other processes, so the speed-up is understated.")
    for elevation in args.elevations:
        times = {n: [] for n in counts}
        for az in sweep(args):
            b.look(image, az, elevation, up)
            msg = []
            for n, s in runs:
                t, _ = s.render()
                times[n].append(t)
                msg.append(f"{n} thread{'s' if n > 1 else ''} {t:7.3f} s")
            b.log(f"  threads, {spec['name']}, elevation {elevation:g}, azimuth {az:5.1f}: " + "   ".join(msg))
        base = statistics.median(steady(times[counts[0]])) if counts[0] == 1 else None
        for n in counts:
            med = statistics.median(steady(times[n]))
            speedup = base / med if base else None
            target = THREAD_TARGET if n == THREAD_TARGET_AT and base else None
            rows.append([spec["name"], f"{elevation:g}", n, fmt_s(times[n][0]), fmt_s(med), fmt_ratio(speedup),
                         f">= {target:g}" if target else "", met(speedup, target) if target else ""])
            if target:
                b.targets.append(("threads", f"{spec['name']}, elevation {elevation:g}, {n} vs 1 thread",
                                  speedup, target))
    for _, s in runs:
        s.close()
    gc.collect()
    if THREAD_TARGET_AT not in counts or 1 not in counts:
        notes.append(f"The target (>= {THREAD_TARGET:g}x at {THREAD_TARGET_AT} threads over 1) needs thread "
                     f"counts 1 and {THREAD_TARGET_AT} (this machine has {usable_cores()} usable cores).")
    notes.insert(0, f"SetNumberOfThreads(n) on one mapper per count, frames interleaved; image "
                    f"{args.size[0]}x{args.size[1]}, azimuths {fmt_list(args.azimuths)} ({sweeps_text(args)}), "
                    f"preset {args.preset}, shadows and shading on. At elevations other than 0 the presets sample "
                    "the tilted planes in place (with ResliceObliqueViews on, every frame would include the "
                    "threaded reslice).")
    header = [("scene", ""), ("elevation", ":"), ("threads", ":"), ("first frame (s)", ":"),
              ("median (s/frame)", ":"), ("speed-up vs 1 thread", ":"), ("target", ":"), ("met", "")]
    b.add("threads: slit-light thread scaling", md_table(header, rows), notes)


def section_voxels(b):
    """Seconds per frame and per voxel against the phantom's voxel count."""
    from slitlight import scenes

    args = b.args
    rows, notes = [], []
    prev = None
    for n in args.voxel_sizes:
        image = b.phantom(n)
        voxels = n ** 3
        slit = Slit(b, image, scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, shade=True)[0])
        fixed = (Fixed(b, image, scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, shade=True)[0])
                 if args.voxels_fixed_point else None)
        sl, fp = [], []
        for az in args.azimuths:
            b.look(image, az, 0.0, (0.0, 0.0, 1.0))
            t, _ = slit.render()
            sl.append(t)
            msg = f"  voxels, phantom {n}^3, azimuth {az:5.1f}: {SLIT} {t:7.3f} s"
            if fixed:
                fp.append(fixed.render())
                msg += f"   {FIXED} {fp[-1]:7.3f} s"
            b.log(msg)
        sl_med = statistics.median(steady(sl))
        growth = (sl_med / prev[1]) / (voxels / prev[0]) if prev else None
        prev = (voxels, sl_med)
        row = [f"{n}^3", f"{voxels:,}", fmt_s(sl[0]), fmt_s(sl_med), f"{sl_med / voxels:.3g}", fmt_ratio(growth)]
        if fixed:
            notes += still_note(b, f"phantom {n}^3", fixed)
            fp_med = statistics.median(steady(fp))
            row += [fmt_s(fp[0]), fmt_s(fp_med), f"{fp_med / voxels:.3g}", fmt_ratio(fp_med / sl_med)]
            fixed.close()
        rows.append(row)
        slit.close()
        del b.images[("phantom", n)]
        image = None
        gc.collect()
    header = [("phantom", ""), ("voxels", ":"), ("slit-light first frame (s)", ":"),
              ("slit-light median (s/frame)", ":"), ("slit-light s/voxel", ":"),
              ("growth vs previous size (time ratio / voxel ratio)", ":")]
    if args.voxels_fixed_point:
        header += [("fixed-point first frame (s)", ":"), ("fixed-point median (s/frame)", ":"),
                   ("fixed-point s/voxel", ":"), ("fixed-point / slit-light", ":")]
    notes.insert(0, f"Phantom n^3, spacing 1, PHANTOM_SOFT_TISSUE, elevation 0, image {args.size[0]}x{args.size[1]} "
                    f"(the volume fills the same share of it at every size), azimuths {fmt_list(args.azimuths)}, "
                    f"preset {args.preset}. Growth 1 means time proportional to the voxel count; the first frame "
                    "includes the preprocessing (normalization and gradients).")
    b.add("voxels: cost against voxel count", md_table(header, rows), notes)


def section_terms(b):
    """What each term of the model costs, slit-light only, relative to the base."""
    import numpy as np
    from slitlight import scenes

    args = b.args
    spec = b.scene(args.terms_scene)
    if spec is None:
        spec = b.scene("phantom")
    image, up, window = spec["image"], spec["up"], spec["window"]
    # The positional light: in front of the volume, up and to the right of the camera at azimuth 0.
    b.look(image, 0.0, 0.0, up)
    fp_, pos = np.array(b.cam.GetFocalPoint()), np.array(b.cam.GetPosition())
    dop = (fp_ - pos) / np.linalg.norm(fp_ - pos)
    right = np.cross(dop, b.cam.GetViewUp())
    bounds = image.GetBounds()
    r = 0.6 * max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    light_pos = tuple(fp_ - 1.2 * r * dop + 0.8 * r * right)
    side = (1.0, 0.3, 0.0)
    variants = [
        ("base", "shadows on, diffuse 0.8 + specular 0.3, headlight, default f_s (opacity x colour), linear", {}),
        ("shadows", "off", dict(shadows=False)),
        ("shading", "off (Shade 0)", dict(shade=False)),
        ("shading", "diffuse only (Specular 0)", dict(specular=0.0)),
        ("light", "positional, in front, up and to the right", dict(position=light_pos)),
        ("light", f"directional side light, along {side}", dict(direction=side)),
        ("scattering", "explicit f_s = 0.06 (ScatteringFunction)", dict(scattering=0.06)),
        ("interpolation", "nearest", dict(nearest=True)),
    ]
    runs = []
    for term, setting, opt in variants:
        prop, fs = scenes.paper_property(window, scattering=opt.get("scattering"), shade=opt.get("shade", True))
        if "specular" in opt:
            prop.SetSpecular(opt["specular"])
        if opt.get("nearest"):
            prop.SetInterpolationTypeToNearest()
        s = Slit(b, image, prop, scattering=fs, shadows=opt.get("shadows", True))
        if "position" in opt:
            scenes.add_light(s.ren, position=opt["position"])
        if "direction" in opt:
            scenes.add_light(s.ren, direction=opt["direction"])
        runs.append((term, setting, s, []))
    for az in args.azimuths:
        b.look(image, az, 0.0, up)
        for term, setting, s, times in runs:
            times.append(s.render()[0])
        b.log(f"  terms, {spec['name']}, azimuth {az:5.1f}: "
              + "  ".join(f"{i}:{times[-1]:.3f}" for i, (_, _, _, times) in enumerate(runs)))
    base = statistics.median(steady(runs[0][3]))
    rows = []
    for term, setting, s, times in runs:
        med = statistics.median(steady(times))
        rows.append([term, setting, fmt_s(times[0]), fmt_s(med), f"{med / base:.3g}"])
        s.close()
    gc.collect()
    header = [("term", ""), ("setting (the rest as the base)", ""), ("first frame (s)", ":"),
              ("median (s/frame)", ":"), ("x base", ":")]
    notes = [f"{spec['name']}, elevation 0, image {args.size[0]}x{args.size[1]}, azimuths {fmt_list(args.azimuths)}, "
             f"preset {args.preset}; one mapper per row, frames interleaved row by row. The positional light is at "
             f"({', '.join(f'{x:.0f}' for x in light_pos)}) in world coordinates (a slit through that point); the "
             "directional light travels along the given direction (projected onto the slice planes)."]
    b.add("terms: cost of each term (slit-light)", md_table(header, rows), notes)


def fmt_list(values):
    return ", ".join(f"{v:g}" for v in values)


def summary(b):
    rows = [[sec, case, fmt_ratio(value), f">= {target:g}", met(value, target)]
            for sec, case, value, target in b.targets]
    if not rows:
        return
    header = [("section", ""), ("case", ""), ("measured", ":"), ("target", ":"), ("met", "")]
    n_met = sum(1 for _, _, v, t in b.targets if v >= t)
    notes = [f"{n_met} of {len(rows)} targets met."]
    if b.args.quick:
        notes.append("--quick: tiny volumes and images, so the ratios say nothing about the targets.")
    b.add("targets", md_table(header, rows), notes)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="tiny run for CI: 64^3 phantom (voxels 16,32,48), 128x128, azimuths 0,2, CThead skipped")
    p.add_argument("--sections", default=",".join(SECTIONS),
                   type=lambda t: parse_choices(t, SECTIONS, "section"),
                   help=f"comma-separated subset of {','.join(SECTIONS)} (default all)")
    p.add_argument("--preset", default="balanced", type=lambda t: parse_choices(t, PRESETS, "preset")[0],
                   help="slit-light preset: fast, balanced, accurate or reference (default balanced)")
    p.add_argument("--size", type=parse_size, default=None, help="image size, N or WxH (default 512; --quick 128)")
    p.add_argument("--azimuths", type=parse_numbers, default=None,
                   help="degrees about the slice axis, START:STOP:STEP (stop included) or a list "
                        "(default 0:10:2; --quick 0,2)")
    p.add_argument("--sweeps", type=int, default=None,
                   help="times the azimuth sweep is run in the speed and threads sections, for steadier medians "
                        "on a noisy machine (default 3; --quick 1)")
    p.add_argument("--elevations", type=parse_numbers, default=parse_numbers("0,30"),
                   help="camera elevations in degrees for speed and threads (default 0,30; 0 = no resampling)")
    p.add_argument("--threads", type=int, default=0,
                   help="threads for both mappers outside the threads section (0: each mapper's default, all cores)")
    p.add_argument("--thread-counts", type=parse_ints, default=None,
                   help="slit-light thread counts of the threads section (default 1,<usable cores>)")
    p.add_argument("--scenes", default=",".join(SCENES), type=lambda t: parse_choices(t, SCENES, "scene"),
                   help="speed section scenes, a subset of phantom,cthead,cthead-bone (default all)")
    p.add_argument("--phantom-size", type=int, default=None,
                   help="phantom edge in voxels for speed, threads and terms (default 256; --quick 64)")
    p.add_argument("--voxel-sizes", type=parse_ints, default=None,
                   help="phantom edges of the voxels section (default 64,128,256,512; --quick 16,32,48)")
    p.add_argument("--no-voxels-fixed-point", dest="voxels_fixed_point", action="store_false",
                   help="leave the fixed-point mapper out of the voxels section")
    p.add_argument("--terms-scene", default="phantom", type=lambda t: parse_choices(t, SCENES, "scene")[0],
                   help="scene of the terms section (default phantom)")
    p.add_argument("--output", metavar="FILE.md", help="also write the header lines and tables as Markdown")
    p.add_argument("--save-images", metavar="DIR", help="write both mappers' last frames of the speed section as PNG")
    args = p.parse_args(argv)
    if args.size is None:
        args.size = (128, 128) if args.quick else (512, 512)
    if args.azimuths is None:
        args.azimuths = [0.0, 2.0] if args.quick else parse_numbers("0:10:2")
    if args.sweeps is None:
        args.sweeps = 1 if args.quick else 3
    if args.sweeps < 1:
        p.error("--sweeps must be >= 1")
    if args.phantom_size is None:
        args.phantom_size = 64 if args.quick else 256
    if args.voxel_sizes is None:
        args.voxel_sizes = [16, 32, 48] if args.quick else [64, 128, 256, 512]
    if args.thread_counts is None:
        args.thread_counts = sorted({1, usable_cores()})
    if args.threads < 0:
        p.error("--threads must be >= 0")
    if args.save_images:
        os.makedirs(args.save_images, exist_ok=True)
    needs_window = "speed" in args.sections or ("voxels" in args.sections and args.voxels_fixed_point)
    if needs_window and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        print("bench: no DISPLAY: the fixed-point mapper needs a real render window; run under\n"
              '  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" /usr/bin/python3 bench/bench.py ...\n'
              "(or choose --sections threads,terms, which are slit-light only)", file=sys.stderr)
        return 2

    def log(line):
        print(line, flush=True)

    head = machine_lines(args.threads, f"slit-light preset {args.preset}; sections {','.join(args.sections)}; ")
    for line in head:
        log(line)
    log("")

    # Import the slit-light package before the fixed-point window exists: imported
    # after it, the window was seen never to be cleared between frames (each
    # frame drawn over the last, which the same-view check caught).
    from slitlight import scenes  # noqa: F401

    b = Bench(args, log)
    if needs_window:
        b.windows.get(*args.size)  # the one fixed-point window, created before any timing
    run = {"speed": section_speed, "threads": section_threads, "voxels": section_voxels, "terms": section_terms}
    t0 = time.perf_counter()
    for name in SECTIONS:
        if name in args.sections:
            run[name](b)
    summary(b)
    footer = [
        "Seconds are wall clock: slit-light around RenderToImage() (headless, no display), fixed-point "
        "around renWin.Render() (ray casting, texture display and buffer swap).",
        f"bench time {time.perf_counter() - t0:.0f} s; load average at end: "
        f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}",
    ]
    for note in b.notes:
        log(f"note: {note}")
    for line in footer:
        log(line)
    if args.output:
        with open(args.output, "w") as f:
            f.write("# Slit-light speed targets\n\n")
            f.write("".join(f"- {line}\n" for line in head))
            f.write("".join(f"- note: {n}\n" for n in b.notes))
            for title, lines, notes in b.sections:
                f.write(f"\n## {title}\n\n" + "\n".join(lines) + "\n")
                if notes:
                    f.write("\n" + "\n\n".join(notes) + "\n")
            f.write("\n" + "\n\n".join(footer) + "\n")
        log(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
