"""The Python wrapping of vtkSlitLightVolumeMapper and vtkSlitLightHeadPhantom."""
import pytest

from vtkmodules.vtkCommonCore import VTK_UNSIGNED_SHORT, vtkCommand
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkRenderingVolume import vtkVolumeMapper


class Messages:
    """Records a VTK object's ErrorEvent / WarningEvent messages (and keeps
    VTK from printing them)."""

    def __init__(self, obj, event=vtkCommand.ErrorEvent):
        self.texts = []
        obj.AddObserver(event, self.record)

    def record(self, obj, event, text=None):
        self.texts.append(str(text))

    record.CallDataType = "string0"


@pytest.fixture
def mapper():
    from slitlight import vtkSlitLightVolumeMapper

    return vtkSlitLightVolumeMapper()


def test_both_classes_import_from_the_package():
    import slitlight
    from slitlight import vtkSlitLightHeadPhantom, vtkSlitLightVolumeMapper

    assert set(slitlight.__all__) == {"vtkSlitLightVolumeMapper", "vtkSlitLightHeadPhantom"}
    assert vtkSlitLightVolumeMapper().GetClassName() == "vtkSlitLightVolumeMapper"
    assert vtkSlitLightHeadPhantom().GetClassName() == "vtkSlitLightHeadPhantom"


def test_mapper_is_a_volume_mapper(mapper):
    assert mapper.IsA("vtkVolumeMapper")
    assert mapper.IsA("vtkAbstractVolumeMapper")
    assert not mapper.IsA("vtkImageAlgorithm")
    assert isinstance(mapper, vtkVolumeMapper)


def test_defaults(mapper):
    assert mapper.GetShadows() == 1
    assert mapper.GetSampleDistance() == 0.0
    assert mapper.GetTerminationThreshold() == pytest.approx(0.002)
    assert mapper.GetLookupTableSize() == 4096
    assert mapper.GetDensityWindow() == (0.0, 0.0)
    assert mapper.GetScatteringFunction() is None
    assert mapper.GetNumberOfThreads() == 0
    assert mapper.GetLastRenderTime() == 0.0
    assert mapper.GetSamplesPerVoxel() == 1.0
    assert mapper.GetPlaneSampling() == mapper.SLICE_PLANES
    assert mapper.GetResliceObliqueViews() == 0
    assert mapper.GetGradientEstimator() == mapper.CENTRAL_DIFFERENCES
    assert mapper.GetLightRaySpacing() == 1.0
    assert mapper.GetDoublePrecision() == 0
    assert mapper.GetDoubleAccumulation() == 1
    assert mapper.GetEmptySpaceSkipping() == 1
    assert mapper.GetAutoAdjustSampleDistances() == 1


PRESET_SETTINGS = ("SampleDistance", "SamplesPerVoxel", "PlaneSampling", "ImageSampleDistance",
                   "MinimumImageSampleDistance", "TerminationThreshold", "LookupTableSize", "LightRaySpacing",
                   "GradientEstimator", "DoublePrecision", "ResliceObliqueViews", "AutoAdjustSampleDistances")


def test_defaults_are_the_balanced_preset(mapper):
    # What a user gets without a call is the measured good trade (issue 13).
    from slitlight import vtkSlitLightVolumeMapper

    balanced = vtkSlitLightVolumeMapper()
    balanced.SetPreset(balanced.PRESET_BALANCED)
    for name in PRESET_SETTINGS:
        assert getattr(mapper, "Get" + name)() == getattr(balanced, "Get" + name)(), name
    other = vtkSlitLightVolumeMapper()
    other.SetPreset(other.PRESET_ACCURATE)
    assert any(getattr(other, "Get" + n)() != getattr(mapper, "Get" + n)() for n in PRESET_SETTINGS)


@pytest.mark.parametrize("name, value", [
    ("Shadows", 0),
    ("SampleDistance", 0.75),
    ("TerminationThreshold", 0.01),
    ("LookupTableSize", 256),
    ("NumberOfThreads", 3),
    ("SamplesPerVoxel", 2.5),
    ("PlaneSampling", 0),
    ("ResliceObliqueViews", 1),
    ("GradientEstimator", 1),
    ("LightRaySpacing", 0.5),
    ("DoublePrecision", 1),
    ("DoubleAccumulation", 0),
    ("EmptySpaceSkipping", 0),
])
def test_setter_getter_round_trip(mapper, name, value):
    getattr(mapper, "Set" + name)(value)
    assert getattr(mapper, "Get" + name)() == pytest.approx(value)


def test_shadows_boolean_macros(mapper):
    mapper.ShadowsOff()
    assert mapper.GetShadows() == 0
    mapper.ShadowsOn()
    assert mapper.GetShadows() == 1


def test_knob_convenience_methods(mapper):
    mapper.SetPlaneSamplingToSlices()
    assert mapper.GetPlaneSampling() == mapper.SLICE_PLANES == 1
    mapper.SetPlaneSamplingToPixels()
    assert mapper.GetPlaneSampling() == mapper.PIXEL_PLANES == 0
    mapper.SetGradientEstimatorToSobel()
    assert mapper.GetGradientEstimator() == mapper.SOBEL == 1
    mapper.SetGradientEstimatorToCentralDifferences()
    assert mapper.GetGradientEstimator() == mapper.CENTRAL_DIFFERENCES == 0
    mapper.DoublePrecisionOn()
    assert mapper.GetDoublePrecision() == 1
    mapper.DoublePrecisionOff()
    assert mapper.GetDoublePrecision() == 0
    mapper.EmptySpaceSkippingOff()
    assert mapper.GetEmptySpaceSkipping() == 0
    mapper.EmptySpaceSkippingOn()
    assert mapper.GetEmptySpaceSkipping() == 1


#: What SetPreset sets (Mapper/vtkSlitLightVolumeMapper.cxx, docs/accuracy.md):
#: samples per voxel, plane sampling, image sample distance, termination,
#: table size, light-ray spacing, double precision.
PRESET_VALUES = {
    "Fast": (0.5, 1, 1.0, 0.02, 1024, 1.0, 0),
    "Balanced": (1.0, 1, 1.0, 0.002, 4096, 1.0, 0),
    "Accurate": (2.0, 0, 1.0, 0.0005, 16384, 1.0, 0),
    "Reference": (32.0, 0, 1.0, 0.0, 65536, 0.25, 1),
}


def preset_settings(mapper):
    return (mapper.GetSamplesPerVoxel(), mapper.GetPlaneSampling(), mapper.GetImageSampleDistance(),
            mapper.GetTerminationThreshold(), mapper.GetLookupTableSize(), mapper.GetLightRaySpacing(),
            mapper.GetDoublePrecision())


def scramble(mapper):
    """Settings that no preset has, so that a preset must set every one."""
    mapper.SetSampleDistance(0.7)
    mapper.SetSamplesPerVoxel(3.0)
    mapper.SetPlaneSampling(1)
    mapper.SetImageSampleDistance(3.0)
    mapper.SetMinimumImageSampleDistance(3.0)
    mapper.SetTerminationThreshold(0.3)
    mapper.SetLookupTableSize(300)
    mapper.SetLightRaySpacing(3.0)
    mapper.SetGradientEstimatorToSobel()
    mapper.SetDoublePrecision(0)


@pytest.mark.parametrize("name", list(PRESET_VALUES))
def test_set_preset_sets_every_knob(name):
    from slitlight import vtkSlitLightVolumeMapper
    from slitlight.quality import PRESETS, apply_preset

    value = getattr(vtkSlitLightVolumeMapper, "PRESET_" + name.upper())
    assert PRESETS[name.lower()] == value
    by_method, by_value, by_name = (vtkSlitLightVolumeMapper() for _ in range(3))
    for m in (by_method, by_value, by_name):
        scramble(m)
    getattr(by_method, "SetPresetTo" + name)()
    by_value.SetPreset(value)
    apply_preset(by_name, name.upper())
    for m in (by_method, by_value, by_name):
        assert preset_settings(m) == pytest.approx(PRESET_VALUES[name])
        assert m.GetSampleDistance() == 0.0
        assert m.GetMinimumImageSampleDistance() == m.GetImageSampleDistance()
        assert m.GetGradientEstimator() == m.CENTRAL_DIFFERENCES
        # only the reference turns level of detail off, so that interaction never coarsens it
        assert m.GetAutoAdjustSampleDistances() == (0 if name == "Reference" else 1)


def test_unknown_preset_is_refused_and_changes_nothing(mapper):
    from slitlight.quality import apply_preset

    mapper.SetPresetToBalanced()
    before = preset_settings(mapper)
    errors = Messages(mapper)
    mapper.SetPreset(7)
    assert len(errors.texts) == 1 and "preset" in errors.texts[0].lower()
    assert preset_settings(mapper) == before
    with pytest.raises(ValueError, match="unknown preset"):
        apply_preset(mapper, "slow")


def test_density_window_round_trip(mapper):
    mapper.SetDensityWindow(600.0, 1400.0)
    assert mapper.GetDensityWindow() == (600.0, 1400.0)
    mapper.SetDensityWindow((1.5, 2.5))
    assert mapper.GetDensityWindow() == (1.5, 2.5)


def test_scattering_function_round_trip(mapper):
    f = vtkPiecewiseFunction()
    f.AddPoint(0.0, 0.2)
    mapper.SetScatteringFunction(f)
    assert mapper.GetScatteringFunction() is f
    mapper.SetScatteringFunction(None)
    assert mapper.GetScatteringFunction() is None


@pytest.mark.parametrize("name, value, clamped", [
    ("TerminationThreshold", 2.0, 1.0),
    ("TerminationThreshold", -0.5, 0.0),
    ("LookupTableSize", 1, 2),
    ("LookupTableSize", 10 ** 6, 65536),
    ("SampleDistance", -1.0, 0.0),
    ("NumberOfThreads", -4, 0),
    ("NumberOfThreads", 5000, 1024),
    ("SamplesPerVoxel", 0.0, 0.01),
    ("SamplesPerVoxel", 1e6, 1024.0),
    ("PlaneSampling", -1, 0),
    ("PlaneSampling", 2, 1),
    ("GradientEstimator", 5, 1),
    ("LightRaySpacing", 0.0, 0.0625),
    ("LightRaySpacing", 100.0, 16.0),
    ("DoublePrecision", 3, 1),
    ("EmptySpaceSkipping", -2, 0),
])
def test_setters_clamp(mapper, name, value, clamped):
    getattr(mapper, "Set" + name)(value)
    assert getattr(mapper, "Get" + name)() == clamped


def test_print_self_shows_the_settings(mapper):
    mapper.SetShadows(0)
    mapper.SetLookupTableSize(300)
    text = str(mapper)
    assert text.startswith("vtkSlitLightVolumeMapper")
    assert "Shadows: Off" in text
    assert "LookupTableSize: 300" in text
    for name in ("SampleDistance", "TerminationThreshold", "DensityWindow", "NumberOfThreads",
                 "AutoAdjustSampleDistances", "ImageSampleDistance"):
        assert name in text


def test_print_self_shows_the_speed_and_accuracy_knobs(mapper):
    mapper.SetSamplesPerVoxel(2.5)
    mapper.SetPlaneSamplingToSlices()
    mapper.SetGradientEstimatorToSobel()
    mapper.SetLightRaySpacing(0.5)
    mapper.DoublePrecisionOn()
    mapper.EmptySpaceSkippingOff()
    text = str(mapper)
    for line in ("SamplesPerVoxel: 2.5", "PlaneSampling: slices", "GradientEstimator: Sobel",
                 "LightRaySpacing: 0.5", "DoublePrecision: 1", "EmptySpaceSkipping: 0"):
        assert line in text, f"PrintSelf lacks {line!r}"


def test_render_without_input_returns_none_and_reports(mapper):
    from slitlight import scenes
    from vtkmodules.vtkRenderingCore import vtkVolume

    errors = Messages(mapper)
    ren, win = scenes.make_renderer(32, 32)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    assert mapper.RenderToImage(ren, vol) is None
    assert len(errors.texts) == 1
    assert "input" in errors.texts[0].lower()


def test_render_without_renderer_returns_none_and_reports(mapper):
    errors = Messages(mapper)
    assert mapper.RenderToImage(None, None) is None
    assert len(errors.texts) == 1


def test_render_to_image_returns_a_float_rgba_image(mapper):
    from slitlight import scenes

    image = scenes.phantom(dims=(24, 24, 20), spacing=(8.0, 8.0, 8.0))
    ren, win = scenes.make_renderer(40, 30)
    scenes.look_at_volume(ren, image)
    prop, _ = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE)
    vol, _ = scenes.volume_actor(image, prop, mapper=mapper)
    errors = Messages(mapper)
    out = mapper.RenderToImage(ren, vol)
    assert errors.texts == []
    assert out is not None and out.IsA("vtkImageData")
    assert out.GetDimensions() == (40, 30, 1)
    rgba = out.GetPointData().GetScalars()
    assert rgba.GetName() == "RGBA"
    assert rgba.GetNumberOfComponents() == 4
    assert rgba.GetDataTypeAsString() == "float"
    assert rgba.GetRange(3)[1] > 0.0
    assert mapper.GetLastRenderTime() > 0.0
    assert mapper.GetLastRenderWasDirect()


@pytest.mark.parametrize("dims", [(16, 20, 12), (7, 5, 1)])
def test_phantom_gives_the_dimensions_set_and_unsigned_short(dims):
    from slitlight import vtkSlitLightHeadPhantom

    src = vtkSlitLightHeadPhantom()
    src.SetDimensions(*dims)
    src.SetSpacing(1.5, 2.0, 2.5)
    assert src.GetDimensions() == dims
    assert src.GetSpacing() == (1.5, 2.0, 2.5)
    src.Update()
    out = src.GetOutput()
    assert out.GetDimensions() == dims
    assert out.GetSpacing() == (1.5, 2.0, 2.5)
    scalars = out.GetPointData().GetScalars()
    assert scalars.GetDataType() == VTK_UNSIGNED_SHORT
    assert scalars.GetNumberOfComponents() == 1
    assert scalars.GetNumberOfTuples() == dims[0] * dims[1] * dims[2]


def test_phantom_holds_a_head():
    from slitlight import vtkSlitLightHeadPhantom

    src = vtkSlitLightHeadPhantom()
    src.Update()  # the default 128 x 128 x 113: the skull shell is a few voxels thick
    lo, hi = src.GetOutput().GetScalarRange()
    assert lo == 0.0  # air around the head
    # The skull (2400) is a shell about three voxels thick here, blurred by
    # the band-limited boundaries (a Gaussian of one voxel): its peak is lower.
    assert 2300.0 <= hi <= 2400.0


def test_phantom_with_bad_dimensions_reports_an_error():
    from slitlight import vtkSlitLightHeadPhantom

    src = vtkSlitLightHeadPhantom()
    errors = Messages(src)
    src.SetDimensions(0, 4, 4)
    src.Update()
    assert any("Dimensions" in t for t in errors.texts)
