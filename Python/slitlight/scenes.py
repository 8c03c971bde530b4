"""Scenes shared by the command line, the tests, the examples and the bench.

Everything here is plain VTK: a volume, a property, a camera that looks
perpendicular to the slice axis (the paper's views) and a light.
"""
import math
import os
import warnings

from vtkmodules.vtkCommonCore import vtkObject
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkRenderingCore import (
    vtkColorTransferFunction,
    vtkLight,
    vtkRenderer,
    vtkRenderWindow,
    vtkVolume,
    vtkVolumeProperty,
)

from . import reading
from .vtkSlitLight import vtkSlitLightHeadPhantom, vtkSlitLightVolumeMapper

#: Where the project's real test data lives (never copied into the project).
def _default_data_dir():
    try:
        from ._config import SOURCE_DIR
    except ImportError:  # pragma: no cover
        return ""
    return os.path.normpath(os.path.join(SOURCE_DIR, os.pardir, "shared", "data"))


DATA_DIR = os.environ.get("SLITLIGHT_DATA") or _default_data_dir()

#: Density windows (CT units) of the paper's Figure 4 on CThead.
CTHEAD_SOFT_TISSUE = (600.0, 1400.0)
CTHEAD_BONE = (1400.0, 2600.0)
#: The same windows on the phantom (skin 900, brain 1100, skull 2400).
PHANTOM_SOFT_TISSUE = (700.0, 1300.0)
PHANTOM_BONE = (1500.0, 2500.0)


#: f_s = C rises from 0 over this fraction of the window (see paper_property).
SCATTERING_RAMP = 0.1

#: Phong materials (Ambient, Diffuse, Specular, SpecularPower): the paper's
#: (I_a = 0) and VTK's look, within the range of the CT and MR presets that
#: viewers ship (Ambient 0.1-0.3, Diffuse 0.6-1, Specular 0-0.5); its
#: ambient needs a light with a non-black ambient colour (add_light).
PAPER_MATERIAL = (0.0, 0.8, 0.3, 20.0)
VTK_MATERIAL = (0.2, 0.9, 0.2, 10.0)


def data_file(name):
    """Path of a file in the shared data folder, or None when it is absent."""
    path = os.path.join(DATA_DIR, name)
    return path if os.path.exists(path) else None


def phantom(dims=(128, 128, 113), spacing=(2.0, 2.0, 2.0)):
    """The embedded default volume, as an up-to-date vtkImageData."""
    src = vtkSlitLightHeadPhantom()
    src.SetDimensions(*dims)
    src.SetSpacing(*spacing)
    src.Update()
    return src.GetOutput()


def read_volume(path):
    """Reads a MetaImage (.mhd/.mha), NIfTI (.nii/.nii.gz) file or a DICOM folder.

    Raises ValueError with one clear line when it cannot: a missing file, an
    unknown format, a MetaImage whose voxel data is missing or truncated, a
    folder without DICOM files, or whatever the reader itself reports. VTK
    and MetaIO print nothing; what a reader warns about a volume it did read
    is issued as a reading.VolumeWarning.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise ValueError(f"cannot read volume {path}: no such file or folder")
    lower = path.lower()
    if not os.path.isdir(path):
        reading.check_regular_file(path)  # (a FIFO or a device would block)
    if os.path.isdir(path):
        from vtkmodules.vtkIOImage import vtkDICOMImageReader

        reading.check_dicom_folder(path)
        reader = vtkDICOMImageReader()
        reader.SetDirectoryName(path)
    elif lower.endswith((".mhd", ".mha")):
        from vtkmodules.vtkIOImage import vtkMetaImageReader

        reading.check_metaimage(path)
        reader = vtkMetaImageReader()
        reader.SetFileName(path)
    elif lower.endswith((".nii", ".nii.gz")):
        from vtkmodules.vtkIOImage import vtkNIFTIImageReader

        reading.check_nifti(path)
        reader = vtkNIFTIImageReader()
        reader.SetFileName(path)
    else:
        raise ValueError(f"cannot read volume {path}: unknown format "
                         "(want .mhd, .mha, .nii, .nii.gz or a DICOM folder)")
    with reading.caught_messages(reader) as messages:
        reader.Update()
    image = reader.GetOutput()
    detail = reading.best_error(messages) or reading.voxel_problem(image)
    if detail and os.path.isdir(path):
        detail = reading.dicom_message(detail)
    if detail:
        raise ValueError(f"cannot read volume {path}: {detail}")
    for message in reading.warnings_of(messages):
        warnings.warn(message, reading.VolumeWarning, stacklevel=2)
    return image


def paper_property(window, scattering=None, shade=True, opacity_unit=None, linear_absorption=True,
                   material=PAPER_MATERIAL):
    """The paper's transfer functions over a density window.

    Absorption f_a(d) = d (a ramp from 0 at the window's low end to 1 at its
    high end). scattering=C gives f_s(d) = C (returned separately for the
    mapper), rising from 0 over the window's lowest SCATTERING_RAMP: a jump
    of f_s at the window's edge would draw every sample step of the surface
    as a ring. Colour is white. Phong: material, (Ambient, Diffuse,
    Specular, SpecularPower); by default the paper's: 0, 0.8, 0.3, 20.
    """
    lo, hi = window
    prop = vtkVolumeProperty()
    opacity = vtkPiecewiseFunction()
    if linear_absorption:
        opacity.AddPoint(lo, 0.0)
        opacity.AddPoint(hi, 1.0)
    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(lo, 1.0, 1.0, 1.0)
    colour.AddRGBPoint(hi, 1.0, 1.0, 1.0)
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetInterpolationTypeToLinear()
    if opacity_unit:
        prop.SetScalarOpacityUnitDistance(opacity_unit)
    prop.SetShade(1 if shade else 0)
    ambient, diffuse, specular, power = material
    prop.SetAmbient(ambient)
    prop.SetDiffuse(diffuse)
    prop.SetSpecular(specular)
    prop.SetSpecularPower(power)
    fs = None
    if scattering is not None:
        fs = vtkPiecewiseFunction()
        fs.AddPoint(lo, 0.0)
        fs.AddPoint(lo + SCATTERING_RAMP * (hi - lo), float(scattering))
        fs.AddPoint(hi, float(scattering))
    return prop, fs


def make_renderer(width, height):
    """A renderer in a render window that is never initialized (no OpenGL)."""
    ren = vtkRenderer()
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(width, height)
    win.AddRenderer(ren)
    ren.SetBackground(0.0, 0.0, 0.0)
    return ren, win


def look_at_volume(ren, image, azimuth=0.0, elevation=0.0, up=(0.0, 0.0, 1.0), fill=1.1):
    """Parallel camera at the volume's centre looking along +y (then rotated).

    azimuth turns about the slice axis (the paper's views, no resampling);
    elevation tilts out of the slice planes (the volume is resliced).
    """
    b = image.GetBounds()
    centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    radius = 0.5 * math.hypot(b[1] - b[0], b[3] - b[2], b[5] - b[4])  # (no overflow at 1e200)
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*centre)
    cam.SetPosition(centre[0], centre[1] - 4 * radius, centre[2])
    cam.SetViewUp(*up)
    cam.ParallelProjectionOn()
    cam.SetParallelScale(fill * 0.5 * max(b[5] - b[4], b[1] - b[0], b[3] - b[2]))
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    cam.SetClippingRange(0.1 * radius, 10 * radius)
    return cam


def add_light(ren, position=None, direction=None, intensity=1.0, ambient_colour=(0.0, 0.0, 0.0)):
    """A positional light at position, or a directional light travelling along
    direction; its ambient colour is vtkLight's black unless given."""
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetIntensity(intensity)
    light.SetAmbientColor(*ambient_colour)
    if position is not None:
        light.SetPositional(1)
        light.SetConeAngle(180.0)
        light.SetPosition(*position)
        cam = ren.GetActiveCamera()
        light.SetFocalPoint(*cam.GetFocalPoint())
    elif direction is not None:
        light.SetPositional(0)
        light.SetPosition(0.0, 0.0, 0.0)
        light.SetFocalPoint(*direction)
    ren.AddLight(light)
    return light


def volume_actor(image, prop, scattering=None, mapper=None):
    """A vtkVolume with a slit-light mapper (or the given mapper) on image."""
    if mapper is None:
        mapper = vtkSlitLightVolumeMapper()
    mapper.SetInputData(image)
    if scattering is not None and hasattr(mapper, "SetScatteringFunction"):
        mapper.SetScatteringFunction(scattering)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    return vol, mapper


def volume_from_array(a, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0)):
    """vtkImageData from a numpy array indexed [z, y, x] (x fastest in memory),
    its scalars named "density"."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    a = np.ascontiguousarray(a)
    img = vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.SetSpacing(*spacing)
    img.SetOrigin(*origin)
    arr = numpy_to_vtk(a.ravel(), deep=1)
    arr.SetName("density")
    img.GetPointData().SetScalars(arr)
    return img


def window_rgb(win):
    """A render window's back buffer as a (height, width, 3) numpy array, row 0 at the bottom."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    w2i = vtkWindowToImageFilter()
    w2i.SetInput(win)
    w2i.ReadFrontBufferOff()
    w2i.Update()
    out = w2i.GetOutput()
    w, h, _ = out.GetDimensions()
    return vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].copy()


def image_to_numpy(image):
    """(height, width, 4) float array of a RenderToImage result."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    w, h, _ = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, 4).copy()


def to_rgb8(rgba):
    """8-bit display values of a linear float RGBA image (composited over black)."""
    import numpy as np

    return np.clip(np.rint(np.clip(rgba[..., :3], 0.0, 1.0) * 255.0), 0, 255).astype(np.uint8)


def png_bytes(rgba):
    """A (height, width, 4) float image as the bytes of an 8-bit RGB PNG, row 0 at the bottom."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter

    rgb = to_rgb8(rgba)
    h, w, _ = rgb.shape
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    arr = numpy_to_vtk(rgb.reshape(-1, 3), deep=1)
    img.GetPointData().SetScalars(arr)
    writer = vtkPNGWriter()
    writer.WriteToMemoryOn()
    writer.SetInputData(img)
    writer.Write()
    return vtk_to_numpy(writer.GetResult()).tobytes()


def write_file(path, data):
    """Writes data to the regular file path (created or emptied); OSError
    with the system's reason otherwise. Opened without blocking, so that a
    FIFO there fails instead of hanging until something reads it."""
    import stat

    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_NONBLOCK | os.O_NOCTTY, 0o666)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OSError(0, "not a regular file")
        os.ftruncate(fd, 0)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    finally:
        os.close(fd)


def write_png(rgba, path):
    """Writes a (height, width, 4) float image as an 8-bit RGB PNG, row 0 at
    the bottom (write_file: the system's reason when it cannot; VTK's
    writer blamed every failure on disk space)."""
    write_file(path, png_bytes(rgba))
    return path


def read_png(path):
    """A PNG's RGB as a (height, width, 3) uint8 array, row 0 at the bottom."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader

    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    out = r.GetOutput()
    w, h, _ = out.GetDimensions()
    return vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].copy()


vtkObject.GlobalWarningDisplayOn()
