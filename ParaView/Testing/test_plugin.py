"""The plugin loads, "Slit Light" renders a volume in ParaView as the mapper
does outside ParaView, and its properties reach the mapper."""
import numpy as np
import pytest

from slitlight import scenes, vtkSlitLightVolumeMapper
import pvscene

# Stated bound: ParaView's image and the plain VTK one are the same mapper on
# the same data, camera and lights, so they must be equal (measured: 0 grey
# levels in every scene here).
MAX_GREY = 0


@pytest.fixture(scope="module")
def phantom():
    image = scenes.phantom(dims=(64, 64, 57), spacing=(4.0, 4.0, 4.0))
    return image, pvscene.write_vti(image, "phantom")


def phantom_scene(phantom, **options):
    """The phantom's soft tissue seen in the project's native view (view-up the slice axis)."""
    image, vti = phantom
    return pvscene.Scene(vti, scenes.PHANTOM_SOFT_TISSUE, camera=pvscene.camera_of(image), **options)


def lit_fraction(rgb):
    return float((rgb.max(axis=2) > 10).mean())


def test_representation_is_offered(phantom):
    with pvscene.Scene(phantom[1], scenes.PHANTOM_SOFT_TISSUE) as scene:
        scene.render("offered")
        assert "Slit Light" in scene.display.Representation.Available
        assert "Volume" in scene.display.Representation.Available
        assert scene.mapper().GetClassName() == "vtkSlitLightVolumeMapper"


def test_phantom_matches_mapper_outside_paraview(phantom):
    """ParaView's default lights (its light kit), shaded, shadows on."""
    with phantom_scene(phantom) as scene:
        got = scene.render("phantom_kit")
        assert lit_fraction(got) > 0.1, "the volume is not in the image"
        pvscene.assert_matches(got, scene.reference(phantom[0]), "phantom, light kit", MAX_GREY)


def test_shadows_of_a_side_light(phantom):
    """A scene light beside the view (in the slice planes) is the shadow
    light by default; shadows on darken what lies behind the skin as seen
    from it, off they do not, and both equal the mapper outside ParaView."""
    with phantom_scene(phantom, light_kit=False) as scene:
        scene.add_side_light(azimuth_deg=70.0)
        scene.display.Shadows = 1
        on = scene.render("phantom_side_shadows")
        pvscene.assert_matches(on, scene.reference(phantom[0]), "phantom, side light, shadows", MAX_GREY)
        scene.display.Shadows = 0
        off = scene.render("phantom_side_noshadows")
        pvscene.assert_matches(off, scene.reference(phantom[0], Shadows=0), "phantom, side light, no shadows",
                               MAX_GREY)
        darker = off.astype(int).max(axis=2) - on.astype(int).max(axis=2)
        shadowed = (darker >= 20).mean()
        print(f"shadows: {shadowed:.1%} of the pixels darker by 20 or more, brightest gain {-darker.min()}")
        assert shadowed > 0.05, f"shadows darken only {shadowed:.1%} of the image by 20 grey levels"
        assert darker.min() >= 0, "shadows made a pixel brighter"


def test_properties_reach_the_mapper(phantom):
    with phantom_scene(phantom) as scene:
        d = scene.display
        d.Shadows, d.SlitLightIndex, d.NumberOfThreads = 0, 2, 1
        d.Preset = "Fast"
        d.DensityWindow = [700.0, 1300.0]
        scene.render("properties")
        m = scene.mapper()
        assert (m.GetShadows(), m.GetSlitLightIndex(), m.GetNumberOfThreads()) == (0, 2, 1)
        assert m.GetDensityWindow() == (700.0, 1300.0)
        fast = vtkSlitLightVolumeMapper()
        fast.SetPresetToFast()
        assert (m.GetSamplesPerVoxel(), m.GetImageSampleDistance()) == (
            fast.GetSamplesPerVoxel(), fast.GetImageSampleDistance())
        assert m.GetScatteringFunction() is None
        lo, hi = scenes.PHANTOM_SOFT_TISSUE
        d.ScatteringPoints = [lo, 0.0, lo + 60.0, 0.5, hi, 0.5]
        scene.render("properties_scattering")
        f = m.GetScatteringFunction()
        assert f is not None and f.GetSize() == 3 and f.GetValue(hi) == 0.5
        d.ScatteringPoints = []
        scene.render("properties_scattering_off")
        assert m.GetScatteringFunction() is None


def test_scattering_function_image(phantom):
    """The paper's f_s set as ScatteringPoints gives the mapper's image with that f_s."""
    with phantom_scene(phantom, shade=False) as scene:
        plain = scene.render("phantom_noshade")
        _, fs = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, scattering=0.8)
        points = []
        for i in range(fs.GetSize()):
            node = [0.0] * 4
            fs.GetNodeValue(i, node)
            points += node[:2]
        scene.display.ScatteringPoints = points
        got = scene.render("phantom_scattering")
        pvscene.assert_matches(got, scene.reference(phantom[0], scattering=fs), "phantom, f_s 0.8", MAX_GREY)
        change = pvscene.difference(got, plain)[0]
        print(f"f_s 0.8 changed the unshaded image by up to {change} grey levels")
        assert change > 20, "the scattering function changed nothing"


def test_real_ct():
    path = scenes.data_file("cthead_128x128x113.mhd")
    if path is None:
        pytest.skip(f"real CT absent: no cthead_128x128x113.mhd in {scenes.DATA_DIR}")
    image = scenes.read_volume(path)
    vti = pvscene.write_vti(image, "cthead")
    camera = pvscene.camera_of(image, azimuth=20.0, up=(0.0, 0.0, -1.0))  # CThead's z runs downwards
    with pvscene.Scene(vti, scenes.CTHEAD_BONE, camera=camera, opacity_unit=2.0) as scene:
        scene.add_side_light(azimuth_deg=60.0)
        got = scene.render("cthead_bone")
        assert lit_fraction(got) > 0.1, "the head is not in the image"
        pvscene.assert_matches(got, scene.reference(image), "CThead bone, light kit + side light", MAX_GREY)


@pytest.mark.parametrize("shade", [True, False])
def test_brightness_beside_paraviews_volume(phantom, shade):
    """Under ParaView's light kit, "Slit Light" with shadows off is as bright
    as ParaView's own "Volume" by its ray-cast mapper
    (vtkFixedPointVolumeRayCastMapper, which this mapper follows)."""
    tag = "shaded" if shade else "unshaded"
    with phantom_scene(phantom, shade=shade) as scene:
        scene.display.Shadows = 0
        ours = scene.render(f"brightness_slitlight_{tag}").astype(float)
        scene.display.Shadows = 1
        shadowed = scene.render(f"brightness_slitlight_shadows_{tag}").astype(float)
        scene.display.Representation = "Volume"
        gpu = scene.render(f"brightness_volume_{tag}").astype(float)
        scene.display.VolumeRenderingMode = "Ray Cast Only"
        fp = scene.render(f"brightness_volume_raycast_{tag}").astype(float)
    mask = fp.max(axis=2) > 10
    mean = lambda rgb: rgb[mask].mean()
    ratio = mean(ours) / mean(fp)
    print(f"brightness {tag}, light kit: Slit Light / ray cast {ratio:.3f}, / GPU {mean(ours) / mean(gpu):.3f}; "
          f"with shadows / ray cast {mean(shadowed) / mean(fp):.3f}")
    assert 0.95 < ratio < 1.05


def test_volume_rendering_properties_shown_again(phantom):
    """Volume's properties reach Slit Light (Shade set sets both); the
    SlitLight... copies the GUI shows for Slit Light set it alone."""
    with phantom_scene(phantom, shade=True) as scene:
        d = scene.display
        scene.render("shared_shade")
        prop = scene.display.GetClientSideObject().GetActiveRepresentation().GetActor().GetProperty()
        assert d.SlitLightShade == 1 and prop.GetShade() == 1
        d.Shade = 0
        scene.render("shared_noshade")
        assert d.SlitLightShade == 0 and prop.GetShade() == 0
        d.SlitLightShade = 1
        d.SlitLightScalarOpacityUnitDistance = 8.0
        scene.render("shared_own")
        assert prop.GetShade() == 1 and prop.GetScalarOpacityUnitDistance() == 8.0
        assert d.Shade == 0, "the one-way share changed Volume's own Shade"
