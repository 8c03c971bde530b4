"""Bad input gets one clear VTK error, no image and no crash."""
import numpy as np
import pytest
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPolyData
from vtkmodules.vtkFiltersSources import vtkSphereSource

from slhelpers import step_property, volume_from_array

import slhelpers
from slitlight import scenes, vtkSlitLightVolumeMapper


_windows = []


class Errors:
    """Collects the error messages a VTK object reports (VTK's error observer)."""

    def __init__(self, obj):
        self.messages = []

        @calldata_type(VTK_STRING)
        def on_error(caller, event, message):
            self.messages.append(message)

        obj.AddObserver(vtkCommand.ErrorEvent, on_error)


def make_scene(image=None, size=(32, 32)):
    ren, win = scenes.make_renderer(*size)
    mapper = slhelpers.exact_settings(vtkSlitLightVolumeMapper())
    if image is not None:
        mapper.SetInputData(image)
    from vtkmodules.vtkRenderingCore import vtkVolume

    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(step_property())
    ren.AddVolume(vol)
    ren.ResetCamera()
    _windows.append(win)  # a renderer does not keep its window alive
    return ren, vol, mapper, Errors(mapper)


def good_volume():
    return volume_from_array(np.ones((4, 4, 4), np.float32))


@pytest.mark.parametrize(
    "case, expected",
    [
        ("no input", "No input"),
        ("no scalars", "no scalars"),
        ("empty extent", "empty"),
        ("zero-size renderer", "no size"),
        ("three components", "components"),
        ("scalars all NaN", "no finite value"),
        ("NaN density window", "not finite"),
        ("dims too large to address", "too large to address"),
        ("sample distance too small", "samples per ray"),
        ("oblique view of an extreme aspect ratio", "reslices"),
    ],
)
def test_bad_input_gives_one_error_and_no_image(case, expected):
    image, size = good_volume(), (32, 32)
    if case == "no input":
        image = None
    elif case == "no scalars":
        image = vtkImageData()
        image.SetDimensions(4, 4, 4)
    elif case == "empty extent":
        image = vtkImageData()
    elif case == "zero-size renderer":
        size = (0, 0)
    elif case == "three components":
        image = vtkImageData()
        image.SetDimensions(4, 4, 4)
        image.GetPointData().SetScalars(numpy_to_vtk(np.ones((64, 3), np.float32), deep=1))
    elif case == "scalars all NaN":
        image = volume_from_array(np.full((4, 4, 4), np.nan, np.float32))
    elif case == "dims too large to address":
        image = vtkImageData()
        image.SetDimensions(2 ** 21, 2 ** 21, 2 ** 22)  # 2^64 points
        image.GetPointData().SetScalars(numpy_to_vtk(np.ones(8, np.float32), deep=1))
    elif case == "oblique view of an extreme aspect ratio":
        image = volume_from_array(np.ones((4, 4, 4), np.float32), spacing=(1e-6, 1.0, 1.0))
    ren, vol, mapper, errors = make_scene(image, size)
    if case == "NaN density window":
        mapper.SetDensityWindow(float("nan"), 1.0)
    elif case == "sample distance too small":
        mapper.SetSampleDistance(1e-9)
    elif case == "oblique view of an extreme aspect ratio":
        mapper.SetSampleDistance(1.0)  # (the default, the 1e-6 spacing, is refused first)
        ren.GetActiveCamera().ParallelProjectionOn()  # (perspective samples it without reslicing)
        ren.GetActiveCamera().Elevation(30.0)
        ren.GetActiveCamera().OrthogonalizeViewUp()
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1, errors.messages
    assert expected in errors.messages[0]


def bad_settings():
    """Ways to break a scene that rendered: each gives one error."""
    def swap_input(image):
        return lambda ren, vol, mapper: mapper.SetInputData(image)

    no_scalars = vtkImageData()
    no_scalars.SetDimensions(4, 4, 4)
    three = vtkImageData()
    three.SetDimensions(4, 4, 4)
    three.GetPointData().SetScalars(numpy_to_vtk(np.ones((64, 3), np.float32), deep=1))

    def oblique(ren, vol, mapper):
        mapper.SetInputData(volume_from_array(np.ones((4, 4, 4), np.float32), spacing=(1e-6, 1, 1)))
        mapper.SetSampleDistance(1.0)
        ren.GetActiveCamera().ParallelProjectionOn()
        ren.GetActiveCamera().Elevation(30.0)
        ren.GetActiveCamera().OrthogonalizeViewUp()

    return {
        "no scalars": swap_input(no_scalars),
        "empty extent": swap_input(vtkImageData()),
        "three components": swap_input(three),
        "scalars all NaN": swap_input(volume_from_array(np.full((4, 4, 4), np.nan, np.float32))),
        "NaN density window": lambda ren, vol, mapper: mapper.SetDensityWindow(0.0, float("inf")),
        "sample distance too small": lambda ren, vol, mapper: mapper.SetSampleDistance(1e-12),
        "zero-size renderer": lambda ren, vol, mapper: ren.GetRenderWindow().SetSize(0, 0),
        "oblique view of an extreme aspect ratio": oblique,
    }


@pytest.mark.parametrize("case", sorted(bad_settings()))
def test_an_error_leaves_the_previous_image_untouched(case):
    ren, vol, mapper, errors = make_scene(good_volume())
    first = mapper.RenderToImage(ren, vol)
    assert first is not None and not errors.messages
    before = scenes.image_to_numpy(first).copy()
    assert before[..., 3].max() > 0
    bad_settings()[case](ren, vol, mapper)
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1, errors.messages
    np.testing.assert_array_equal(scenes.image_to_numpy(first), before)


def test_non_image_input_is_refused():
    # Through a pipeline connection the mapper refuses it when rendering.
    ren, vol, mapper, errors = make_scene()
    sphere = vtkSphereSource()
    mapper.SetInputConnection(sphere.GetOutputPort())
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1 and "vtkPolyData" in errors.messages[0], errors.messages
    # SetInputData refuses it at once (vtkVolumeMapper's own error), and the
    # render then has no input: one error each.
    ren, vol, mapper, errors = make_scene()
    sphere.Update()
    mapper.SetInputData(sphere.GetOutput())
    assert len(errors.messages) == 1, errors.messages
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 2 and "No input" in errors.messages[1], errors.messages


def test_an_error_leaves_the_mapper_usable():
    ren, vol, mapper, errors = make_scene(vtkImageData())
    assert mapper.RenderToImage(ren, vol) is None
    mapper.SetInputData(good_volume())
    out = mapper.RenderToImage(ren, vol)
    assert out is not None and out.GetDimensions() == (32, 32, 1)
    assert np.isfinite(scenes.image_to_numpy(out)).all()


def hostile_scenes():
    """case -> (setup(ren, vol, mapper, image), what the error names): each
    rendered black, wrongly, with a misleading error or crashed (issue 14)."""
    from vtkmodules.vtkCommonDataModel import vtkPlane

    def cam(ren):
        return ren.GetActiveCamera()

    def perspective(ren):
        cam(ren).ParallelProjectionOff()
        ren.ResetCamera()

    def clip(normal):
        def setup(ren, vol, mapper, image):
            p = vtkPlane()
            p.SetOrigin(2.0, 2.0, 2.0)
            p.SetNormal(*normal)
            mapper.AddClippingPlane(p)
        return setup

    def parallel_up(ren):
        f, p = cam(ren).GetFocalPoint(), cam(ren).GetPosition()
        cam(ren).SetViewUp(*[f[i] - p[i] for i in range(3)])

    nan = float("nan")
    return {
        "spacing 0": (lambda r, v, m, i: i.SetSpacing(0.0, 0.0, 0.0), "spacing along axis 0 is 0"),
        "spacing 1e-30": (lambda r, v, m, i: i.SetSpacing(1e-30, 1e-30, 1e-30), "outside the supported"),
        "spacing 1e37": (lambda r, v, m, i: i.SetSpacing(1e37, 1e37, 1e37), "outside the supported"),
        "NaN spacing": (lambda r, v, m, i: i.SetSpacing(nan, 1.0, 1.0), "not finite"),
        "NaN origin": (lambda r, v, m, i: i.SetOrigin(nan, 0.0, 0.0), "not finite"),
        "origin 1e16": (lambda r, v, m, i: i.SetOrigin(1e16, 1e16, 1e16), "from the origin"),
        "origin 1e300": (lambda r, v, m, i: i.SetOrigin(1e300, 0.0, 0.0), "from the origin"),
        "singular direction": (lambda r, v, m, i: i.SetDirectionMatrix(1, 1, 0, 0, 0, 0, 0, 0, 1),
                               "degenerate"),
        "NaN in the volume's matrix": (lambda r, v, m, i: v.SetPosition(nan, 0.0, 0.0), "not finite"),
        "volume scale 0": (lambda r, v, m, i: v.SetScale(0.0, 1.0, 1.0), "spacing along axis 0 is 0"),
        "parallel scale 0": (lambda r, v, m, i: (cam(r).ParallelProjectionOn(), cam(r).SetParallelScale(0.0)),
                             "parallel scale 0"),
        "NaN camera position": (lambda r, v, m, i: cam(r).SetPosition(nan, 0.0, 0.0), "not finite"),
        "camera at its focal point": (lambda r, v, m, i: cam(r).SetPosition(*cam(r).GetFocalPoint()),
                                      "is its focal point"),
        "perspective camera at its focal point": (
            lambda r, v, m, i: (perspective(r), cam(r).SetPosition(*cam(r).GetFocalPoint())), "is its focal point"),
        "view-up along the view": (lambda r, v, m, i: parallel_up(r), "parallel to its view direction"),
        "perspective view-up along the view": (lambda r, v, m, i: (perspective(r), parallel_up(r)),
                                               "parallel to its view direction"),
        "near = far": (lambda r, v, m, i: cam(r).SetClippingRange(5.0, 5.0), "clipping range"),
        "camera at 1e300": (lambda r, v, m, i: (cam(r).SetPosition(1.5, 1.5, 1e300),
                                                cam(r).SetClippingRange(1e299, 1e301)), "volume diagonals"),
        "SpecularPower -5": (lambda r, v, m, i: v.GetProperty().SetSpecularPower(-5.0), "SpecularPower -5"),
        "Diffuse NaN": (lambda r, v, m, i: v.GetProperty().SetDiffuse(nan), "Diffuse nan"),
        "unit distance 0": (lambda r, v, m, i: v.GetProperty().SetScalarOpacityUnitDistance(0.0),
                            "ScalarOpacityUnitDistance 0"),
        "NaN opacity node": (lambda r, v, m, i: v.GetProperty().GetScalarOpacity().AddPoint(0.5, nan),
                             "scalar opacity function"),
        "NaN colour node": (lambda r, v, m, i: v.GetProperty().GetRGBTransferFunction().AddRGBPoint(0.5, nan, 1, 1),
                            "colour transfer function"),
        "NaN sample distance": (lambda r, v, m, i: m.SetSampleDistance(nan), "SampleDistance is nan"),
        "NaN termination": (lambda r, v, m, i: m.SetTerminationThreshold(nan), "TerminationThreshold is nan"),
        "NaN samples per voxel": (lambda r, v, m, i: m.SetSamplesPerVoxel(nan), "SamplesPerVoxel is nan"),
        "sample distance 1e300": (lambda r, v, m, i: m.SetSampleDistance(1e300), "longer than the volume's diagonal"),
        "NaN clipping plane": (clip((nan, 0.0, 1.0)), "Clipping plane 0"),
        "NaN cropping plane": (lambda r, v, m, i: (m.CroppingOn(), m.SetCroppingRegionPlanes(nan, 3, 0, 3, 0, 3)),
                               "cropping region plane"),
        "inverted window": (lambda r, v, m, i: m.SetDensityWindow(1.0, 0.0), "inverted"),
        "window of width 2e308": (lambda r, v, m, i: m.SetDensityWindow(-1e308, 1e308), "wider than the largest double"),
        "no render window": (lambda r, v, m, i: r.GetRenderWindow().RemoveRenderer(r), "in no render window"),
        "empty viewport": (lambda r, v, m, i: r.SetViewport(0.5, 0.5, 0.5, 0.5), "viewport"),
    }


@pytest.mark.parametrize("case", sorted(hostile_scenes()))
def test_hostile_scene_gives_one_error_naming_it(case):
    image = volume_from_array(np.linspace(0.0, 1.0, 64, dtype=np.float32).reshape(4, 4, 4))
    ren, vol, mapper, errors = make_scene(image)
    ren.GetActiveCamera().ParallelProjectionOn()
    ren.ResetCamera()
    setup, expected = hostile_scenes()[case]
    setup(ren, vol, mapper, image)
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1, errors.messages
    assert expected in errors.messages[0], errors.messages[0]
    assert "raise SampleDistance" not in errors.messages[0]


def test_scalars_range_wider_than_a_double_is_an_error():
    a = np.where(np.arange(64) % 2 == 0, -1.7e308, 1.7e308).reshape(4, 4, 4)
    ren, vol, mapper, errors = make_scene(volume_from_array(a))
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1 and "wider than the largest double" in errors.messages[0]


def test_a_failed_reader_is_an_error_until_it_reads(tmp_path):
    from vtkmodules.vtkIOImage import vtkMetaImageReader, vtkMetaImageWriter

    reader = vtkMetaImageReader()
    reader.SetFileName(str(tmp_path / "missing.mhd"))
    ren, vol, mapper, errors = make_scene()
    mapper.SetInputConnection(reader.GetOutputPort())
    for attempt in range(2):  # (the second time the reader is not re-run)
        assert mapper.RenderToImage(ren, vol) is None
        assert len(errors.messages) == attempt + 1, errors.messages
        assert "vtkMetaImageReader" in errors.messages[-1] and "cannot parse" in errors.messages[-1]
    writer = vtkMetaImageWriter()
    writer.SetFileName(str(tmp_path / "v.mhd"))
    writer.SetInputData(good_volume())
    writer.Write()
    reader.SetFileName(str(tmp_path / "v.mhd"))
    ren.ResetCamera()
    out = mapper.RenderToImage(ren, vol)
    assert out is not None and len(errors.messages) == 2
    assert scenes.image_to_numpy(out)[..., 3].max() > 0.5


def test_two_images_sharing_one_scalars_array_render_their_own_shapes():
    # The normalized densities were keyed on the scalars array: switching
    # back to an image of other dimensions sharing it rendered the other's.
    from vtkmodules.vtkRenderingCore import vtkVolume

    a = np.zeros((8, 4, 2), np.float32)
    a[:, :, 0] = 1.0
    first = volume_from_array(a)
    second = vtkImageData()
    second.SetDimensions(4, 4, 4)
    second.GetPointData().SetScalars(first.GetPointData().GetScalars())
    ren, vol, mapper, errors = make_scene(first)
    images = []
    for image in (first, second, first, second):
        mapper.SetInputData(image)
        ren.ResetCamera()
        images.append(scenes.image_to_numpy(mapper.RenderToImage(ren, vol)).copy())
        fresh = vtkSlitLightVolumeMapper()
        fresh.SetInputData(image)
        other = vtkVolume()
        other.SetMapper(fresh)
        other.SetProperty(vol.GetProperty())
        np.testing.assert_array_equal(images[-1], scenes.image_to_numpy(fresh.RenderToImage(ren, other)))
    assert np.abs(images[0] - images[1]).max() > 0.1
