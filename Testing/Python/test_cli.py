"""The command line, ``python3 -m slitlight render``, run as a subprocess.

Every run inherits PYTHONPATH (ctest sets it to the build's package) and
uses the Python that runs the tests (Debian's, the one with VTK).
"""
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

DATA = os.environ.get("SLITLIGHT_DATA", "")
SMALL = ("96", "96")
WROTE = re.compile(r"^wrote (?P<path>.+) \((?P<w>\d+)x(?P<h>\d+)\) in (?P<t>\d+\.\d+) s(, streamed in (?P<slabs>\d+) slabs?)?$")


def run_cli(*args, timeout=300):
    # the sanitized build's tests run several times slower: SLITLIGHT_TIMEOUT_SCALE
    timeout *= float(os.environ.get("SLITLIGHT_TIMEOUT_SCALE", "1"))
    return subprocess.run([sys.executable, "-m", "slitlight", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=dict(os.environ))


def read_png(path):
    """(height, width, 3) float array, row 0 at the top of the picture."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader

    reader = vtkPNGReader()
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)
    return pixels[::-1, :, :3].astype(float)


def render(tmp_path, name, *args, size=SMALL, timeout=300):
    """Renders to tmp_path/name with the given options; the PNG as an array."""
    out = tmp_path / name
    result = run_cli("render", *args, "--size", *size, "-o", out, timeout=timeout)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    args = [str(a) for a in args]
    mode = args[args.index("--stream") + 1] if "--stream" in args else "auto"
    if mode != "auto":
        # (the CLI says when the mapper streamed, and in how many slabs)
        match = WROTE.match(result.stdout.strip())
        assert match and (match["slabs"] is not None) == (mode == "on"), result.stdout
    return read_png(out)


def assert_lit(rgb):
    """Neither black nor saturated: an object covers part of the picture, is
    visibly lit, and hardly any channel is clipped at 255."""
    assert (rgb.max(axis=2) > 10).mean() > 0.15, "the picture is (nearly) black"
    assert 15.0 < rgb.mean() < 200.0, f"mean {rgb.mean():.1f} out of range"
    assert (rgb >= 255).mean() < 0.03, f"{(rgb >= 255).mean():.1%} of the channels saturate"


def halves(rgb):
    w = rgb.shape[1]
    return rgb[:, : w // 2].mean(), rgb[:, w - w // 2:].mean()


def shared(name):
    path = os.path.join(DATA, name)
    if not DATA or not os.path.isfile(path):
        pytest.skip(f"shared data file {name} is not in SLITLIGHT_DATA={DATA or '(unset)'}")
    return path


def write_metaimage(folder, name, compress, marker_slices=None):
    """A small MetaImage pair: the phantom, or zeros with a bright block in
    the given z slices. Returns (header, data file)."""
    from slitlight import vtkSlitLightHeadPhantom
    from vtkmodules.vtkIOImage import vtkMetaImageWriter

    src = vtkSlitLightHeadPhantom()
    src.SetDimensions(32, 32, 28)
    src.SetSpacing(2.0, 2.0, 2.0)
    src.Update()
    image = src.GetOutput()
    if marker_slices is not None:
        from vtkmodules.util.numpy_support import vtk_to_numpy

        voxels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(28, 32, 32)
        voxels[...] = 0
        voxels[marker_slices, 8:24, 8:24] = 1000
        image.GetPointData().GetScalars().Modified()
    header = os.path.join(str(folder), name + ".mhd")
    writer = vtkMetaImageWriter()
    writer.SetFileName(header)
    writer.SetCompression(bool(compress))
    writer.SetInputData(image)
    writer.Write()
    data = os.path.join(str(folder), name + (".zraw" if compress else ".raw"))
    assert os.path.isfile(data)
    return header, data


def assert_one_error_line(result):
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, f"want one line on stderr, got:\n{result.stderr}"
    assert lines[0].startswith("slitlight: error:"), lines[0]
    return lines[0]


# --- the default scene -------------------------------------------------------


def test_default_scene_writes_a_lit_512x512_png(tmp_path):
    out = tmp_path / "default.png"
    result = run_cli("render", "-o", out)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "", "VTK or the CLI printed something on a clean run"
    match = WROTE.match(result.stdout.strip())
    assert match, result.stdout
    assert match["path"] == str(out)
    assert (match["w"], match["h"]) == ("512", "512")
    assert float(match["t"]) > 0.0
    rgb = read_png(out)
    assert rgb.shape == (512, 512, 3)
    assert_lit(rgb)


def test_size_is_width_then_height(tmp_path):
    out = tmp_path / "wide.png"
    result = run_cli("render", "--size", 120, 72, "-o", out)
    assert result.returncode == 0, result.stderr
    assert "(120x72)" in result.stdout
    assert read_png(out).shape == (72, 120, 3)


def test_same_options_give_the_same_picture(tmp_path):
    a = render(tmp_path, "a.png")
    b = render(tmp_path, "b.png")
    assert np.array_equal(a, b)


def test_default_light_comes_from_the_front_left(tmp_path):
    left, right = halves(render(tmp_path, "default.png"))
    assert left > 1.5 * right


# --- options change the picture ---------------------------------------------


@pytest.mark.parametrize("options", [
    ("--azimuth", "90"),
    ("--elevation", "30"),
    ("--shading", "off"),
    ("--shadows", "off"),
    ("--window", "1500", "2500"),
    ("--sample-distance", "4"),
    ("--termination", "0.5"),
    ("--preset", "fast"),
], ids=lambda o: " ".join(o))
def test_option_changes_the_picture(tmp_path, options):
    base = render(tmp_path, "base.png")
    changed = render(tmp_path, "changed.png", *options)
    assert np.abs(changed - base).mean() > 1.0, f"{' '.join(options)} made no difference"


@pytest.mark.parametrize("options, preset, termination", [
    (("--preset", "fast"), "SetPresetToFast", None),
    (("--preset", "balanced"), "SetPresetToBalanced", None),
    (("--preset", "accurate"), "SetPresetToAccurate", None),
    (("--preset", "reference"), "SetPresetToReference", None),
    (("--preset", "fast", "--termination", "0.5"), "SetPresetToFast", 0.5),  # an option given wins
], ids=lambda o: " ".join(o) if isinstance(o, tuple) else None)
def test_preset_is_the_mappers_preset(tmp_path, options, preset, termination):
    """--preset P gives, to the 8-bit level, the picture of the same scene
    rendered in Python with the mapper's own SetPresetToP()."""
    from slitlight import cli, scenes

    png = render(tmp_path, "preset.png", *options)
    args = cli.build_parser().parse_args(["render", "-o", str(tmp_path / "unused.png"), "--size", *SMALL])
    ren, win, vol, mapper = cli.build_scene(args)
    getattr(mapper, preset)()
    if termination is not None:
        mapper.SetTerminationThreshold(termination)
    expected = scenes.to_rgb8(scenes.image_to_numpy(mapper.RenderToImage(ren, vol)))[::-1]
    assert np.array_equal(png, expected.astype(float)), \
        f"{' '.join(options)}: {np.abs(png - expected).max():.0f} levels from {preset}()"


def test_shading_off_is_darker_without_phong(tmp_path):
    # (the paper's look: a constant f_s, which alone lights an unshaded sample)
    on = render(tmp_path, "on.png", "--shading", "on", "--scattering", "0.05")
    off = render(tmp_path, "off.png", "--shading", "off", "--scattering", "0.05")
    assert off.mean() < 0.8 * on.mean()
    assert (off.max(axis=2) > 0).mean() > 0.15, "unshaded, the scattering alone must still show"


def test_shadows_off_brightens(tmp_path):
    on = render(tmp_path, "on.png")
    off = render(tmp_path, "off.png", "--shadows", "off")
    assert off.mean() > 1.1 * on.mean()


def test_scattering_constant_brightens(tmp_path):
    none = render(tmp_path, "s0.png", "--scattering", "0")
    some = render(tmp_path, "s1.png", "--scattering", "0.05")
    more = render(tmp_path, "s2.png", "--scattering", "0.2")
    assert none.mean() < some.mean() < more.mean()


def test_light_intensity_scales(tmp_path):
    full = render(tmp_path, "full.png")
    half = render(tmp_path, "half.png", "--light-intensity", "0.5")
    assert half.mean() == pytest.approx(0.5 * full.mean(), rel=0.1)


@pytest.mark.parametrize("options, lit_side", [
    (("--light-direction", "1", "1", "0"), "left"),     # travels towards +x: comes from -x
    (("--light-direction", "-1", "1", "0"), "right"),
    (("--light-position", "-1000", "-1000", "113"), "left"),
    (("--light-position", "1000", "-1000", "113"), "right"),
], ids=lambda o: " ".join(o) if isinstance(o, tuple) else o)
def test_light_options_light_their_side(tmp_path, options, lit_side):
    # View-up +z from -y: the picture's right is +x.
    left, right = halves(render(tmp_path, "lit.png", *options))
    assert (left > 2 * right) if lit_side == "left" else (right > 2 * left), (left, right)


def test_up_z_sign_turns_the_view(tmp_path):
    # A world-fixed light from -x: with view-up -z the picture's right is -x.
    up = halves(render(tmp_path, "up.png", "--light-direction", "1", "1", "0", "--up-z-sign", "+1"))
    down = halves(render(tmp_path, "down.png", "--light-direction", "1", "1", "0", "--up-z-sign", "-1"))
    assert up[0] > 2 * up[1] and down[1] > 2 * down[0], (up, down)


def test_up_z_sign_minus_one_puts_z0_at_the_top(tmp_path):
    # zeros with a block in the first slices (z = 0, like CThead's skull top)
    header, _ = write_metaimage(tmp_path, "marker", compress=True, marker_slices=slice(0, 6))

    def centre_row(rgb):
        g = rgb.mean(axis=(1, 2))
        assert g.sum() > 0, "the marker is not visible"
        return (g * np.arange(len(g))).sum() / g.sum() / len(g)

    assert centre_row(render(tmp_path, "minus.png", header, "--up-z-sign", "-1")) < 0.4
    assert centre_row(render(tmp_path, "plus.png", header, "--up-z-sign", "+1")) > 0.6


def test_threads_give_the_same_picture(tmp_path):
    one = render(tmp_path, "t1.png", "--threads", "1")
    two = render(tmp_path, "t2.png", "--threads", "2")
    assert np.array_equal(one, two)


def test_directional_light_out_of_the_planes_warns_in_one_line(tmp_path):
    out = tmp_path / "w.png"
    result = run_cli("render", "--size", *SMALL, "--light-direction", "0", "1", "1", "-o", out)
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines and all(line.startswith("slitlight: warning:") for line in lines), result.stderr
    assert out.is_file()


# --- files ------------------------------------------------------------------


def test_cthead_renders_upright_and_lit(tmp_path):
    path = shared("cthead_128x128x113.mhd")
    rgb = render(tmp_path, "cthead.png", path, "--up-z-sign", "-1", "--window", "600", "1400",
                 size=("128", "128"))
    assert_lit(rgb)


def test_file_with_its_scalar_range_as_window_renders(tmp_path):
    path = shared("headmr_48x62x42.mhd")
    rgb = render(tmp_path, "headmr.png", path)
    assert (rgb.max(axis=2) > 10).mean() > 0.15


@pytest.mark.parametrize("compress", [True, False], ids=["zraw", "raw"])
def test_metaimage_written_by_vtk_renders(tmp_path, compress):
    header, _ = write_metaimage(tmp_path, "phantom", compress)
    rgb = render(tmp_path, "phantom.png", header, "--window", "700", "1300")
    assert_lit(rgb)


# --- errors: one line, no traceback -----------------------------------------


def test_missing_file(tmp_path):
    result = run_cli("render", tmp_path / "nothing.mhd", "-o", tmp_path / "x.png")
    line = assert_one_error_line(result)
    assert "nothing.mhd" in line
    assert not (tmp_path / "x.png").exists()


def truncate(path, keep=0.5):
    size = os.path.getsize(path)
    with open(path, "r+b") as f:
        f.truncate(int(size * keep))


@pytest.mark.parametrize("compress", [True, False], ids=["zraw", "raw"])
def test_truncated_metaimage_pair(tmp_path, compress):
    header, data = write_metaimage(tmp_path, "phantom", compress)
    truncate(data)
    result = run_cli("render", header, "-o", tmp_path / "x.png")
    line = assert_one_error_line(result)
    assert "truncated" in line and os.path.basename(data) in line, line
    assert not (tmp_path / "x.png").exists()


def test_truncated_copy_of_shared_cthead(tmp_path):
    src = shared("cthead_128x128x113.mhd")
    shutil.copy(src, tmp_path)
    shutil.copy(src[: -len(".mhd")] + ".zraw", tmp_path)
    os.chmod(tmp_path / "cthead_128x128x113.zraw", 0o644)
    truncate(tmp_path / "cthead_128x128x113.zraw", 0.3)
    result = run_cli("render", tmp_path / "cthead_128x128x113.mhd", "-o", tmp_path / "x.png")
    assert "truncated" in assert_one_error_line(result)


def test_header_that_claims_far_more_voxels_than_the_file_holds(tmp_path):
    # 10^15 voxels announced, 1000 bytes present: refused before any allocation.
    (tmp_path / "v.raw").write_bytes(b"\0" * 1000)
    (tmp_path / "big.mhd").write_text("ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\n"
                                      "ElementType = MET_USHORT\nElementDataFile = v.raw\n")
    result = run_cli("render", tmp_path / "big.mhd", "-o", tmp_path / "x.png", timeout=60)
    line = assert_one_error_line(result)
    assert "100000 x 100000 x 100000 voxels" in line and "memory available" in line, line
    assert not (tmp_path / "x.png").exists()


def test_metaimage_whose_data_file_is_missing(tmp_path):
    header, data = write_metaimage(tmp_path, "phantom", True)
    os.remove(data)
    line = assert_one_error_line(run_cli("render", header, "-o", tmp_path / "x.png"))
    assert os.path.basename(data) in line


def test_folder_without_files(tmp_path):
    folder = tmp_path / "empty"
    folder.mkdir()
    line = assert_one_error_line(run_cli("render", folder, "-o", tmp_path / "x.png"))
    assert "DICOM" in line


def test_folder_without_dicom_files(tmp_path):
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "readme.txt").write_text("not a DICOM file\n")
    (folder / "slice.dcm").write_bytes(b"\0" * 300)
    line = assert_one_error_line(run_cli("render", folder, "-o", tmp_path / "x.png"))
    assert "DICOM" in line


def test_bad_nifti(tmp_path):
    bad = tmp_path / "bad.nii"
    bad.write_bytes(b"this is no NIfTI header" * 20)
    line = assert_one_error_line(run_cli("render", bad, "-o", tmp_path / "x.png"))
    assert "bad.nii" in line


def test_unknown_format(tmp_path):
    other = tmp_path / "volume.vtk"
    other.write_text("# vtk DataFile\n")
    assert "format" in assert_one_error_line(run_cli("render", other, "-o", tmp_path / "x.png"))


@pytest.mark.parametrize("options", [
    ("--size", "0", "64"),
    ("--size", "64", "abc"),
    ("--window", "5", "1"),
    ("--termination", "2"),
    ("--scattering", "-0.1"),
    ("--scattering", "nan"),
    ("--threads", "-1"),
    ("--shading", "maybe"),
    ("--shadows", "2"),
    ("--up-z-sign", "0"),
    ("--absorption", "quadratic"),
    ("--light-direction", "0", "0", "0"),
    ("--light-position", "1", "2", "3", "--light-direction", "1", "0", "0"),
    ("--light-intensity", "-1"),
    ("--preset", "slow"),
    ("--preset",),
], ids=lambda o: " ".join(o))
def test_bad_option_values(tmp_path, options):
    # the last --size wins, so a bad one in options is the one used
    result = run_cli("render", "--size", "16", "16", *options, "-o", tmp_path / "x.png")
    assert_one_error_line(result)
    assert not (tmp_path / "x.png").exists()


def test_output_folder_missing(tmp_path):
    result = run_cli("render", "--size", "16", "16", "-o", tmp_path / "no" / "x.png")
    assert "no" in assert_one_error_line(result)


def _write_float_volume(path, a):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkMetaImageWriter

    img = vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(a).ravel(), deep=1))
    w = vtkMetaImageWriter()
    w.SetFileName(str(path))
    w.SetCompression(False)
    w.SetInputData(img)
    w.Write()
    return path


def test_constant_volume_is_not_black(tmp_path):
    # Its value mid-window: a half-opaque slab (the window used to start at the value: opacity 0).
    path = _write_float_volume(tmp_path / "const.mhd", np.full((12, 12, 12), 7.0, np.float32))
    for shading in ("on", "off"):
        rgb = render(tmp_path, "c.png", str(path), "--shading", shading)
        assert (rgb.max(axis=2) > 3).mean() > 0.1, shading


def test_inf_voxels_use_the_finite_range_and_windows_may_be_negative(tmp_path):
    a = np.linspace(-50.0, 50.0, 16 ** 3, dtype=np.float32).reshape(16, 16, 16)
    a[0, 0, 0] = np.inf
    a[1, 1, 1] = -np.inf
    path = _write_float_volume(tmp_path / "inf.mhd", a)
    finite = render(tmp_path, "f.png", str(path))
    assert (finite.max(axis=2) > 3).mean() > 0.1
    negative = render(tmp_path, "n.png", str(path), "--window", "-50", "-35")
    assert (negative.max(axis=2) > 3).mean() > 0.05
    assert np.abs(negative - finite).max() > 20  # (the window moved what is opaque)


# --- hostile input and output paths (issue 14) -----------------------------


def test_output_that_is_a_fifo_or_a_device_is_refused_before_rendering(tmp_path):
    # (a FIFO hung the command; /dev/null said "nothing was written" after rendering)
    os.mkfifo(tmp_path / "out.png")
    for out in (tmp_path / "out.png", "/dev/null"):
        line = assert_one_error_line(run_cli("render", "--size", "16", "16", "-o", out, timeout=60))
        assert "not a regular file" in line, line


def test_unwritable_output_gives_the_systems_reason(tmp_path):
    # ("Ran out of disk space; deleting file(s) already written" before)
    line = assert_one_error_line(run_cli("render", "--size", "16", "16", "-o", "/proc/x.png"))
    assert "No such file or directory" in line or "ermission denied" in line, line
    assert "disk space" not in line


def test_input_fifo_is_refused(tmp_path):
    os.mkfifo(tmp_path / "v.mha")
    line = assert_one_error_line(run_cli("render", tmp_path / "v.mha", "-o", tmp_path / "x.png", timeout=60))
    assert "FIFO" in line


def test_several_components_need_component(tmp_path):
    # (the mapper's message asked for component weights the command line has no option for)
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkMetaImageWriter

    z, y, x = np.mgrid[0:16, 0:16, 0:16]
    ball = np.clip(8.0 - np.sqrt((x - 7.5) ** 2 + (y - 7.5) ** 2 + (z - 7.5) ** 2), 0, 8).astype(np.float32)
    img = vtkImageData()
    img.SetDimensions(16, 16, 16)
    img.GetPointData().SetScalars(numpy_to_vtk(np.stack([ball * 0, ball, ball * 0, ball * 0], -1).reshape(-1, 4),
                                               deep=1))
    w = vtkMetaImageWriter()
    w.SetFileName(str(tmp_path / "four.mhd"))
    w.SetCompression(False)
    w.SetInputData(img)
    w.Write()
    line = assert_one_error_line(run_cli("render", tmp_path / "four.mhd", "-o", tmp_path / "x.png"))
    assert "4 components per voxel" in line and "--component 0..3" in line, line
    assert (render(tmp_path, "c1.png", tmp_path / "four.mhd", "--component", "1").max(axis=2) > 10).mean() > 0.1
    line = assert_one_error_line(run_cli("render", tmp_path / "four.mhd", "--component", "4", "-o", tmp_path / "x.png"))
    assert "--component 0..3" in line, line


# --- progress ----------------------------------------------------------------


def test_no_progress_bar_when_stderr_is_not_a_terminal(tmp_path):
    result = run_cli("render", "-o", tmp_path / "p.png", "--size", "96", "80")
    assert result.returncode == 0, result.stderr
    assert result.stderr == "", f"something extra on a non-terminal stderr: {result.stderr!r}"
    assert WROTE.match(result.stdout.strip()), result.stdout


def test_progress_bar_on_a_terminal_rises_to_100_and_is_cleared(tmp_path):
    import pty

    out = tmp_path / "p.png"
    leader, follower = pty.openpty()
    try:
        p = subprocess.run([sys.executable, "-m", "slitlight", "render", "-o", str(out), "--size", "96", "80"],
                           stdout=subprocess.PIPE, stderr=follower, text=True, timeout=300, env=dict(os.environ))
        os.close(follower)
        follower = None
        chunks = []
        while True:
            try:
                data = os.read(leader, 65536)
            except OSError:  # (the follower closed: EIO)
                break
            if not data:
                break
            chunks.append(data)
    finally:
        os.close(leader)
        if follower is not None:
            os.close(follower)
    assert p.returncode == 0
    text = b"".join(chunks).decode()
    bars = [b for b in text.split("\r") if b.startswith("rendering [")]
    percents = [int(b.rstrip("%").split()[-1]) for b in bars]
    assert len(percents) >= 2 and percents[-1] == 100, text
    assert percents == sorted(percents)
    assert text.endswith("\r") and "slitlight: " not in text, "the bar is cleared and nothing else is printed"


@pytest.mark.parametrize("window", [[], ["--window", "200", "1200"]])
def test_stream_on_gives_the_in_core_picture(tmp_path, window):
    # --stream on reads the MetaImage slab by slab (the mapper's UPDATE_EXTENT requests; its
    # range slab by slab when no --window is given): the picture is the in-core one, bit for bit.
    header, _ = write_metaimage(tmp_path, "head", compress=False)
    whole = render(tmp_path, "whole.png", header, "--stream", "off", *window)
    streamed = render(tmp_path, "streamed.png", header, "--stream", "on", *window)
    assert_lit(whole)
    assert np.array_equal(whole, streamed)


def test_stream_refuses_compressed_data(tmp_path):
    header, _ = write_metaimage(tmp_path, "z", compress=True)
    result = run_cli("render", header, "--stream", "on", "-o", tmp_path / "z.png", "--size", *SMALL)
    assert_one_error_line(result)
    assert "compressed" in result.stderr


def test_stream_renders_views_off_the_slice_axis(tmp_path):
    # Elevation 30: streamed, the volume is resliced slab by slab; in core the
    # mapper's default samples the tilted planes in place (or reslices): the
    # same picture up to the resampling.
    header, _ = write_metaimage(tmp_path, "raw", compress=False)
    view = ("--elevation", "30", "--azimuth", "20", "--window", "200", "1200")
    whole = render(tmp_path, "whole.png", header, "--stream", "off", *view)
    streamed = render(tmp_path, "streamed.png", header, "--stream", "on", *view)
    assert_lit(streamed)
    diff = np.abs(whole.astype(np.float64) - streamed)
    # (measured: mean difference 1.79 levels of a mean of 51.5, means within 1%)
    assert diff.mean() < 0.06 * whole.mean() and abs(whole.mean() - streamed.mean()) < 0.02 * whole.mean()


def test_a_plane_thousands_of_voxels_wide_renders(tmp_path):
    # 2600 x 2600 slices, a side light: the light's empty-space walk stood still
    # for ever on a block's edge where its float nudge (1e-4 voxel) fell below
    # the rounding of positions beyond ~2000 voxels (FirstOccupied); 0.7 s now.
    # (4 slices 600 apart: the ring seen from its side fills the picture)
    n, nz = 2600, 4
    y, x = np.mgrid[0:n, 0:n].astype(np.float32)
    d = np.hypot(x - 0.5 * (n - 1), y - 0.5 * (n - 1))
    ring = (1200.0 * np.exp(-((d - 0.42 * n) / (0.025 * n)) ** 2)).astype(np.uint16)
    (tmp_path / "wide.raw").write_bytes(np.repeat(ring[None], nz, axis=0).tobytes())
    header = tmp_path / "wide.mhd"
    header.write_text(f"ObjectType = Image\nNDims = 3\nDimSize = {n} {n} {nz}\nElementType = MET_USHORT\n"
                      "ElementSpacing = 1 1 600\nElementByteOrderMSB = False\nElementDataFile = wide.raw\n")
    rgb = render(tmp_path, "wide.png", header, "--preset", "balanced", "--window", "200", "1200", timeout=60)
    assert (rgb.max(axis=2) > 10).mean() > 0.02, "the ring is drawn"
