#!/usr/bin/python3
"""Time and error of every knob of vtkSlitLightVolumeMapper against a converged reference.

For each scene it renders the REFERENCE preset, checks that it has
converged (halving its step again changes the image by less than 1/4096 of
full scale, RMS), then renders each knob's settings one at a time on top of
the Balanced preset and each preset, and prints seconds per frame (median
of the mapper's own timer) and the error against the reference in 8-bit
display terms (slitlight.quality.image_error). It also measures the
convergence order of the sample distance, and with --fixed-point (needs an
X display) the error of vtkFixedPointVolumeRayCastMapper against the same
reference in a scene both models share (no shadows, no scattering).

  PYTHONPATH=build/lib/python3/dist-packages \\
    xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \\
    /usr/bin/python3 bench/accuracy.py --fixed-point --output docs/accuracy-table.md --plot docs/images/pareto.png
"""
import argparse
import math
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from bench import machine_lines  # noqa: E402  (the same header lines as bench.py)


def scene_list(args):
    """[(name, image, window, up, light)], light: None (headlight) or 'positional'."""
    from slitlight import scenes

    out = []
    n = args.phantom_size
    if "cthead" in args.scenes:
        path = scenes.data_file("cthead_256x256x113.mhd")
        if path is None:
            print(f"note: CThead skipped: cthead_256x256x113.mhd not found in {scenes.DATA_DIR or 'unset'}")
        else:
            image = scenes.read_volume(path)
            d = image.GetDimensions()
            out.append((f"CThead {d[0]}x{d[1]}x{d[2]}", image, scenes.CTHEAD_SOFT_TISSUE, (0, 0, -1), None))
            if "light" in args.scenes:
                out.append((f"CThead {d[0]}x{d[1]}x{d[2]} positional light", image,
                            scenes.CTHEAD_SOFT_TISSUE, (0, 0, -1), "positional"))
    if "phantom" in args.scenes:
        image = scenes.phantom((n, n, n), (1.0, 1.0, 1.0))
        out.append((f"phantom {n}^3", image, scenes.PHANTOM_SOFT_TISSUE, (0, 0, 1), None))
    return out


class Scene:
    """One volume, property, camera and light; renders with given mapper settings."""

    def __init__(self, image, window, up, light, size, azimuth, threads, shadows=True, scattering=True):
        from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
        from slitlight import scenes

        self.prop, _ = scenes.paper_property(window, shade=True)
        self.ren, self.win = scenes.make_renderer(size, size)
        self.vol, self.mapper = scenes.volume_actor(image, self.prop)
        self.ren.AddVolume(self.vol)
        scenes.look_at_volume(self.ren, image, azimuth=azimuth, up=up)
        if light == "positional":
            # Up and to the right of the camera, near the volume: shadows fall on the face.
            cam = self.ren.GetActiveCamera()
            fp, pos = cam.GetFocalPoint(), cam.GetPosition()
            right = [0.0, 0.0, 0.0]
            import numpy as np

            dop = np.subtract(fp, pos) / np.linalg.norm(np.subtract(fp, pos))
            right = np.cross(dop, cam.GetViewUp())
            r = 0.6 * max(np.subtract(image.GetBounds()[1::2], image.GetBounds()[0::2]))
            scenes.add_light(self.ren, position=tuple(np.add(fp, -1.2 * r * dop + 0.8 * r * right)))
        self.shadows = shadows
        self.scattering = None
        if not scattering:
            self.scattering = vtkPiecewiseFunction()  # f_s = 0 everywhere
            self.scattering.AddPoint(window[0], 0.0)
            self.scattering.AddPoint(window[1], 0.0)
        self.threads = threads

    def render(self, preset, settings=(), frames=3):
        """(float RGBA image, median seconds) with preset then settings [(method, value)]."""
        from slitlight import scenes

        m = self.mapper
        m.SetPreset(preset)
        m.SetShadows(1 if self.shadows else 0)
        m.SetScatteringFunction(self.scattering)
        m.SetNumberOfThreads(self.threads)
        m.SetAutoAdjustSampleDistances(0)
        self.prop.SetInterpolationTypeToLinear()
        for method, value in settings:
            if method == "interpolation":
                self.prop.SetInterpolationType(value)
            elif method == "SetImageSampleDistance":
                m.SetImageSampleDistance(value)
                m.SetMinimumImageSampleDistance(value)
            else:
                getattr(m, method)(value)
        out = m.RenderToImage(self.ren, self.vol)  # warm-up: tables, gradients, reslice
        times = []
        for _ in range(frames):
            t0 = time.perf_counter()
            out = m.RenderToImage(self.ren, self.vol)
            times.append(time.perf_counter() - t0)
        return scenes.image_to_numpy(out), statistics.median(times)


PRESET_NAMES = ["fast", "balanced", "accurate", "reference"]


def knobs(light):
    """[(knob, [(label, settings)])], each applied on top of Balanced."""
    pixels = ("SetPlaneSampling", 0)
    out = [
        ("samples per voxel (view step = voxel / n)",
         [(f"{n:g}", [("SetSamplesPerVoxel", n)]) for n in (0.5, 1, 2, 4)]),
        ("image sample distance (pixel planes)",
         [(f"{d:g}", [pixels, ("SetImageSampleDistance", d)]) for d in (4, 2, 1)]),
        ("plane sampling", [("slices", [("SetPlaneSampling", 1)]), ("pixels", [pixels])]),
        ("interpolation", [("nearest", [("interpolation", 0)]), ("linear", [("interpolation", 1)])]),
        ("termination threshold",
         [(f"{t:g}", [("SetTerminationThreshold", t)]) for t in (0.1, 0.02, 0.005, 0.002, 0.0005, 0.0)]),
        ("look-up table size", [(f"{n}", [("SetLookupTableSize", n)]) for n in (256, 1024, 4096, 16384, 65536)]),
        ("gradient estimator", [("central", [("SetGradientEstimator", 0)]), ("Sobel", [("SetGradientEstimator", 1)])]),
        ("precision", [("float", [("SetDoublePrecision", 0)]), ("double", [("SetDoublePrecision", 1)])]),
    ]
    if light:
        out.insert(5, ("light-ray spacing (columns)",
                       [(f"{s:g}", [("SetLightRaySpacing", s)]) for s in (4, 2, 1, 0.5, 0.25)]))
    return out


def fmt_err(e):
    return f"{e['rms']:.2e} | {e['max']:.3f} | {100 * e['over1']:.2f}% | {100 * e['over4']:.2f}%"


HEAD = "| scene | knob | setting | s/frame | RMS | max | > 1/255 | > 4/255 |"
RULE = "|---|---|---|---:|---:|---:|---:|---:|"


def fixed_point_error(image, window, up, size, azimuth, threads, ref_slit, log):
    """Error of vtkFixedPointVolumeRayCastMapper (shadows and scattering off in both models)."""
    import numpy as np
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
    from bench import window_rgb
    from slitlight import scenes

    win = vtkRenderWindow()
    win.SetSize(size, size)
    win.SetMultiSamples(0)
    ren = vtkRenderer()
    win.AddRenderer(ren)
    win.SetDesiredUpdateRate(0.0001)
    prop, _ = scenes.paper_property(window, shade=True)
    fp = vtkFixedPointVolumeRayCastMapper()
    if threads > 0:
        fp.SetNumberOfThreads(threads)
    vol, _ = scenes.volume_actor(image, prop, mapper=fp)
    ren.AddVolume(vol)
    scenes.look_at_volume(ren, image, azimuth=azimuth, up=up)
    win.Render()
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        win.Render()
        times.append(time.perf_counter() - t0)
    rgb = window_rgb(win, size, size).astype(np.float64) / 255.0
    _keep.append((win, ren, vol))  # windows live to the end of the process
    return rgb, statistics.median(times)


_keep = []


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="tiny run for CI: 48^3 phantom, 96x96, no CThead")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--azimuth", type=float, default=10.0)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--scenes", default="cthead,light,phantom",
                   help="subset of cthead,light (CThead with a positional light),phantom")
    p.add_argument("--phantom-size", type=int, default=256)
    p.add_argument("--fixed-point", action="store_true",
                   help="also measure vtkFixedPointVolumeRayCastMapper's error (needs an X display)")
    p.add_argument("--output", metavar="FILE.md")
    p.add_argument("--plot", metavar="FILE.png", help="time against RMS error of every setting")
    args = p.parse_args(argv)
    args.scenes = {s.strip() for s in args.scenes.split(",") if s.strip()}
    if args.quick:
        args.size, args.phantom_size, args.scenes = 96, 48, {"phantom"}

    from slitlight.quality import image_error

    lines = machine_lines(args.threads, "scenes " + ",".join(sorted(args.scenes)) + "; ") + [f"image {args.size}x{args.size}, azimuth {args.azimuth:g} degrees", ""]
    for line in lines:
        print(line, flush=True)
    table = [HEAD, RULE]
    points = []  # (scene, label, seconds, rms, kind)
    notes = []
    for name, image, window, up, light in scene_list(args):
        sc = Scene(image, window, up, light, args.size, args.azimuth, args.threads)
        ref, t_ref = sc.render(3, frames=1)
        sc.mapper.SetPreset(3)
        spv = sc.mapper.GetSamplesPerVoxel()
        finer, _ = sc.render(3, [("SetSamplesPerVoxel", 2 * spv)], frames=1)
        conv = image_error(finer, ref)
        note = (f"{name}: reference {t_ref:.2f} s/frame; halving its step ({2 * spv:g} samples per voxel) changes it by "
                f"RMS {conv['rms']:.2e} (limit {1 / 4096:.2e}), max {conv['max']:.3f}")
        notes.append(note)
        print(note, flush=True)

        def row(knob, label, img, secs, kind="knob"):
            e = image_error(img, ref)
            table.append(f"| {name} | {knob} | {label} | {secs:.3f} | {fmt_err(e)} |")
            points.append((name, f"{knob}: {label}", secs, e["rms"], kind))
            print(table[-1], flush=True)
            return e

        for preset in range(3):
            img, secs = sc.render(preset)
            row("preset", PRESET_NAMES[preset], img, secs, "preset")
        for knob, settings in knobs(light):
            for label, s in settings:
                img, secs = sc.render(1, s)
                row(knob, label, img, secs)

        # Convergence order of the sample distance, everything else as the reference.
        errs = []
        for n in (0.5, 1.0, 2.0, 4.0):
            img, _ = sc.render(3, [("SetSamplesPerVoxel", n)], frames=1)
            errs.append((1.0 / n, image_error(img, ref)["rms"]))
        slopes = [math.log(errs[i][1] / errs[i + 1][1]) / math.log(errs[i][0] / errs[i + 1][0])
                  for i in range(len(errs) - 1) if errs[i + 1][1] > 0 and errs[i][1] > 0]
        note = (f"{name}: sample distance (voxels) -> RMS error, other settings as the reference: "
                + ", ".join(f"{h:g}: {e:.2e}" for h, e in errs)
                + "; observed order " + ", ".join(f"{s:.2f}" for s in slopes))
        notes.append(note)
        print(note, flush=True)

        if args.fixed_point and light is None:
            if not os.environ.get("DISPLAY"):
                notes.append("fixed-point comparison skipped: no DISPLAY")
                continue
            plain = Scene(image, window, up, light, args.size, args.azimuth, args.threads,
                          shadows=False, scattering=False)
            pref, _ = plain.render(3, frames=1)
            bal, t_bal = plain.render(1)
            fp, t_fp = fixed_point_error(image, window, up, args.size, args.azimuth, args.threads, pref, print)
            e_bal, e_fp = image_error(bal, pref), image_error(fp, pref)
            for label, e, secs in (("slit-light balanced", e_bal, t_bal), ("fixed-point", e_fp, t_fp)):
                table.append(f"| {name}, no shadows, no scattering | mapper | {label} | {secs:.3f} | {fmt_err(e)} |")
                print(table[-1], flush=True)
            note = (f"{name}: with shadows and scattering off, Balanced's RMS error {e_bal['rms']:.2e} vs "
                    f"the fixed-point mapper's {e_fp['rms']:.2e} against the same reference "
                    f"({'no worse' if e_bal['rms'] <= e_fp['rms'] else 'WORSE'})")
            notes.append(note)
            print(note, flush=True)

    print()
    for line in table:
        print(line)
    for n in notes:
        print("- " + n)
    if args.output:
        with open(args.output, "w") as f:
            f.write("".join(f"- {line}\n" for line in lines if line))
            f.write("\n" + "\n".join(table) + "\n\n" + "".join(f"- {n}\n" for n in notes))
        print(f"wrote {args.output}")
    if args.plot:
        plot(points, args.plot)
        print(f"wrote {args.plot}")
    return 0


def pareto(pts):
    """The settings no other setting beats in both time and error."""
    front = []
    for p in sorted(pts, key=lambda q: (q[2], q[3])):
        if not front or p[3] < front[-1][3]:
            front.append(p)
    return front


def plot(points, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = sorted({p[0] for p in points})
    fig, axes = plt.subplots(1, len(names), figsize=(6 * len(names), 5), squeeze=False)
    for ax, name in zip(axes[0], names):
        pts = [p for p in points if p[0] == name]
        for kind, marker, colour in (("knob", "o", "tab:blue"), ("preset", "*", "tab:red")):
            sel = [p for p in pts if p[4] == kind]
            ax.scatter([p[2] for p in sel], [max(p[3], 1e-6) for p in sel], marker=marker, c=colour,
                       s=120 if kind == "preset" else 25, label=kind + "s", zorder=3)
        for p in pts:
            if p[4] == "preset":
                ax.annotate(p[1].split(": ")[1], (p[2], max(p[3], 1e-6)), textcoords="offset points",
                            xytext=(5, 5), fontsize=9)
        front = pareto(pts)
        ax.plot([p[2] for p in front], [max(p[3], 1e-6) for p in front], "k--", lw=1, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("seconds per frame")
        ax.set_ylabel("RMS error against the reference (full scale 1)")
        ax.set_title(name)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


if __name__ == "__main__":
    sys.exit(main())
