"""The behaviours VTK 9.1.0's own volume tests exercise (docs/vtk-tests.md),
each on a small procedural scene of ours, held against
vtkFixedPointVolumeRayCastMapper with bench/fidelity.py's measure: our image
(Shadows off) is FP's up to discretization when RMS(ours - FP) <=
max(RMS(GPU - FP), 3 grey levels) over the union of the silhouettes and the
mean brightness is within 10%. Where FP lacks the feature (average blend,
cell data) the GPU mapper is the reference instead. Features we do not
support yet are xfail(strict=True): they flip when implemented.

SLITLIGHT_VTKTESTS_LOG=file appends every measure to that file (the numbers
in docs/features.md)."""
import json
import os

import numpy as np
import pytest

from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction, vtkPlane
from vtkmodules.vtkRenderingCore import vtkColorTransferFunction, vtkLight, vtkVolume, vtkVolumeProperty

from slhelpers import load_fidelity

pytestmark = pytest.mark.skipif(not os.environ.get("DISPLAY"), reason="needs an X display (run under xvfb-run)")

F = load_fidelity()
scenes = F.scenes
SIZE = 128
TIE = 1.05  # as test_fidelity.py: a tie with the GPU's distance does not flip on rounding
NOT_YET = "not supported yet (drop-in issue, in progress)"


# ---------------------------------------------------------------- the scene
def blobs(dtype=np.float32, scale=1000.0, offset=0.0, dims=(48, 40, 36)):
    """An asymmetric smooth volume indexed [z, y, x]: a big ball, a small dimmer
    ball up right at the back, a bar along x at the bottom; 0..1 times scale plus offset."""
    nx, ny, nz = dims
    z, y, x = np.mgrid[0:nz, 0:ny, 0:nx].astype(np.float32)

    def ball(cx, cy, cz, r, v):
        d = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
        return v * np.clip((r - d) / 3.0 + 0.5, 0.0, 1.0)

    k = nx / 48.0  # positions and sizes follow the dimensions; all zero at the borders
    bar = 0.8 * np.clip(2.5 * k - np.maximum(np.abs(y - 10 * ny / 40.0), np.abs(z - 7 * nz / 36.0)), 0, 1) \
        * (x > 5 * k) * (x < nx - 6 * k)
    a = np.maximum.reduce([ball(19 * k, 18 * ny / 40.0, 17 * nz / 36.0, 11 * k, 1.0),
                           ball(nx - 11 * k, ny - 12 * ny / 40.0, nz - 10 * nz / 36.0, 6 * k, 0.6), bar])
    a = a * scale + offset
    if np.dtype(dtype).kind in "iu":
        a = np.rint(a)
    return F.volume_from_array(a.astype(dtype))


def prop(lo=250.0, hi=750.0, max_opacity=0.8, shade=False, unit=1.0, nearest=False, material=(0.1, 0.9, 0.3, 20.0)):
    """Opacity ramp lo..hi, colour blue -> orange (colour errors show)."""
    p = F.ramp_property(lo, hi, (0.1, 0.3, 1.0), (1.0, 0.7, 0.2), max_opacity=max_opacity, shade=shade,
                        material=material, unit_distance=unit)
    if nearest:
        p.SetInterpolationTypeToNearest()
    return p


# ---------------------------------------------------------------- rendering
_keep = []  # every window lives until the process ends


def window():
    if not _keep:
        ren, win = scenes.make_renderer(SIZE, SIZE)
        win.SetMultiSamples(0)
        _keep.append((ren, win))
    return _keep[0]


def new_mapper(kind, sample_distance):
    if kind == "ours":
        m = scenes.vtkSlitLightVolumeMapper()
        m.SetShadows(0)
        # VTK's image per pixel: the default slice planes resample it (one
        # column per voxel), farther from FP than the GPU is on these small
        # volumes seen large (up to 5.5 vs 4.1 RMS).
        m.SetPlaneSamplingToPixels()
    elif kind == "fp":
        from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

        m = vtkFixedPointVolumeRayCastMapper()
        m.SetImageSampleDistance(1.0)
    else:
        from vtkmodules.vtkRenderingVolumeOpenGL2 import vtkOpenGLGPUVolumeRayCastMapper

        m = vtkOpenGLGPUVolumeRayCastMapper()
    m.SetAutoAdjustSampleDistances(0)
    m.SetSampleDistance(sample_distance)
    return m


def volume(kind, image, p, sample_distance=None, **mapper_settings):
    """A vtkVolume with a fresh mapper of `kind` (FP mappers are not reused: see
    bench/fidelity.py's Harness); mapper_settings: Set<Name>(value) calls."""
    m = new_mapper(kind, sample_distance or min(image.GetSpacing()))
    m.SetInputData(image)
    for k, v in mapper_settings.items():
        getattr(m, k)(*v) if isinstance(v, tuple) else getattr(m, k)(v)
    v = vtkVolume()
    v.SetMapper(m)
    v.SetProperty(p)
    return v


def render(build, camera=None, lights=None, window_for_ours=False, kinds=("fp", "gpu", "ours"), clipping=None):
    """{kind: (SIZE, SIZE, 3) uint8}. build(kind) -> (volumes, actors) for a fresh scene;
    camera(ren, volumes) sets the camera (default: bench/fidelity.py's parallel view of the
    first volume); lights(ren) adds lights (default: VTK's automatic headlight). Ours is
    RenderToImage's image unless window_for_ours (several volumes, geometry); clipping(cam)
    sets the camera's clipping range after the renderer's reset."""
    ren, win = window()
    out = {}
    for kind in kinds:
        ren.RemoveAllViewProps()
        ren.RemoveAllLights()
        vols, actors = build(kind)
        if camera:
            camera(ren, vols)
        else:
            scenes.look_at_volume(ren, vols[0].GetMapper().GetInput())
        if lights:
            lights(ren)
        for a in actors:
            ren.AddActor(a)
        for v in vols:
            ren.AddVolume(v)
        ren.ResetCameraClippingRange()
        if clipping:
            clipping(ren.GetActiveCamera())
        if kind == "ours" and not window_for_ours:
            assert len(vols) == 1 and not actors
            img = vols[0].GetMapper().RenderToImage(ren, vols[0])
            assert img is not None
            out[kind] = scenes.to_rgb8(scenes.image_to_numpy(img))
        else:
            win.Render()
            out[kind] = F.window_pixels(win)
    ren.RemoveAllViewProps()
    return out


def fixed_camera(build):
    """A parallel view of the bounds of FP's volume(s), the same for the three mappers (a
    camera reset on each mapper's own volume would follow a misplaced one)."""
    vols, _ = build("fp")
    b = vols[0].GetBounds()
    c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    half = 0.55 * max(b[1] - b[0], b[3] - b[2], b[5] - b[4])

    def camera(ren, vols):
        cam = ren.GetActiveCamera()
        cam.ParallelProjectionOn()
        cam.SetFocalPoint(*c)
        cam.SetPosition(c[0], c[1] - 400.0, c[2])
        cam.SetViewUp(0.0, 0.0, 1.0)
        cam.SetParallelScale(half)

    return camera


def simple(image, p, blend=None, camera=None, lights=None, **mapper_settings):
    """One volume, the same mapper settings for the three mappers."""
    if blend:
        mapper_settings[f"SetBlendModeTo{blend}"] = ()

    def build(kind):
        return [volume(kind, image, p, **mapper_settings)], []

    return render(build, camera, lights)


def _log(name, r):
    path = os.environ.get("SLITLIGHT_VTKTESTS_LOG")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps(dict(test=name, **{k: (round(v, 3) if isinstance(v, float) else v)
                                                  for k, v in r.items()})) + "\n")


def check(imgs, ref="fp", other=None, floor=None):
    """bench/fidelity.py's criterion against `ref` ("fp", or "gpu" where FP lacks the
    feature: then RMS(ours - GPU) <= 3 grey levels (or `floor`), or the other image's distance)."""
    name = os.environ.get("PYTEST_CURRENT_TEST", "?").split(" ")[0]
    if ref == "fp":
        r = F.measure(imgs)
    else:
        r = F.measure({"ours": imgs["ours"], "fp": imgs[ref], "gpu": imgs[other] if other else imgs[ref]})
    _log(name, r)
    if r["fp_mean"] < 5 or r["pixels"] < 0.03 * SIZE * SIZE:
        raise RuntimeError(f"the reference image is (nearly) empty: {r}")
    assert r["rms_ours"] <= max(TIE * r["rms_gpu"], floor or F.FLOOR), r
    assert abs(r["bright_ours"] - 1.0) <= F.BRIGHTNESS_TOLERANCE, r
    return r


# ---------------------------------------------------------------- blend modes
@pytest.mark.parametrize("blend", ["MaximumIntensity", "MinimumIntensity"])
def test_projection_blend_mode(blend):
    # TestGPURayCastBlendModes, TestMinIntensityRendering, TestGPURayCastDataTypesMIP/MinIP
    p = prop(0.0, 1000.0, 1.0)
    if blend == "MinimumIntensity":  # MinIP of a field with empty space is 0: show the low end
        p = prop(-1.0, 1000.0, 1.0)
        p.GetScalarOpacity().RemoveAllPoints()
        p.GetScalarOpacity().AddPoint(0.0, 0.2)
        p.GetScalarOpacity().AddPoint(1000.0, 1.0)
    image = blobs(offset=100.0) if blend == "MinimumIntensity" else blobs()
    check(simple(image, p, blend))


def test_switching_composite_to_mip_and_back_on_one_mapper():
    # TestGPURayCastCompositeToMIP, TestGPURayCastMIPToComposite
    image, p = blobs(), prop()
    ref = simple(image, p, "MaximumIntensity")

    def build(kind):
        v = volume(kind, image, p)
        return [v], []

    ren, _ = window()
    ours = volume("ours", image, p)
    scenes.look_at_volume(ren, image)
    m = ours.GetMapper()
    m.RenderToImage(ren, ours)  # composite first
    m.SetBlendModeToMaximumIntensity()
    ref["ours"] = scenes.to_rgb8(scenes.image_to_numpy(m.RenderToImage(ren, ours)))
    check(ref)
    m.SetBlendModeToComposite()
    back = scenes.to_rgb8(scenes.image_to_numpy(m.RenderToImage(ren, ours)))
    comp = render(build)
    assert np.array_equal(back, comp["ours"])  # as a fresh mapper's
    check(comp)


def test_additive_blend_against_the_gpu_mapper():
    # TestGPURayCastAdditive (FP's additive renders as composite: GPU is the reference).
    # The GPU's sum is grey (opacity x scalar): a grey ramp colour makes ours the same.
    p = prop(0.0, 1000.0, 0.05)
    c = p.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 0.0, 0.0, 0.0)
    c.AddRGBPoint(1000.0, 1.0, 1.0, 1.0)
    check(simple(blobs(), p, "Additive"), ref="gpu")


def test_average_blend_against_the_gpu_mapper():
    # TestGPURayCastAverageIP (FP refuses average: GPU is the reference), with AverageIPScalarRange.
    # The GPU averages opacity(s) x s (grey), ours maps the mean s through the functions: with
    # opacity 1 and a grey ramp colour both are the mean of the in-range samples.
    p = prop(0.0, 1000.0, 1.0)
    p.GetScalarOpacity().RemoveAllPoints()
    p.GetScalarOpacity().AddPoint(0.0, 1.0)
    p.GetScalarOpacity().AddPoint(1000.0, 1.0)
    c = p.GetRGBTransferFunction()
    c.RemoveAllPoints()
    c.AddRGBPoint(0.0, 0.0, 0.0, 0.0)
    c.AddRGBPoint(1000.0, 1.0, 1.0, 1.0)
    check(simple(blobs(), p, "AverageIntensity", SetAverageIPScalarRange=(200.0, 1000.0)), ref="gpu")


# ---------------------------------------------------------------- cropping and clipping
CROP_FLAGS = {"SubVolume": 0x0002000, "Fence": 0x3ebffeb, "InvertedFence": 0x4140014, "Cross": 0x0417410,
              "InvertedCross": 0x7be8bef}


@pytest.mark.parametrize("flags", list(CROP_FLAGS))
def test_cropping_region_flags(flags):
    # TestGPURayCastCropping (all five named modes), TestFixedPointRayCaster*Cropped
    image = blobs()
    planes = (12.3, 31.7, 9.3, 27.6, 8.4, 24.7)
    imgs = simple(image, prop(max_opacity=0.5), camera=lambda ren, v: scenes.look_at_volume(ren, image, 30.0, 20.0),
                  SetCropping=1, SetCroppingRegionPlanes=planes, SetCroppingRegionFlags=CROP_FLAGS[flags])
    check(imgs)


def plane(origin, normal):
    pl = vtkPlane()
    pl.SetOrigin(*origin)
    pl.SetNormal(*normal)
    return pl


@pytest.mark.parametrize("shade", [False, True])
def test_clipping_planes(shade):
    # TestGPURayCastClipping, TestGPURayCastShadedClipping, VolumePicker.py
    image = blobs()
    planes = [plane((20.0, 18.0, 17.0), (0.6, -0.5, 0.3)), plane((0.0, 0.0, 26.0), (0.0, 0.0, -1.0))]

    def build(kind):
        v = volume(kind, image, prop(shade=shade))
        for pl in planes:
            v.GetMapper().AddClippingPlane(pl)
        return [v], []

    check(render(build, camera=lambda ren, v: scenes.look_at_volume(ren, image, 25.0, 10.0)))


def test_clipping_plane_with_a_user_matrix():
    # TestGPURayCastClippingUserTransform: the planes are in world coordinates
    from vtkmodules.vtkCommonMath import vtkMatrix4x4

    image = blobs()
    mat = vtkMatrix4x4()
    for i, row in enumerate([(0.8, -0.6, 0, 10), (0.6, 0.8, 0, -5), (0, 0, 1, 3), (0, 0, 0, 1)]):
        for j, x in enumerate(row):
            mat.SetElement(i, j, x)

    def build(kind):
        v = volume(kind, image, prop())
        v.SetUserMatrix(mat)
        v.GetMapper().AddClippingPlane(plane((20.0, 15.0, 17.0), (1.0, 0.2, 0.0)))
        return [v], []

    check(render(build, fixed_camera(build)))


# ---------------------------------------------------------------- geometry
def test_intermixed_opaque_geometry():
    # TestGPURayCastVolumePolyData, TestGPURayCastRenderDepthToImage, cursor3D.py, gaussian.py
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    image = blobs()
    src = vtkSphereSource()
    src.SetCenter(30.0, 14.0, 20.0)
    src.SetRadius(7.0)
    src.SetThetaResolution(32)
    src.SetPhiResolution(32)

    def build(kind):
        pm = vtkPolyDataMapper()
        pm.SetInputConnection(src.GetOutputPort())
        a = vtkActor()
        a.SetMapper(pm)
        a.GetProperty().SetColor(0.2, 0.9, 0.3)
        a.GetProperty().LightingOff()
        return [volume(kind, image, prop(max_opacity=0.4))], [a]

    def camera(ren, vols):  # the direct path (the resliced one adds its own error: RMS 7.4 vs 6.0)
        scenes.look_at_volume(ren, image, 25.0, 0.0)

    check(render(build, camera, window_for_ours=True))


def test_several_volumes_in_one_renderer():
    # TestFixedPointRayCasterNearest/Linear (25 volumes side by side), TestGPURayCastMultiVolume*
    # (vtkMultiVolume is GPU-only: here separate, non-overlapping volumes)
    image = blobs(dims=(24, 20, 18))

    def build(kind):
        vols = []
        for i, (dx, dz) in enumerate([(0, 0), (26, 0), (0, 22), (26, 22)]):
            v = volume(kind, image, prop(shade=i % 2 == 1, max_opacity=0.3 + 0.2 * i))
            v.SetPosition(dx, 0, dz)
            vols.append(v)
        return vols, []

    def camera(ren, vols):
        scenes.look_at_volume(ren, blobs(dims=(50, 20, 40)))

    check(render(build, camera, window_for_ours=True))


RESLICED = ("a vtkVolume rotation out of the slice axis (resliced path): RMS {} vs the GPU's {} unshaded, "
            "and farther at a finer step (SampleDistance 0.5: {}); the same rotation shaded passes")


@pytest.mark.parametrize("how, shade", [
    ("origin-position", False), ("mirror", False), ("rotate", True), ("user-matrix", True),
    pytest.param("rotate", False, marks=pytest.mark.xfail(
        strict=True, raises=AssertionError, reason=RESLICED.format(7.9, 7.4, "8.9 vs 7.1"))),
    ("user-matrix", False),  # (resliced before ResliceObliqueViews became off: RMS 8.4 vs the GPU's 7.7)
    # vtkVolume scale: opacity and SampleDistance per data unit, as FP and the GPU
    # (per world unit before: SetScale(1.5) gave RMS 15.4 vs the GPU's 8.8).
    ("scale", False),
    # (per data unit along the view: with the matrix's mean scale, the cube root of its
    # determinant, SetScale(1.5, 0.8, 1.2) gave RMS 15.7 vs the GPU's 10.8)
    ("scale-anisotropic", False)])
def test_volume_matrix(how, shade):
    # TestGPURayCastVolumeRotation, TestGPURayCastOrientedVolume, TestGPURayCastVolumeScale,
    # TestGPURayCastCameraInsideTransformation, TestGPURayCastCropping (SetUserTransform)
    from vtkmodules.vtkCommonTransforms import vtkTransform

    image = blobs()

    def build(kind):
        v = volume(kind, image, prop(shade=shade))
        if how == "rotate":
            v.RotateX(30.0)
            v.RotateY(-20.0)
            v.RotateZ(15.0)
        elif how == "origin-position":
            v.SetOrigin(24.0, 20.0, 18.0)
            v.RotateZ(40.0)
            v.SetPosition(5.0, -3.0, 2.0)
        elif how == "scale":
            v.SetScale(1.5)
        elif how == "scale-anisotropic":
            v.SetScale(1.5, 0.8, 1.2)
        elif how == "mirror":  # TestGPURayCastVolumeOrientation
            v.SetScale(-1.0, 1.0, 1.0)
        else:
            t = vtkTransform()
            t.Translate(4.0, 2.0, -3.0)
            t.RotateWXYZ(35.0, 1.0, 1.0, 0.0)
            v.SetUserTransform(t)
        return [v], []

    check(render(build, fixed_camera(build)))


def test_anisotropic_spacing_and_origin():
    # TestGPURayCastVolumeScale (vtkImageChangeInformation), TestGPURayCastCameraInsideSmallSpacing
    image = blobs()
    image.SetSpacing(0.6, 1.4, 0.9)
    image.SetOrigin(-7.0, 3.0, 11.0)
    check(simple(image, prop(shade=True, unit=0.6), camera=lambda ren, v: scenes.look_at_volume(ren, image, 30.0, 20.0)))


# ---------------------------------------------------------------- camera
def perspective(angle, azimuth=30.0, elevation=15.0, distance=2.2):
    def camera(ren, vols):
        image = vols[0].GetMapper().GetInput()
        scenes.look_at_volume(ren, image, azimuth, elevation)
        cam = ren.GetActiveCamera()
        cam.ParallelProjectionOff()
        cam.SetViewAngle(angle)
        fp, pos = np.array(cam.GetFocalPoint()), np.array(cam.GetPosition())
        r = 0.5 * np.linalg.norm(np.subtract(image.GetBounds()[1::2], image.GetBounds()[0::2]))
        cam.SetPosition(*(fp + (pos - fp) / np.linalg.norm(pos - fp) * distance * r))

    return camera


@pytest.mark.parametrize("angle", [30.0, 60.0])
def test_perspective_camera(angle):
    # TestGPURayCastPerspectiveParallel, TestGPURayCastCameraInsideClipping (SetViewAngle)
    check(simple(blobs(), prop(shade=True), camera=perspective(angle)))


def test_camera_inside_the_volume():
    # TestGPURayCastCameraInside, ...CameraInsideTransformation, ...CameraInsideSmallSpacing
    image = blobs()

    def camera(ren, vols):
        cam = ren.GetActiveCamera()
        cam.ParallelProjectionOff()
        cam.SetViewAngle(60.0)
        cam.SetPosition(30.0, 4.0, 14.0)  # inside the bounds, in front of the big ball
        cam.SetFocalPoint(19.0, 18.0, 17.0)
        cam.SetViewUp(0.0, 0.0, 1.0)

    check(simple(image, prop(max_opacity=0.5), camera=camera))


@pytest.mark.parametrize("distance", [0.5, 2.0])
def test_sample_distance(distance):
    # TestGPURayCastMapperSampleDistance, TestGPUVolumeRayCastMapper. A sharp opaque surface,
    # whose rings follow the step (at 0.5, ours at 1 gives RMS 20.9 against the GPU's 15.6).
    check(simple(blobs(), prop(400.0, 600.0, 1.0), sample_distance=distance))


@pytest.mark.parametrize("distance", [2.0, 4.0])
def test_image_sample_distance(distance):
    # TestGPURayCastImageSampleXY (AutoAdjustSampleDistances off); the GPU mapper takes it too
    check(simple(blobs(), prop(), SetImageSampleDistance=distance))


# ---------------------------------------------------------------- data
def test_cell_data_against_the_gpu_mapper():
    # TestGPURayCastCellData, TestGPURayCastMultiVolumeCellData, TestGPURayCastVolumeGhostArraysCellData
    # FP refuses cell scalars: GPU is the reference, FP on the same values as points at the
    # cell centres gives the "discretization" distance.
    points = blobs()
    from vtkmodules.util.numpy_support import vtk_to_numpy

    a = numpy_to_vtk(vtk_to_numpy(points.GetPointData().GetScalars()).copy(), deep=1)
    cells = vtkImageData()
    d = points.GetDimensions()
    cells.SetDimensions(d[0] + 1, d[1] + 1, d[2] + 1)
    cells.SetOrigin(-0.5, -0.5, -0.5)
    cells.GetCellData().SetScalars(a)
    p = prop()

    def build(kind):
        return [volume(kind, points if kind == "fp" else cells, p)], []

    check(render(build, camera=lambda ren, v: scenes.look_at_volume(ren, points, 30.0, 20.0)), ref="gpu", other="fp")



def as_cells(points):
    """The same values as cell scalars of a grid one point larger, origin half a voxel back:
    the cell centres are the points' positions."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    cells = vtkImageData()
    d = points.GetDimensions()
    cells.SetDimensions(d[0] + 1, d[1] + 1, d[2] + 1)
    cells.SetOrigin(-0.5, -0.5, -0.5)
    cells.GetCellData().SetScalars(numpy_to_vtk(vtk_to_numpy(points.GetPointData().GetScalars()).copy(), deep=1))
    return cells


@pytest.mark.parametrize("elevation", [0.0, 20.0])
def test_cell_data_renders_as_the_same_values_at_the_cell_centres(elevation):
    # Data filling its box (its top slice seen): a slice read past the cells' last one (as
    # one merge did: the point count of slices) adds a face half a voxel out, or garbage.
    points = filled()
    cells = as_cells(points)

    ren, _ = window()

    def ours(image):
        ren.RemoveAllViewProps()
        v = volume("ours", image, prop(300.0, 800.0, 0.3))
        ren.AddVolume(v)
        scenes.look_at_volume(ren, points, 30.0, elevation)
        ren.ResetCameraClippingRange()
        img = scenes.to_rgb8(scenes.image_to_numpy(v.GetMapper().RenderToImage(ren, v))).astype(int)
        ren.RemoveAllViewProps()
        return img

    at_points, at_cells = ours(points), ours(cells)
    diff = np.abs(at_cells - at_points)
    assert at_points.mean() > 5
    assert diff.max() <= 1, (diff.max(), int((diff > 1).sum()))

def filled(dims=(40, 36, 32)):
    """A smooth field non-zero everywhere, as a wavelet: its box's faces are seen."""
    nx, ny, nz = dims
    z, y, x = np.mgrid[0:nz, 0:ny, 0:nx].astype(np.float32)
    a = 500.0 + 250.0 * np.sin(x / 5.0) * np.cos(y / 7.0) + 200.0 * np.sin((x + z) / 9.0)
    return F.volume_from_array(a.astype(np.float32))


FILLED_RESLICED = ("data filling its box, seen out of the slice planes (resliced path): the box's faces come out "
                   "as staircases (RMS 6.5 vs the GPU's 5.4; 1347 pixels off FP by > 30 levels, the GPU's 808)")


@pytest.mark.parametrize("elevation", [0.0, 20.0])  # 20: tilted planes in place (resliced: FILLED_RESLICED)
def test_data_filling_its_bounds(elevation):
    # TestGPUVolumeRayCastMapper, TestGPURayCastClipping, TestGPURayCastVolumeUpdate (vtkRTAnalyticSource)
    image = filled()
    check(simple(image, prop(300.0, 800.0, 0.3), camera=lambda ren, v: scenes.look_at_volume(ren, image, 30.0, elevation)))


def test_scalar_mode_and_select_scalar_array():
    # TestGPURayCastChangedArray, TestGPURayCastTransfer2DYScalars
    from vtkmodules.util.numpy_support import vtk_to_numpy

    image = blobs()
    values = vtk_to_numpy(image.GetPointData().GetScalars())
    image.GetPointData().GetScalars().SetName("first")
    second = numpy_to_vtk(np.ascontiguousarray(values[::-1]), deep=1)  # the volume turned half round
    second.SetName("second")
    image.GetPointData().AddArray(second)
    check(simple(image, prop(), SetScalarMode=3, SelectScalarArray="second"))  # 3: point field data


@pytest.mark.parametrize("dtype", ["uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"])
def test_scalar_types_mip(dtype):
    # TestGPURayCastDataTypesMIP/MinIP, TestGPURayCastNearestDataTypesMIP
    signed = np.dtype(dtype).kind in "if"
    scale = 250.0 if dtype == "uint8" else 1000.0
    offset = -500.0 if signed and dtype != "uint8" else 0.0
    p = prop(offset + 0.1 * scale, offset + scale, 1.0)
    check(simple(blobs(dtype, scale, offset), p, "MaximumIntensity"))


NEAREST_RESLICED = ("nearest interpolation seen out of the slice planes (tilted planes): RMS 38.6 vs the GPU's 30.1 "
                    "(24x20x18 voxels, azimuth 30, elevation 20; 65.9 while tilted planes ignored nearest); the "
                    "rays' sampling phase at a step of one big voxel: at SampleDistance 0.5 it passes (18.3 vs 24.3)")


@pytest.mark.parametrize("nearest, azimuth, elevation, step", [
    (False, 0.0, 0.0, None), (True, 0.0, 0.0, None),
    (True, 30.0, 20.0, 0.5),  # (RMS 18.3 vs the GPU's 24.3; 65.9 while tilted planes ignored nearest)
    pytest.param(True, 30.0, 20.0, None,
                 marks=pytest.mark.xfail(strict=True, raises=AssertionError, reason=NEAREST_RESLICED))])
def test_interpolation_type(nearest, azimuth, elevation, step):
    # TestFixedPointRayCasterNearest / TestFixedPointRayCasterLinear, on big voxels (24x20x18).
    # FP's nearest truncates its fixed-point position (no + 0.5 in
    # vtkFixedPointVolumeRayCastMapper.cxx): its voxel i covers [i, i + 1), the GPU's and ours
    # [i - 0.5, i + 0.5); FP's volume is moved by half a voxel to compare the voxels alike.
    image = blobs(dims=(24, 20, 18))
    fp_image = blobs(dims=(24, 20, 18))
    if nearest:
        fp_image.SetOrigin(-0.5, -0.5, -0.5)
    p = prop(400.0, 600.0, 1.0, nearest=nearest)

    def build(kind):
        return [volume(kind, fp_image if kind == "fp" else image, p, sample_distance=step)], []

    check(render(build, camera=lambda ren, v: scenes.look_at_volume(ren, image, azimuth, elevation)))


CLIPPED = ("the cut face at the near plane: RMS {} vs the GPU's {}, brightness {} x FP (GPU {}); "
           "unclipped ours was 2.8x FP's brightness. The first sample's phase at the plane (entry phase)?")


@pytest.mark.parametrize("perspective", [
    pytest.param(False, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                                reason=CLIPPED.format(20.6, 17.9, 1.18, 1.12))),
    pytest.param(True, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                               reason=CLIPPED.format(24.7, 17.8, 1.28, 1.11)))],
    ids=["parallel", "perspective"])
def test_the_camera_clipping_range_cuts_the_volume(perspective):
    # TestGPURayCastCameraInside*, TestGPURayCastClipping's camera: VTK's ray casters start each
    # ray at the near plane and stop it at the far one. The near plane 3 units before the
    # volume's centre, the far one 9 behind: a slab of the balls (ours drew them whole).
    image = blobs()

    def camera(ren, vols):
        cam = scenes.look_at_volume(ren, image, 30.0, 10.0)
        if perspective:
            cam.ParallelProjectionOff()
            cam.SetViewAngle(20.0)

    def clipping(cam):
        d = cam.GetDistance()
        cam.SetClippingRange(d - 3.0, d + 9.0)

    p = prop(shade=True)
    imgs = render(lambda kind: ([volume(kind, image, p)], []), camera, clipping=clipping)
    whole = render(lambda kind: ([volume(kind, image, p)], []), camera, kinds=("ours",))["ours"]
    check(imgs)
    assert np.abs(imgs["ours"].astype(int) - whole.astype(int)).mean() > 5  # (the cut shows)


def test_many_point_colour_function_on_labels():
    # TestGPURayCastLargeColorTransferFunction (hundreds of colour points, nearest; FP's volume
    # moved by half a voxel, see test_interpolation_type)
    rng = np.random.default_rng(7)
    z, y, x = np.mgrid[0:36, 0:40, 0:48]
    labels = ((x // 4) + 12 * (y // 5) + 96 * (z // 6)).astype(np.uint16)  # 0..575, blocks of 4x5x6
    image = F.volume_from_array(labels)
    p = vtkVolumeProperty()
    o = vtkPiecewiseFunction()
    c = vtkColorTransferFunction()
    for v in range(576):  # every third label opaque, the others empty; a random colour each
        o.AddPoint(v, 1.0 if v % 3 == 0 else 0.0)
        c.AddRGBPoint(v, *rng.random(3))
    p.SetScalarOpacity(o)
    p.SetColor(c)
    p.SetInterpolationTypeToNearest()
    fp_image = F.volume_from_array(labels, origin=(-0.5, -0.5, -0.5))

    def build(kind):
        return [volume(kind, fp_image if kind == "fp" else image, p)], []

    check(render(build, camera=lambda ren, v: scenes.look_at_volume(ren, image, 30.0, 0.0)))


def test_input_update_between_renders():
    # TestGPURayCastVolumeUpdate, TestSmartVolumeMapperVolumeUpdate
    from vtkmodules.util.numpy_support import vtk_to_numpy

    image = blobs()
    ren, _ = window()
    p = prop()
    v = volume("ours", image, p)
    scenes.look_at_volume(ren, image)
    v.GetMapper().RenderToImage(ren, v)
    arr = vtk_to_numpy(image.GetPointData().GetScalars())
    arr[:] = arr.reshape(36, 40, 48)[:, :, ::-1].ravel()  # mirror x in place
    image.Modified()
    imgs = simple(image, p)
    imgs["ours"] = scenes.to_rgb8(scenes.image_to_numpy(v.GetMapper().RenderToImage(ren, v)))
    check(imgs)


# ---------------------------------------------------------------- shading and lights
def test_opacity_unit_distance():
    # TestGPUVolumeRayCastMapper, TestGPURayCastCameraInsideSmallSpacing
    check(simple(blobs(), prop(max_opacity=0.3, unit=4.0)))


def _light_components(scale, specular_colour):
    """TestFixedPointRayCastLightComponents: a headlight with a black ambient, grey diffuse and
    blue specular colour; SpecularPower 128. `scale` multiplies the volume's voxels per unit."""
    def lights(ren):
        l = vtkLight()
        l.SetAmbientColor(0.0, 0.0, 0.0)
        l.SetDiffuseColor(0.5, 0.5, 0.5)
        l.SetSpecularColor(*specular_colour)
        l.SetLightTypeToHeadlight()
        ren.AddLight(l)

    dims = tuple(int(round(d * scale)) for d in (48, 40, 36))
    p = prop(shade=True, material=(0.2, 0.8, 1.0, 128.0), unit=float(scale))
    return simple(blobs(dims=dims), p, lights=lights)


def _specular_blue(scale):
    """Mean blue each mapper's specular adds (blue specular light minus black)."""
    on, off = _light_components(scale, (0.0, 0.0, 1.0)), _light_components(scale, (0.0, 0.0, 0.0))
    return {k: on[k][..., 2].astype(float).mean() - off[k][..., 2].astype(float).mean() for k in on}


def test_light_components():
    # At SpecularPower 128 the highlight on these balls is narrower than a voxel. Resolved
    # (the same scene with 3x the voxels a unit) our image passes FP's criterion.
    check(_light_components(3, (0.0, 0.0, 1.0)))


def test_a_highlight_narrower_than_a_voxel_converges_to_fps():
    # On the original 48x40x36 voxels our specular was half FP's (3.2 vs 6.4 grey levels of blue;
    # the GPU's 1.9): FP shades its voxels and interpolates the shaded values, which spreads a
    # highlight narrower than a voxel over the voxel's neighbourhood; we (and the GPU)
    # interpolate the gradient and shade the sample. Measured ours / FP: 0.50, 0.71 at 2x the
    # voxels, 0.96 at 4x. So: between the GPU's and FP's unresolved, FP's within 10% resolved.
    coarse, fine = _specular_blue(1), _specular_blue(4)
    assert coarse["gpu"] <= coarse["ours"] <= coarse["fp"], coarse
    assert abs(fine["ours"] / fine["fp"] - 1.0) <= 0.10, fine


def test_light_kit_on_an_opaque_surface():
    # TestGPURayCastVolumeLightKit
    from vtkmodules.vtkRenderingCore import vtkLightKit

    p = prop(300.0, 500.0, 1.0, shade=True, material=(0.2, 0.7, 0.4, 15.0))
    check(simple(blobs(), p, lights=lambda ren: vtkLightKit().AddLightsToRenderer(ren),
                 camera=lambda ren, v: scenes.look_at_volume(ren, v[0].GetMapper().GetInput(), 30.0, 20.0)))


def test_positional_light():
    # TestGPURayCastPositionalLights (FP: a positional light shades as a directional one)
    def lights(ren):
        cam = ren.GetActiveCamera()
        l = vtkLight()
        l.SetLightTypeToSceneLight()
        l.SetPositional(1)
        l.SetConeAngle(180.0)
        fp = np.array(cam.GetFocalPoint())
        l.SetPosition(*(fp + np.array([-60.0, -200.0, 40.0])))
        l.SetFocalPoint(*fp)
        ren.AddLight(l)

    check(simple(blobs(), prop(300.0, 500.0, 1.0, shade=True), lights=lights))


def test_final_color_window_level():
    # TestFinalColorWindowLevel, TestSmartVolumeMapperWindowLevel. The GPU mapper has no final
    # window / level: with L = W / 2 the formula is clamp(c / W), applied to its 8-bit image.
    image, p, w = blobs(), prop(), 0.6

    def build(kind):
        v = volume(kind, image, p)
        if kind != "gpu":
            v.GetMapper().SetFinalColorWindow(w)
            v.GetMapper().SetFinalColorLevel(w / 2)
        return [v], []

    imgs = render(build)
    imgs["gpu"] = np.clip(np.rint(imgs["gpu"] / w), 0, 255).astype(np.uint8)
    check(imgs)


# ---------------------------------------------------------------- not supported yet
def gradient_opacity(p):
    """Keeps the flat insides, removes the steep surfaces (gradient magnitude in scalar units per mean voxel)."""
    g = vtkPiecewiseFunction()
    g.AddPoint(0.0, 1.0)
    g.AddPoint(60.0, 1.0)
    g.AddPoint(200.0, 0.0)
    p.SetGradientOpacity(g)
    return p


# (shaded was 0.57x FP's brightness until flat voxels took their normals from
# 2-3 voxels away as FP does: SlitLightVolumePrep.h FlatVoxelDirection)
@pytest.mark.parametrize("shade", [False, True])
def test_gradient_opacity(shade):
    # TestGPURayCastGradientOpacity, TestGPURayCastGradientOpacityLight, TestFixedPointRayCasterNearest
    check(simple(blobs(), gradient_opacity(prop(200.0, 1000.0, 0.3, shade=shade))))


def components(n, dtype=np.float32):
    """n components of blobs-like volumes: the big ball, the bar, the small ball, a ramp in x."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    base = vtk_to_numpy(blobs().GetPointData().GetScalars()).reshape(36, 40, 48)
    z, y, x = np.mgrid[0:36, 0:40, 0:48].astype(np.float32)
    parts = [base * (x < 30), base * (x >= 30), base[:, ::-1, :], 1000.0 * x / 47.0][:n]
    a = np.stack(parts, axis=-1).astype(dtype)
    img = vtkImageData()
    img.SetDimensions(48, 40, 36)
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(a.reshape(-1, n)), deep=1))
    return img


def _component_prop(n, independent):
    p = prop()
    p.SetIndependentComponents(int(independent))
    if independent:
        for i, rgb in enumerate([(1, 0.2, 0.2), (0.2, 1, 0.2), (0.2, 0.3, 1), (1, 1, 0.3)][:n]):
            o = vtkPiecewiseFunction()
            o.AddPoint(250.0, 0.0)
            o.AddPoint(750.0, 0.6)
            c = vtkColorTransferFunction()
            c.AddRGBPoint(0.0, *rgb)
            c.AddRGBPoint(1000.0, *rgb)
            p.SetScalarOpacity(i, o)
            p.SetColor(i, c)
            p.SetComponentWeight(i, (1.0, 0.5, 0.8, 0.3)[i])
    return p


@pytest.mark.parametrize("n, shade", [(2, False), (3, False), (4, False), (2, True), (3, True)])
def test_independent_components_with_weights(n, shade):
    # TestGPURayCastTwo/ThreeComponentsIndependent, TestGPURayCastIndependentComponent.py,
    # TestFixedPointRayCasterNearest's independent rows: each component through its own
    # functions, weight and (shaded) material, combined as FP (the GPU mapper combines
    # otherwise: RMS 17-161 to FP here, ours 6-18).
    p = _component_prop(n, True)
    if shade:
        for c, (ambient, diffuse, specular, power) in enumerate(
                [(0.1, 0.9, 0.3, 20.0), (0.3, 0.6, 0.0, 10.0), (0.2, 0.7, 0.6, 40.0)][:n]):
            p.SetShade(c, 1)
            p.SetAmbient(c, ambient)
            p.SetDiffuse(c, diffuse)
            p.SetSpecular(c, specular)
            p.SetSpecularPower(c, power)
    r = check(simple(components(n), p))
    # a stated bound, as the GPU's distance is lax here (measured 6.3, 7.9, 17.6; 7.9, 11.2)
    assert r["rms_ours"] <= {(2, False): 7.5, (3, False): 9.5, (4, False): 21.0, (2, True): 9.5,
                             (3, True): 13.5}[(n, shade)], r


def fp_drops_blocks(imgs):
    """FP 9.1's dependent-component path leaves out whole blocks of the volume
    (rectangular cuts; measured 0.73x and 0.80x the GPU's brightness here, and 0.75x FP's
    own one-component image of the same data given as both components, which the GPU and
    we match within 0.3%): the GPU mapper is the reference. Asserted, so that a fixed FP
    is noticed (then compare with it again)."""
    r = F.measure({"ours": imgs["fp"], "fp": imgs["gpu"], "gpu": imgs["gpu"]})
    _log("fp_vs_gpu", r)
    assert r["bright_ours"] < 0.9, r


def test_two_dependent_components():
    # TestGPURayCastTwoComponentsDependent: colour from component 0, opacity from component 1.
    # RMS 3.9 to the GPU: the GPU interpolates component 0, then looks up its colour; we
    # interpolate the voxels' colours (docs/model.md). The difference lies in the one image
    # column where component 0 drops from 1000 to 0 as component 1 rises: allowed 4.5.
    imgs = simple(components(2), _component_prop(2, False))
    fp_drops_blocks(imgs)
    check(imgs, ref="gpu", floor=4.5)


def rgba_blobs():
    """uchar RGBA: the colour runs with x, y and z, the alpha is blobs()."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    base = vtk_to_numpy(blobs().GetPointData().GetScalars()).reshape(36, 40, 48)
    z, y, x = np.mgrid[0:36, 0:40, 0:48]
    rgba = np.stack([255 * x / 47, 255 * y / 39, 255 * z / 35, base * 0.255], axis=-1).astype(np.uint8)
    img = vtkImageData()
    img.SetDimensions(48, 40, 36)
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(rgba.reshape(-1, 4)), deep=1))
    return img


def test_four_dependent_components_rgba():
    # TestGPURayCastFourComponentsComposite, TestFixedPointRayCasterNearest (RGBA rows)
    p = prop(60.0, 190.0, 0.8)
    p.IndependentComponentsOff()
    imgs = simple(rgba_blobs(), p)
    fp_drops_blocks(imgs)
    check(imgs, ref="gpu")  # (uchar: FP takes value / 256, we value / 255)


@pytest.mark.parametrize("blend", ["MaximumIntensity", "MinimumIntensity"])
def test_four_dependent_components_projection(blend):
    # TestGPURayCastFourComponentsMIP/MinIP: the colour of the sample of the
    # maximum (minimum) alpha. MIP: FP drops blocks again (GPU 0.84 here); MinIP
    # against FP (12.95 / 13.10).
    p = prop(0.0, 255.0, 1.0)
    p.IndependentComponentsOff()
    if blend == "MinimumIntensity":
        o = p.GetScalarOpacity()
        o.RemoveAllPoints()
        o.AddPoint(0.0, 1.0)
        o.AddPoint(255.0, 0.2)
    imgs = simple(rgba_blobs(), p, blend=blend)
    if blend == "MaximumIntensity":
        fp_drops_blocks(imgs)
        check(imgs, ref="gpu")
    else:
        check(imgs)


# ---------------------------------------------------------------- flat insides
@pytest.mark.parametrize("edge, light", [(1.0, "head"), (1.0, "side"), (3.0, "side")])
def test_flat_insides_are_shaded_as_fp_shades_them(edge, light):
    # A ball whose inside is constant (a segmentation, a label map, a
    # saturated CT value) behind an edge `edge` voxels wide. Its central
    # differences vanish inside; FP takes those voxels' normals from 2, then
    # 3 voxels away. Without that rule the shaded image was 0.74-0.86x FP's
    # brightness (1-voxel edge), and sharp-edged phantoms darker still.
    z, y, x = np.mgrid[0:36, 0:40, 0:48].astype(np.float32)
    d = np.sqrt((x - 24) ** 2 + (y - 20) ** 2 + (z - 18) ** 2)
    a = 1000.0 * np.clip((13.0 - d) / edge + 0.5, 0.0, 1.0)
    image = F.volume_from_array(a.astype(np.float32))
    p = prop(0.0, 1000.0, max_opacity=0.3, shade=True)

    def lights(ren):
        if light == "side":
            from vtkmodules.vtkRenderingCore import vtkLight
            l = vtkLight()
            l.SetLightTypeToSceneLight()
            l.SetPositional(0)
            l.SetFocalPoint(24.0, 20.0, 18.0)
            l.SetPosition(124.0, -30.0, 18.0)
            ren.AddLight(l)

    check(simple(image, p, lights=lights if light == "side" else None))
