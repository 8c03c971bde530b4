"""Makes docs/images/looks.png, README's first picture: the default scene in
VTK's look and in the paper's constant-f_s look, side by side, each labelled
with the command that rendered it.

Usage (after the build):
  PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/looks.py [OUT.png]

Each half is `python3 -m slitlight render` run as printed under it; the
labels are drawn with VTK's FreeType text renderer (no window, no OpenGL).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

SIZE = 384
LOOKS = [
    ("VTK's look (the default), shadows on", []),
    ("The paper's look: constant f_s = 0.05", ["--scattering", "0.05"]),
]


def command(extra, out):
    return ["python3", "-m", "slitlight", "render", "-o", out, "--size", str(SIZE), str(SIZE), *extra]


def read_png(path):
    """(height, width, 3) uint8, row 0 at the bottom (VTK's order)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader

    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    w, h, _ = r.GetOutput().GetDimensions()
    return vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].copy()


def text_image(text, size, bold=False):
    """(height, width) float coverage of text, row 0 at the bottom."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkRenderingCore import vtkTextProperty
    import vtkmodules.vtkRenderingFreeType  # noqa: F401 (the FreeType text renderer)
    from vtkmodules.vtkRenderingCore import vtkTextRenderer

    prop = vtkTextProperty()
    prop.SetFontSize(size)
    prop.SetFontFamilyToCourier() if not bold else prop.SetFontFamilyToArial()
    prop.SetBold(bold)
    prop.SetColor(1.0, 1.0, 1.0)
    img = vtkImageData()
    if not vtkTextRenderer.GetInstance().RenderString(prop, text, img, [0, 0], 72):
        raise RuntimeError(f"cannot render the label {text!r}")
    w, h, _ = img.GetDimensions()
    rgba = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, 4)
    return rgba[..., 3] / 255.0


def label(panel, lines):
    """panel with a band of text lines under it (first line bold)."""
    band_h = 16 + 18 * len(lines)
    band = np.zeros((band_h, panel.shape[1]), dtype=np.float64)
    top = band_h - 8
    for n, text in enumerate(lines):
        t = text_image(text, 13 if n == 0 else 11, bold=n == 0)
        h, w = min(t.shape[0], top), min(t.shape[1], band.shape[1] - 8)
        band[top - h:top, 6:6 + w] = np.maximum(band[top - h:top, 6:6 + w], t[-h:, :w])
        top -= 18
    grey = np.repeat((band * 235.0)[..., None], 3, axis=-1).astype(np.uint8)
    return np.concatenate([grey, panel], axis=0)  # row 0 at the bottom: the band below


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), os.pardir,
                                                             "docs", "images", "looks.png")
    panels = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, (title, extra) in enumerate(LOOKS):
            png = os.path.join(tmp, f"look{n}.png")
            subprocess.run([sys.executable, *command(extra, png)[1:]], check=True)
            shown = command(extra, "OUT.png")
            lines = [title, " ".join(shown[:6]), "    " + " ".join(shown[6:])]
            panels.append(label(read_png(png), lines))
    gap = np.full((panels[0].shape[0], 4, 3), 64, dtype=np.uint8)
    whole = np.concatenate([panels[0], gap, panels[1]], axis=1)

    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter

    img = vtkImageData()
    img.SetDimensions(whole.shape[1], whole.shape[0], 1)
    img.GetPointData().SetScalars(numpy_to_vtk(whole.reshape(-1, 3), deep=1))
    writer = vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputData(img)
    writer.Write()
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
