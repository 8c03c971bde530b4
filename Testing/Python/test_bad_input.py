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
    mapper = vtkSlitLightVolumeMapper()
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
    ren, vol, mapper, errors = make_scene(image, size)
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.messages) == 1, errors.messages
    assert expected in errors.messages[0]


def test_non_image_input_is_refused():
    ren, vol, mapper, errors = make_scene()
    sphere = vtkSphereSource()
    sphere.Update()
    mapper.SetInputData(sphere.GetOutput())
    assert mapper.RenderToImage(ren, vol) is None
    assert errors.messages  # refused (by the pipeline's type check or the mapper)


def test_an_error_leaves_the_mapper_usable():
    ren, vol, mapper, errors = make_scene(vtkImageData())
    assert mapper.RenderToImage(ren, vol) is None
    mapper.SetInputData(good_volume())
    out = mapper.RenderToImage(ren, vol)
    assert out is not None and out.GetDimensions() == (32, 32, 1)
    assert np.isfinite(scenes.image_to_numpy(out)).all()
