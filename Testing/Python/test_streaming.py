"""Streaming (issue 16, docs/streaming.md): a volume read slab by slab through
the pipeline renders the in-core image bit for bit.

A tiny MemoryBudget forces streaming on a small raw volume read by
vtkImageReader2 (which reads only the slices asked for); each case renders
the same scene in core (StreamingMode Off) and streamed, and the two float
images must be equal to the bit."""
import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkRenderingCore import vtkVolume

from slitlight import reading, scenes
from slitlight.vtkSlitLight import vtkSlitLightVolumeMapper

DIMS = (48, 40, 37)
WINDOW = scenes.PHANTOM_SOFT_TISSUE


@pytest.fixture(scope="module")
def raw(tmp_path_factory):
    """The phantom as a raw uint16 file (x fastest), and its image."""
    img = scenes.phantom(dims=DIMS, spacing=(2.0, 2.0, 2.5))
    path = tmp_path_factory.mktemp("stream") / "phantom.raw"
    vtk_to_numpy(img.GetPointData().GetScalars()).astype(np.uint16).tofile(path)
    return path, img


def scene(raw, mode, budget=1, azimuth=0.0, elevation=0.0, light=None, shadows=True, window=WINDOW,
          size=(96, 84), configure=None):
    path, img = raw
    reader = reading.raw_reader(path, DIMS, "uint16", spacing=img.GetSpacing())
    prop, _ = scenes.paper_property(WINDOW)
    mapper = vtkSlitLightVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren, win = scenes.make_renderer(*size)
    scenes.look_at_volume(ren, img, azimuth, elevation)
    if light is not None:
        scenes.add_light(ren, position=light)
    else:
        scenes.add_light(ren, direction=(0.4, 1.0, 0.0))
    mapper.SetShadows(1 if shadows else 0)
    mapper.SetStreamingMode(mode)
    mapper.SetMemoryBudget(budget)
    if window is not None:
        mapper.SetDensityWindow(*window)
    if configure:
        configure(mapper, vol, ren)
    return mapper, vol, ren, win, reader


def render(raw, mode, **kw):
    mapper, vol, ren, win, reader = scene(raw, mode, **kw)
    out = mapper.RenderToImage(ren, vol)
    assert out is not None
    return vtk_to_numpy(out.GetPointData().GetScalars()).copy(), mapper, reader


def assert_same(raw, **kw):
    core, m_core, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_OFF, **kw)
    streamed, m, reader = render(raw, vtkSlitLightVolumeMapper.STREAMING_AUTO, **kw)
    assert not m_core.GetLastRenderStreamed()
    assert m.GetLastRenderStreamed() and m.GetLastSlabCount() > 5, "the tiny budget must stream in many slabs"
    assert core.max() > 0.05, "the scene must show something"
    # the same bits: every float a row reads is the same float
    assert np.array_equal(core, streamed), f"max difference {np.abs(core - streamed).max()}"
    # only the last slab is in the reader's output
    ext = reader.GetOutput().GetExtent()
    assert ext[5] - ext[4] + 1 < DIMS[2] // 2
    return m


@pytest.mark.parametrize("azimuth", [0.0, 30.0, -75.0, 150.0, 180.0])
@pytest.mark.parametrize("shadows", [True, False])
def test_streamed_equals_in_core_about_the_slice_axis(raw, azimuth, shadows):
    assert_same(raw, azimuth=azimuth, shadows=shadows)


def test_streamed_equals_in_core_with_a_light_at_the_side(raw):
    # a positional light beside the volume: the light field is swept in each plane
    assert_same(raw, azimuth=20.0, light=(-150.0, 40.0, 46.0))


@pytest.mark.parametrize("name, configure", [
    ("pixel planes", lambda m, v, r: m.SetPlaneSamplingToPixels()),
    ("sobel", lambda m, v, r: m.SetGradientEstimatorToSobel()),
    ("maximum intensity", lambda m, v, r: m.SetBlendModeToMaximumIntensity()),
    ("no empty-space skipping", lambda m, v, r: m.EmptySpaceSkippingOff()),
    ("nearest", lambda m, v, r: v.GetProperty().SetInterpolationTypeToNearest()),
    ("cropped", lambda m, v, r: (m.CroppingOn(), m.SetCroppingRegionPlanes(10, 80, 0, 70, 20, 70),
                                 m.SetCroppingRegionFlagsToSubVolume())),
    ("upside down", lambda m, v, r: r.GetActiveCamera().SetViewUp(0.0, 0.0, -1.0)),
])
def test_streamed_equals_in_core_across_settings(raw, name, configure):
    assert_same(raw, azimuth=40.0, configure=configure)


def test_default_window_is_found_over_the_slabs(raw):
    # no DensityWindow: a first pass over the slabs finds the scalars' range
    core, _, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_OFF, window=None)
    streamed, m, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_ON, window=None)
    assert m.GetLastRenderStreamed()
    assert np.array_equal(core, streamed)


def test_auto_streams_only_beyond_the_budget(raw):
    _, m, reader = render(raw, vtkSlitLightVolumeMapper.STREAMING_AUTO, budget=0)
    assert not m.GetLastRenderStreamed() and m.GetLastSlabCount() == 0
    ext = reader.GetOutput().GetExtent()
    assert ext[5] - ext[4] + 1 == DIMS[2]


def test_in_core_after_streaming_reads_the_whole_volume_again(raw):
    mapper, vol, ren, win, reader = scene(raw, vtkSlitLightVolumeMapper.STREAMING_ON, azimuth=10.0)
    streamed = vtk_to_numpy(mapper.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
    mapper.SetStreamingModeToOff()
    core = vtk_to_numpy(mapper.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
    assert not mapper.GetLastRenderStreamed()
    ext = reader.GetOutput().GetExtent()
    assert ext[5] - ext[4] + 1 == DIMS[2]
    assert np.array_equal(core, streamed)
    mapper.SetStreamingModeToOn()
    again = vtk_to_numpy(mapper.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
    assert np.array_equal(again, streamed)


def resliced(m, v, r):
    m.ResliceObliqueViewsOn()  # in core: the resliced grid streaming renders slab by slab


@pytest.mark.parametrize("azimuth, elevation", [(0.0, 30.0), (35.0, -45.0), (120.0, 60.0), (10.0, 89.0)])
@pytest.mark.parametrize("shadows", [True, False])
def test_oblique_views_stream_the_resliced_image(raw, azimuth, elevation, shadows):
    # Views off the slice axis: the resliced grid's slabs are resampled from
    # boxes of the input read through the pipeline, the same floats as in core.
    assert_same(raw, azimuth=azimuth, elevation=elevation, shadows=shadows, configure=resliced)


@pytest.mark.parametrize("name, configure", [
    ("sobel", lambda m, v, r: m.SetGradientEstimatorToSobel()),
    ("pixel planes", lambda m, v, r: m.SetPlaneSamplingToPixels()),
    ("light at the side", lambda m, v, r: None),
    ("no empty-space skipping", lambda m, v, r: m.EmptySpaceSkippingOff()),
    ("nearest", lambda m, v, r: v.GetProperty().SetInterpolationTypeToNearest()),
])
def test_oblique_views_stream_across_settings(raw, name, configure):
    light = (-150.0, 40.0, 46.0) if name == "light at the side" else None
    assert_same(raw, azimuth=25.0, elevation=40.0, light=light,
                configure=lambda m, v, r: (resliced(m, v, r), configure(m, v, r)))


def test_oblique_views_read_boxes_of_the_input(raw):
    # A streamed oblique frame asks for boxes, not the whole volume: under a
    # budget of a few slices no request covers half the voxels.
    mapper, vol, ren, win, reader = scene(raw, vtkSlitLightVolumeMapper.STREAMING_ON, budget=40000,
                                          azimuth=30.0, elevation=45.0)
    sizes = []
    reader.AddObserver(vtkCommand.EndEvent, lambda o, e: sizes.append(o.GetOutput().GetNumberOfPoints()))
    assert mapper.RenderToImage(ren, vol) is not None and mapper.GetLastRenderStreamed()
    assert len(sizes) > 5 and max(sizes) < np.prod(DIMS) / 2, sizes


def test_perspective_is_refused_with_the_remedy(raw):
    mapper, vol, ren, win, _ = scene(raw, vtkSlitLightVolumeMapper.STREAMING_ON)
    ren.GetActiveCamera().SetParallelProjection(0)
    with reading.caught_messages(mapper) as messages:
        assert mapper.RenderToImage(ren, vol) is None
    e = reading.best_error(messages)
    assert "Streaming renders parallel views only" in e and "perspective" in e and "StreamingMode Off" in e


def test_progress_rises_monotonically_to_one(raw):
    for mode in (vtkSlitLightVolumeMapper.STREAMING_ON, vtkSlitLightVolumeMapper.STREAMING_OFF):
        mapper, vol, ren, win, _ = scene(raw, mode, azimuth=25.0)
        seen = []
        mapper.AddObserver(vtkCommand.ProgressEvent, lambda o, e: seen.append(o.GetProgress()))
        assert mapper.RenderToImage(ren, vol) is not None
        assert len(seen) >= (5 if mode == vtkSlitLightVolumeMapper.STREAMING_ON else 2)
        assert all(b > a for a, b in zip(seen, seen[1:])), seen
        assert 0.0 < seen[0] and seen[-1] == 1.0


# ---------------------------------------------------------------- found by a hostile user


@pytest.fixture(scope="module")
def flat_raw(tmp_path_factory):
    """A constant box inside zeros (flat insides: FP's normal rule reads 3 slices away)."""
    a = np.zeros(DIMS[::-1], np.uint16)
    a[6:30, 8:32, 10:38] = 1000
    path = tmp_path_factory.mktemp("flat") / "box.raw"
    a.tofile(path)
    return path, scenes.volume_from_array(a.astype(np.float32), spacing=(2.0, 2.0, 2.5))


@pytest.mark.parametrize("budget", [1, 60000])
def test_flat_insides_stream_bit_for_bit(flat_raw, budget):
    # The flat-voxel normal reads slices k +- 3: slabs hold GradientReach slices around
    # their rows (with +- 1 the streamed image read past the slab and varied run to run).
    for _ in range(2):
        assert_same(flat_raw, budget=budget, window=(0.0, 1000.0))


def metaimage(tmp_path, img):
    from vtkmodules.vtkIOImage import vtkMetaImageWriter

    header = str(tmp_path / "v.mhd")
    w = vtkMetaImageWriter()
    w.SetFileName(header)
    w.SetCompression(False)
    w.SetInputData(img)
    w.Write()
    return header


@pytest.mark.parametrize("through_filter", [False, True])
def test_a_source_that_cannot_read_sub_extents_is_never_streamed(raw, tmp_path, through_filter):
    # VTK 9.1's vtkMetaImageReader reads its whole file into the slab's buffer (a heap
    # overflow): ON refuses with an error, AUTO renders in core with a warning.
    from vtkmodules.vtkIOImage import vtkMetaImageReader
    from vtkmodules.vtkImagingCore import vtkImageShiftScale

    header = metaimage(tmp_path, raw[1])

    def via_metaimage(mapper, vol, ren):
        reader = vtkMetaImageReader()
        reader.SetFileName(header)
        last = reader
        if through_filter:
            last = vtkImageShiftScale()
            last.SetInputConnection(reader.GetOutputPort())
            last.SetOutputScalarTypeToUnsignedShort()
        mapper.SetInputConnection(last.GetOutputPort())
        mapper._keep = (reader, last)

    core, _, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_OFF, configure=via_metaimage)
    mapper, vol, ren, win, _ = scene(raw, vtkSlitLightVolumeMapper.STREAMING_ON, configure=via_metaimage)
    with reading.caught_messages(mapper) as messages:
        assert mapper.RenderToImage(ren, vol) is None
    assert any(level == "error" and "sub-extents" in m for level, m in messages), messages
    mapper.SetStreamingMode(vtkSlitLightVolumeMapper.STREAMING_AUTO)
    with reading.caught_messages(mapper) as messages:
        out = mapper.RenderToImage(ren, vol)
    assert out is not None and not mapper.GetLastRenderStreamed()
    assert any(level == "warning" and "in core" in m for level, m in messages), messages
    assert np.array_equal(vtk_to_numpy(out.GetPointData().GetScalars()), core)


def test_an_in_core_render_after_another_mapper_streamed_the_reader_reads_it_whole(raw):
    core, _, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_OFF)
    m, vol, ren, win, reader = scene(raw, vtkSlitLightVolumeMapper.STREAMING_ON)
    assert m.RenderToImage(ren, vol) is not None and m.GetLastRenderStreamed()
    other = vtkSlitLightVolumeMapper()  # a second mapper on the same reader, in core
    other.SetInputConnection(reader.GetOutputPort())
    other.SetStreamingMode(vtkSlitLightVolumeMapper.STREAMING_OFF)
    other.SetDensityWindow(*WINDOW)
    vol2 = vtkVolume()
    vol2.SetMapper(other)
    vol2.SetProperty(vol.GetProperty())
    out = other.RenderToImage(ren, vol2)
    assert reader.GetOutput().GetExtent()[4:] == (0, DIMS[2] - 1)
    assert np.array_equal(vtk_to_numpy(out.GetPointData().GetScalars()), core)


def test_the_default_window_follows_a_change_behind_a_filter(raw, tmp_path):
    # The streamed range is kept while the pipeline stands: a reader's file changed behind
    # a filter is a new range (it was keyed on the filter's own time).
    from vtkmodules.vtkImagingCore import vtkImageShiftScale

    path, img = raw
    brighter = tmp_path / "brighter.raw"
    (vtk_to_numpy(img.GetPointData().GetScalars()).astype(np.float64) * 0.6).astype(np.uint16).tofile(brighter)

    def images(mode):
        reader = reading.raw_reader(path, DIMS, "uint16", spacing=img.GetSpacing())
        shift = vtkImageShiftScale()
        shift.SetInputConnection(reader.GetOutputPort())
        shift.SetOutputScalarTypeToFloat()
        mapper, vol, ren, win, _ = scene(raw, mode, window=None)
        mapper.SetInputConnection(shift.GetOutputPort())
        first = vtk_to_numpy(mapper.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
        reader.SetFileName(str(brighter))
        second = vtk_to_numpy(mapper.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
        return first, second, mapper

    c1, c2, _ = images(vtkSlitLightVolumeMapper.STREAMING_OFF)
    s1, s2, m = images(vtkSlitLightVolumeMapper.STREAMING_ON)
    assert m.GetLastRenderStreamed()
    assert np.array_equal(c1, s1) and np.array_equal(c2, s2)
    assert not np.array_equal(c1, c2)


def test_data_set_as_input_streams(raw):
    # SetInputData's trivial producer does not say it can give sub-extents, but its data
    # is in memory: streaming it still saves the densities, and gives the same bits.
    def as_data(mapper, vol, ren):
        mapper.SetInputData(raw[1])

    core, _, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_OFF, configure=as_data)
    streamed, m, _ = render(raw, vtkSlitLightVolumeMapper.STREAMING_ON, configure=as_data)
    assert m.GetLastRenderStreamed()
    assert np.array_equal(core, streamed)


def test_streaming_after_an_in_core_render_releases_the_whole_volume(raw):
    # VTK does not re-run a producer whose output covers a slab: the whole volume an
    # in-core render read stayed in the reader while the mapper streamed beside it.
    m, vol, ren, win, reader = scene(raw, vtkSlitLightVolumeMapper.STREAMING_OFF)
    core = vtk_to_numpy(m.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
    assert reader.GetOutput().GetExtent()[4:] == (0, DIMS[2] - 1)
    m.SetStreamingMode(vtkSlitLightVolumeMapper.STREAMING_ON)
    streamed = vtk_to_numpy(m.RenderToImage(ren, vol).GetPointData().GetScalars()).copy()
    assert m.GetLastRenderStreamed() and m.GetLastSlabCount() > 5
    ext = reader.GetOutput().GetExtent()
    assert ext[5] - ext[4] + 1 < DIMS[2] // 2
    assert np.array_equal(core, streamed)
