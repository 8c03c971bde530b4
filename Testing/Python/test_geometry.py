"""Views and geometry: pixels map to the world as VTK's camera maps them,
anisotropic spacing is honoured, and the resliced path (other orientations)
agrees with the direct path (views perpendicular to the slice axis)."""
import numpy as np
import pytest
from vtkmodules.vtkCommonCore import vtkCommand

from slhelpers import step_property, volume_from_array

import slhelpers
from slitlight import scenes


def ball(n, spacing, centre, radius, edge=1.0):
    """A solid ball sampled on a grid of n = (nx, ny, nz) voxels with the given
    spacing, its density falling from 1 to 0 over `edge` world units."""
    z, y, x = np.meshgrid(*(np.arange(k) * s for k, s in zip(n[::-1], spacing[::-1])), indexing="ij")
    r = np.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2 + (z - centre[2]) ** 2)
    return np.clip((radius - r) / edge + 0.5, 0.0, 1.0).astype(np.float32)


def render(image, prop, width, height, azimuth=0.0, elevation=0.0, focal=None, scale=None, light=None, setup=None):
    ren, win = scenes.make_renderer(width, height)
    vol, m = slhelpers.volume_actor(image, prop)
    if setup:
        setup(vol, m)
    ren.AddVolume(vol)
    cam = scenes.look_at_volume(ren, image, azimuth=azimuth, elevation=elevation)
    if focal is not None:
        d = cam.GetDistance()
        cam.SetFocalPoint(*focal)
        dop = cam.GetDirectionOfProjection()
        cam.SetPosition(*(f - d * v for f, v in zip(focal, dop)))
    if scale is not None:
        cam.SetParallelScale(scale)
    m.SetTerminationThreshold(0.0)
    out = m.RenderToImage(ren, vol)
    return scenes.image_to_numpy(out), ren, m


def test_a_voxel_appears_where_vtk_projects_it():
    # One bright voxel; its image must centre on the pixel that VTK's own
    # world -> display transform gives, for several views.
    a = np.zeros((21, 21, 21), np.float32)
    a[13, 6, 15] = 1.0  # world (15, 6, 13) with unit spacing
    img_data = volume_from_array(a)
    prop = step_property()
    prop.GetScalarOpacity().RemoveAllPoints()  # opacity proportional to density: a smooth blob
    prop.GetScalarOpacity().AddPoint(0.0, 0.0)
    prop.GetScalarOpacity().AddPoint(1.0, 0.3)
    for azimuth, elevation in [(0, 0), (37, 0), (120, 0), (25, 30)]:
        img, ren, m = render(img_data, prop, 96, 80, azimuth, elevation, scale=14.0)
        w = img[..., 3]
        assert w.max() > 0.05
        jj, ii = np.indices(w.shape)
        ci, cj = (w * ii).sum() / w.sum(), (w * jj).sum() / w.sum()
        # VTK's camera: world -> normalized device coordinates -> pixels.
        h, wd = w.shape
        mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(wd / h, -1.0, 1.0)
        p = mat.MultiplyPoint((15.0, 6.0, 13.0, 1.0))
        x, y = (p[0] / p[3] + 1.0) * wd / 2.0, (p[1] / p[3] + 1.0) * h / 2.0
        # Display coordinates put pixel i's centre at i + 0.5. Reslicing
        # resamples the voxel once more, which may move its centroid a little.
        tol = 0.15 if elevation == 0 else 0.3
        assert ci + 0.5 == pytest.approx(x, abs=tol), (azimuth, elevation)
        assert cj + 0.5 == pytest.approx(y, abs=tol), (azimuth, elevation)
        assert m.GetLastRenderWasDirect() == (elevation == 0)


def test_anisotropic_spacing_renders_the_same_object():
    # The same ball sampled with spacing (1, 1, 1) and (1, 1, 2).
    centre, radius = (16.0, 16.0, 16.0), 10.0
    # A soft edge (4 world units), so that both grids sample the same surface.
    iso = volume_from_array(ball((33, 33, 33), (1, 1, 1), centre, radius, edge=4.0))
    aniso = volume_from_array(ball((33, 33, 17), (1, 1, 2), centre, radius, edge=4.0), spacing=(1, 1, 2))
    prop = step_property(threshold=0.5, opacity=0.2, unit=1.0, shade=True)
    a, _, _ = render(iso, prop, 64, 64, 30.0, focal=centre, scale=20.0)
    b, _, _ = render(aniso, prop, 64, 64, 30.0, focal=centre, scale=20.0)
    assert a[..., 3].max() > 0.5
    # Same silhouette area to 3 %, and close images.
    area_a, area_b = (a[..., 3] > 0.5).sum(), (b[..., 3] > 0.5).sum()
    assert area_b == pytest.approx(area_a, rel=0.03)
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.03


def test_resliced_path_agrees_with_the_direct_path():
    # A ball seen from azimuth 30 directly, and the same world scene with the
    # volume's axes permuted (its slice axis no longer the view-up), which
    # the mapper must reslice.
    centre, radius = (16.0, 16.0, 16.0), 11.0
    a3 = ball((33, 33, 33), (1, 1, 1), centre, radius)
    a3[:, :16, :] *= 0.6  # break the symmetry so that a wrong rotation shows
    direct_img = volume_from_array(a3)
    # The same world scene from a volume whose index (i, j, k) lies at world
    # (i, k, 32 - j): its data permuted, its actor rotated -90 degrees about x.
    permuted = volume_from_array(np.ascontiguousarray(np.transpose(a3[::-1], (1, 0, 2))))

    def rotate(vol, m):
        vol.SetOrigin(0.0, 0.0, 0.0)
        vol.RotateX(-90.0)  # (x, y, z) -> (x, z, -y)
        vol.SetPosition(0.0, 0.0, 32.0)

    prop = step_property(threshold=0.3, opacity=0.15, unit=1.0, shade=True)
    a, _, m1 = render(direct_img, prop, 64, 64, 30.0, focal=centre, scale=20.0)
    b, _, m2 = render(permuted, prop, 64, 64, 30.0, focal=centre, scale=20.0, setup=rotate)
    assert m1.GetLastRenderWasDirect() and not m2.GetLastRenderWasDirect()
    assert a[..., 3].max() > 0.5
    # Reslicing resamples the volume once more (and its gradients with it):
    # opacity RMSE < 0.015, shaded colour RMSE < 0.035.
    assert np.sqrt(np.mean((a[..., 3] - b[..., 3]) ** 2)) < 0.015
    assert np.sqrt(np.mean((a[..., :3] - b[..., :3]) ** 2)) < 0.035
    # A wrongly oriented volume fails by far.
    assert np.sqrt(np.mean((a[..., 3] - b[:, ::-1, 3]) ** 2)) > 0.05


def test_constant_volume_with_shading_has_no_reflection_and_no_nan():
    # A zero gradient gives no reflection (and never NaN): as in VTK, a shaded
    # sample without a normal returns only the ambient term (0 here).
    a = np.full((8, 8, 8), 0.7, np.float32)
    prop = step_property(threshold=0.5, opacity=0.3, shade=True)
    prop.SetSpecular(1.0)
    prop.SetSpecularPower(0.0)
    img, _, m = render(volume_from_array(a), prop, 16, 16)
    assert np.isfinite(img).all()
    prop.SetShade(0)
    m.Modified()
    flat, _, _ = render(volume_from_array(a), prop, 16, 16)
    # Interior pixels see no gradient: black where shaded, not where unshaded.
    assert (img[5:11, 5:11, :3] == 0.0).all()
    assert (flat[5:11, 5:11, :3] > 0.1).all()
    np.testing.assert_array_equal(img[..., 3], flat[..., 3])  # the same absorption


@pytest.mark.parametrize("shadows", [0, 1])
def test_a_scaled_volume_seen_scaled_gives_the_same_image(shadows):
    # vtkVolume::SetScale(s) with the camera scaled by s: VTK's mappers take
    # SampleDistance and ScalarOpacityUnitDistance in data units, so the
    # image must not change (opacity per world unit made it more opaque).
    from vtkmodules.vtkRenderingCore import vtkLight

    centre, radius = (16.0, 16.0, 16.0), 11.0
    a3 = ball((33, 33, 33), (1, 1, 1), centre, radius, edge=3.0)
    a3[:, :14, :] *= 0.5
    image = volume_from_array(a3)
    prop = step_property(threshold=0.2, opacity=0.1, unit=2.0, shade=True)
    images = []
    for s in (1.0, 2.5):
        ren, win = scenes.make_renderer(64, 64)
        vol, m = slhelpers.volume_actor(image, prop)
        vol.SetScale(s)
        m.SetShadows(shadows)
        m.SetSampleDistance(0.5)  # in data units
        ren.AddVolume(vol)
        cam = scenes.look_at_volume(ren, image, azimuth=25.0)
        dop = cam.GetDirectionOfProjection()
        cam.SetFocalPoint(*(s * c for c in centre))
        cam.SetPosition(*(s * c - 100.0 * s * v for c, v in zip(centre, dop)))
        cam.SetParallelScale(20.0 * s)
        light = vtkLight()
        light.SetLightTypeToSceneLight()
        light.SetPositional(0)
        light.SetFocalPoint(0.0, 0.0, 0.0)
        light.SetPosition(1.0, 0.0, 0.6)  # beside the view, in the slice planes
        ren.AddLight(light)
        ren.ResetCameraClippingRange()
        m.SetTerminationThreshold(0.0)
        images.append(scenes.image_to_numpy(m.RenderToImage(ren, vol)))
    a, b = images
    assert a[..., 3].max() > 0.5
    assert np.abs(a - b).max() < 1e-3
