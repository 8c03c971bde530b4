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
