"""The command line: ``python3 -m slitlight render [INPUT] -o OUT.png``.

Renders a volume (a MetaImage or NIfTI file, a DICOM folder, or the embedded
head phantom when no INPUT is given) with vtkSlitLightVolumeMapper's
RenderToImage, without any window, and writes an 8-bit PNG.

Every failure is one line on stderr starting with ``slitlight: error:`` and
a non-zero exit status; VTK's own messages are caught and never printed as
they are.
"""
import argparse
import re
import math
import os
import sys
import warnings

from .progress import progress_bar
from .quality import PRESETS, apply_preset
from .reading import VolumeWarning, best_error, caught_messages, not_regular, warnings_of

PROG = "slitlight"

#: No scattering function by default: VTK's shading (the paper's constant
#: f_s is --scattering C; 0.05 lights the phantom without saturating it).
DEFAULT_SCATTERING = None
#: The default light travels this many degrees off the view direction,
#: towards the viewer's right (it comes from the front left), in the slice
#: planes: the phantom's nose casts its shadow on the right cheek.
DEFAULT_LIGHT_DEGREES = 45.0
#: Samples per voxel along the view rays unless --preset or --sample-distance
#: is given: at one, a surface sharp compared with a step is drawn with rings
#: under a side light (docs/model.md, "Not yet"); at four they are gone
#: (high-pass 0.2-0.3 grey levels from the reference on the default scene).
DEFAULT_SAMPLES_PER_VOXEL = 4.0


class CliError(Exception):
    """A failure to report as one ``slitlight: error:`` line."""


# ---------------------------------------------------------------------------
# Options


def _on_off(text):
    value = text.strip().lower()
    if value in ("on", "yes", "true", "1"):
        return True
    if value in ("off", "no", "false", "0"):
        return False
    raise argparse.ArgumentTypeError(f"expected on or off, not {text!r}")


def _finite(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _unit_interval(text):
    value = _finite(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be between 0 and 1, not {text}")
    return value


def _non_negative(text):
    value = _finite(text)
    if value < 0.0:
        raise argparse.ArgumentTypeError(f"must not be negative, not {text}")
    return value


def _positive(text):
    value = _finite(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"must be positive, not {text}")
    return value


def _whole_number(lo, hi, what):
    """An argparse type: an integer in [lo, hi]; `what` says what the range is."""

    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{what} run from {lo} to {hi}, not {text}")
        return value

    return parse


_pixels = _whole_number(1, 16384, "image sizes (pixels)")
_threads = _whole_number(0, 1024, "threads (0: automatic)")


def _sign(text):
    if text.strip() in ("1", "+1", "+"):
        return 1
    if text.strip() in ("-1", "-"):
        return -1
    raise argparse.ArgumentTypeError(f"expected +1 or -1, not {text!r}")


class ArgumentParser(argparse.ArgumentParser):
    """argparse, with its errors as one ``slitlight: error:`` line (exit status 2),
    and negative numbers in any notation (-1e3, -inf) taken as values, not options."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # (argparse's own pattern knows -12 and -1.5 only)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.I)

    def error(self, message):
        self.exit(2, f"{PROG}: error: {one_line(message)} (see {self.prog} --help)\n")


def build_parser():
    parser = ArgumentParser(
        prog=PROG, description="Slit-light volume rendering (Li, Xie and Attikiouzel, ICIP 1994).")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    commands.required = True
    render = commands.add_parser(
        "render", help="render a volume to a PNG",
        description="Renders a volume to a PNG without opening a window. Without INPUT the "
        "embedded head phantom is rendered.")
    render.add_argument("input", nargs="?", metavar="INPUT",
                        help="a MetaImage file (.mhd/.mha), a NIfTI file (.nii/.nii.gz) or a DICOM "
                        "folder (default: the embedded head phantom)")
    render.add_argument("-o", "--output", required=True, metavar="OUT.png", help="the PNG to write")
    render.add_argument("--size", nargs=2, type=_pixels, default=(512, 512), metavar=("W", "H"),
                        help="image size in pixels (default 512 512)")
    render.add_argument("--azimuth", type=_finite, default=0.0, metavar="DEG",
                        help="turn the view about the slice axis (default 0: the face)")
    render.add_argument("--elevation", type=_finite, default=0.0, metavar="DEG",
                        help="tilt the view out of the slice planes; the volume is resliced (default 0)")
    render.add_argument("--up-z-sign", type=_sign, default=1, metavar="{+1,-1}",
                        help="view-up along +z or -z (default +1; CThead and headsq have the top of "
                        "the skull at z = 0, so -1 shows them upright)")
    light = render.add_mutually_exclusive_group()
    light.add_argument("--light-position", nargs=3, type=_finite, metavar=("X", "Y", "Z"),
                       help="a positional light (a slit through this world point)")
    light.add_argument("--light-direction", nargs=3, type=_finite, metavar=("X", "Y", "Z"),
                       help="a directional light travelling along this world vector (default: "
                       f"{DEFAULT_LIGHT_DEGREES:g} degrees off the view direction, from the front left)")
    render.add_argument("--light-intensity", type=_non_negative, default=1.0, metavar="I",
                        help="intensity of the light (default 1)")
    render.add_argument("--absorption", choices=("linear",), default="linear",
                        help="absorption function f_a: linear, f_a(d) = d over the window (default)")
    render.add_argument("--scattering", type=_unit_interval, default=DEFAULT_SCATTERING, metavar="C",
                        help="the paper's constant scattering function f_s = C in [0, 1] "
                             "(default: none, VTK's shading)")
    render.add_argument("--window", nargs=2, type=_finite, metavar=("LO", "HI"),
                        help="density window in scalar units (default: soft tissue for the phantom, "
                        "the scalar range for a file)")
    render.add_argument("--component", type=_whole_number(0, 1023, "components"), default=None, metavar="K",
                        help="the component to render of a file with several per voxel (required then)")
    render.add_argument("--unit-distance", type=_positive, default=None, metavar="D",
                        help="the world distance the absorption is per (ScalarOpacityUnitDistance; "
                        "default 1, VTK's)")
    render.add_argument("--ambient", type=_unit_interval, default=None, metavar="A",
                        help="Ambient of the material, lit by the light's white ambient colour "
                        "(default 0.2, scenes.VTK_MATERIAL: VTK's look; 0 with --scattering: "
                        "the paper's I_a = 0)")
    render.add_argument("--shading", type=_on_off, default=True, metavar="on|off",
                        help="Phong reflection (default on)")
    render.add_argument("--shadows", type=_on_off, default=True, metavar="on|off",
                        help="absorption of the incident light (default on)")
    render.add_argument("--termination", type=_unit_interval, default=None, metavar="T",
                        help="adaptive termination threshold in [0, 1], 0 = off "
                        "(default: the mapper's, 0.002)")
    render.add_argument("--sample-distance", type=_non_negative, default=0.0, metavar="D",
                        help="step along the view rays in world units (default 0: the smallest spacing "
                        f"/ {DEFAULT_SAMPLES_PER_VOXEL:g}, or the preset's)")
    render.add_argument("--preset", choices=tuple(PRESETS), default=None,
                        help="speed-and-accuracy preset (vtkSlitLightVolumeMapper.SetPreset; "
                        "docs/accuracy.md gives each one's time and error); default: the mapper's "
                        "own defaults. --sample-distance and --termination, when given, override it")
    render.add_argument("--threads", type=_threads, default=0, metavar="N",
                        help="threads (default 0: automatic)")
    render.add_argument("--stream", choices=("auto", "on", "off"), default="auto",
                        help="read a MetaImage slab by slab (views off the slice axis resliced slab by slab): auto (the default) "
                             "when its voxels take more than a quarter of the memory available")
    render.set_defaults(func=render_command)
    return parser


# ---------------------------------------------------------------------------
# Input


def warn(messages):
    """Prints each distinct message once as a ``slitlight: warning:`` line."""
    for message in dict.fromkeys(messages):
        print(f"{PROG}: warning: {message}", file=sys.stderr)


def load_input(path):
    """The volume to render: scenes.read_volume(path), its ValueError as the
    error line and its warnings as ``slitlight: warning:`` lines."""
    from . import scenes

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", VolumeWarning)
        try:
            image = scenes.read_volume(path)
        except ValueError as e:
            raise CliError(str(e)) from None
    warn(one_line(w.message) for w in caught)
    return image


# ---------------------------------------------------------------------------
# Rendering


def default_light_direction(cam, degrees=DEFAULT_LIGHT_DEGREES):
    """A direction of travel in the slice planes: the view direction turned
    towards the viewer's right, so that the light comes from the front left."""
    f, p, up = cam.GetFocalPoint(), cam.GetPosition(), cam.GetViewUp()
    dop = [f[i] - p[i] for i in range(3)]
    n = math.sqrt(sum(c * c for c in dop))
    dop = [c / n for c in dop]
    right = [dop[1] * up[2] - dop[2] * up[1], dop[2] * up[0] - dop[0] * up[2],
             dop[0] * up[1] - dop[1] * up[0]]
    a = math.radians(degrees)
    return tuple(math.cos(a) * dop[i] + math.sin(a) * right[i] for i in range(3))


def finite_range(image):
    """The scalars' range over their finite values, as the mapper's default
    window (NaN and Inf voxels count as its minimum); None when none is."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    scalars = image.GetPointData().GetScalars() or image.GetCellData().GetScalars()
    if scalars is None:
        return image.GetScalarRange()
    return finite_values_range(vtk_to_numpy(scalars))


def finite_values_range(values):
    """(min, max) of a numpy array's finite values; None when none is."""
    import numpy as np

    values = values[np.isfinite(values)] if values.dtype.kind == "f" else values
    return (float(values.min()), float(values.max())) if values.size else None


def streamed_input(args):
    """For a MetaImage to stream (--stream on, or auto and its voxels more than
    a quarter of the memory available): a vtkImageReader2 on its raw voxels
    (reading.metaimage_raw_reader), only its header read, and
    an empty image of its geometry (for the camera); else None."""
    from . import reading

    path = args.input
    if args.stream == "off" or path is None or not path.lower().endswith((".mhd", ".mha")) or not os.path.isfile(path):
        return None
    size = reading.metaimage_voxel_bytes(path)
    if args.stream == "auto" and (size is None or size[1] or size[0] <= reading.available_memory() / 4):
        return None
    try:
        reading.check_metaimage(path, streamed=True)
        reader = reading.metaimage_raw_reader(path)
    except ValueError as e:
        if args.stream == "auto":
            return None  # (in core: the reader's checks say what is wrong)
        raise CliError(f"{e} (--stream off reads it whole)") from None
    from vtkmodules.vtkCommonDataModel import vtkImageData

    reader.UpdateInformation()
    shape = vtkImageData()
    shape.SetExtent(reader.GetDataExtent())
    shape.SetSpacing(reader.GetDataSpacing())
    shape.SetOrigin(reader.GetDataOrigin())
    shape.SetDirectionMatrix(reader.GetDataDirection())
    return reader, shape


def streamed_range(reader, shape, slices=16):
    """The finite range of a streamed volume, read `slices` slices at a time."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    e = shape.GetExtent()
    lo, hi = math.inf, -math.inf
    for k in range(e[4], e[5] + 1, slices):
        reader.UpdateExtent((e[0], e[1], e[2], e[3], k, min(k + slices - 1, e[5])))
        r = finite_values_range(vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars()))
        if r:
            lo, hi = min(lo, r[0]), max(hi, r[1])
    return (lo, hi) if lo <= hi else None


def one_component(image, args):
    """The image, or its --component'th component when it has several (the
    command line renders one; the mapper would ask for component weights)."""
    scalars = image.GetPointData().GetScalars()
    n = scalars.GetNumberOfComponents() if scalars is not None else 1
    k = args.component
    if n == 1 and k in (None, 0):
        return image
    if n == 1 or k is None or k >= n:
        raise CliError(f"{args.input} has {n} component{'s' if n > 1 else ''} per voxel: "
                       f"choose the one to render with --component 0..{n - 1}")
    from vtkmodules.vtkImagingCore import vtkImageExtractComponents

    extract = vtkImageExtractComponents()
    extract.SetInputData(image)
    extract.SetComponents(k)
    extract.Update()
    return extract.GetOutput()


def scale_warnings(image, args, data_range, window):
    """Warnings (printed once the picture is rendered) for a picture that is
    black or solid for a reason the user may not see: the window beyond the
    data, or voxels far smaller or larger than the opacity unit distance."""
    found = []
    warn = found.append
    if args.window is not None and window[0] >= data_range[1]:
        warn([f"--window {window[0]:g} {window[1]:g} lies above every voxel's value (at most "
              f"{data_range[1]:g}): the volume is transparent"])
    spacing = [abs(v) for v in image.GetSpacing() if abs(v) > 0.0]
    if args.unit_distance is None and spacing:
        b = image.GetBounds()
        across = math.hypot(b[1] - b[0], b[3] - b[2], b[5] - b[4]) + min(spacing)
        if across < 1e-3:
            warn([f"the volume is {across:g} world units across, a tiny part of the opacity unit distance 1: "
                  f"it is nearly transparent (--unit-distance {min(spacing):g} absorbs per voxel)"])
        elif min(spacing) > 1e3:
            warn([f"the volume's voxels are {min(spacing):g} opacity unit distances: its first samples are "
                  f"opaque (--unit-distance {min(spacing):g} absorbs per voxel)"])
    return [w for ws in found for w in ws]


def build_scene(args):
    """(renderer, render window, volume, mapper) set up as the render command's
    options say; the window keeps the renderer alive and is never shown."""
    from . import scenes

    streamed = streamed_input(args)
    if args.input is None:
        image = one_component(scenes.phantom(), args)
        window = scenes.PHANTOM_SOFT_TISSUE
    else:
        image = streamed[1] if streamed else one_component(load_input(args.input), args)
        window = tuple(args.window) if streamed and args.window else \
            streamed_range(*streamed) if streamed else finite_range(image)
        if window is None:
            raise CliError(f"{args.input} has no finite voxel (every one is NaN or Inf): nothing to render")
    data_range = finite_range(image) if args.input is None else window
    if args.window is not None:
        window = tuple(args.window)
        if not window[1] > window[0]:
            raise CliError(f"--window: HI must be greater than LO, not {window[0]:g} {window[1]:g}")
    elif not window[1] > window[0]:
        # a constant volume: its value mid-window, a half-opaque slab, unshaded
        # (no gradient: shaded, VTK's model returns no light from it)
        window = (window[0] - 0.5, window[0] + 0.5)
        if args.shading:
            warn(["the volume is constant: it has no gradient to shade, rendered unshaded"])
            args.shading = False

    args.later_warnings = scale_warnings(image, args, data_range, window)
    width, height = args.size
    ren, win = scenes.make_renderer(width, height)
    cam = scenes.look_at_volume(ren, image, args.azimuth, args.elevation, up=(0.0, 0.0, float(args.up_z_sign)))
    white = (1.0, 1.0, 1.0)  # the ambient light; Ambient 0 (the paper's look) leaves it dark
    if args.light_position is not None:
        scenes.add_light(ren, position=args.light_position, intensity=args.light_intensity, ambient_colour=white)
    else:
        direction = args.light_direction or default_light_direction(cam)
        if not any(direction):
            raise CliError("--light-direction must not be the zero vector")
        scenes.add_light(ren, direction=direction, intensity=args.light_intensity, ambient_colour=white)

    # VTK's look by default; the paper's (its Phong, I_a = 0) with --scattering.
    material = scenes.VTK_MATERIAL if args.scattering is None else scenes.PAPER_MATERIAL
    if args.ambient is not None:
        material = (args.ambient,) + tuple(material[1:])
    prop, scattering = scenes.paper_property(window, args.scattering, args.shading, args.unit_distance,
                                             material=material)
    vol, mapper = scenes.volume_actor(image, prop, scattering)
    if streamed:
        mapper.SetInputConnection(streamed[0].GetOutputPort())  # (the mapper asks for its slabs)
        mapper.SetStreamingMode(mapper.STREAMING_ON)
    mapper.SetDensityWindow(*window)
    mapper.SetShadows(1 if args.shadows else 0)
    if args.preset is not None:
        apply_preset(mapper, args.preset)
    elif args.sample_distance == 0.0:
        mapper.SetSamplesPerVoxel(DEFAULT_SAMPLES_PER_VOXEL)
    mapper.SetSampleDistance(args.sample_distance)  # 0, the default, keeps the preset's step
    if args.termination is not None:
        mapper.SetTerminationThreshold(args.termination)
    mapper.SetNumberOfThreads(args.threads)
    return ren, win, vol, mapper


def check_output(out):
    """Refuses, before rendering, an output path that cannot take the PNG:
    a missing or unwritable folder, a folder, a FIFO or a device (writing
    a FIFO blocks until something reads it)."""
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise CliError(f"cannot write {out}: no such folder {folder}")
    if os.path.isdir(out):
        raise CliError(f"cannot write {out}: it is a folder")
    kind = not_regular(out)
    if kind:
        raise CliError(f"cannot write {out}: it is {kind}, not a regular file")
    if not os.access(out if os.path.exists(out) else folder, os.W_OK):
        raise CliError(f"cannot write {out}: permission denied")


def render_command(args):
    from . import scenes

    out = args.output
    check_output(out)

    ren, win, vol, mapper = build_scene(args)
    width, height = args.size
    with progress_bar(mapper), caught_messages(mapper) as messages:  # (a bar only on a terminal)
        result = mapper.RenderToImage(ren, vol)
    if result is None:
        reason = best_error(messages)
        raise CliError(f"rendering failed: {reason or 'the mapper returned no image'}")
    warn(getattr(args, "later_warnings", []) + warnings_of(messages))

    rgba = scenes.image_to_numpy(result)
    try:
        with caught_messages() as messages:
            png = scenes.png_bytes(rgba)
        if not png:
            raise CliError(f"cannot write {out}: {best_error(messages) or 'the PNG writer gave no bytes'}")
        scenes.write_file(out, png)
    except OSError as e:
        raise CliError(f"cannot write {out}: {e.strerror or e}") from None
    slabs = mapper.GetLastSlabCount()
    streamed = f", streamed in {slabs} slab{'' if slabs == 1 else 's'}" if mapper.GetLastRenderStreamed() else ""
    print(f"wrote {out} ({width}x{height}) in {mapper.GetLastRenderTime():.3f} s{streamed}")
    return 0


# ---------------------------------------------------------------------------


def one_line(error):
    text = " ".join(str(error).split())
    return text or error.__class__.__name__


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (CliError, ValueError, RuntimeError, OSError, ImportError, ArithmeticError) as e:
        print(f"{PROG}: error: {one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
