"""A slit-light rendering of a head beside opaque polygons, in an interactive window.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Examples/slitlight_head.py [VOLUME]
        [--frames N | --offscreen PNG] [--light-x X]

VOLUME is a MetaImage, NIfTI file or DICOM folder; none renders the embedded
phantom. The head stands on a plate with a sphere beside it (ordinary VTK
actors); the camera is parallel (the mapper intermixes opaque geometry in
perspective too; parallel is its fastest projection). Drag to rotate; the arrow keys move the
positional slit light in the camera's frame, so the shadows on the head move.

--frames N renders N frames in the window, moving the light one step to the
right each frame, and exits by itself (for tests). --offscreen PNG renders
the volume alone headless (RenderToImage: no window, no OpenGL, so no
polygons) to PNG and exits. --light-x X places the light X volume sizes to
the right of the head's centre (default -0.6: on the viewer's left).
"""
import argparse
import sys

from vtkmodules.vtkFiltersSources import vtkCubeSource, vtkSphereSource
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper, vtkRenderWindowInteractor

from slitlight import scenes

KEY_HELP = """slitlight_head: a slit-light head beside opaque polygons (parallel camera).
  Left / Right   move the light left / right
  Up / Down      move the light farther / nearer
  mouse drag     rotate (shift: pan, wheel or right drag: zoom)
  q              quit"""

WIDTH, HEIGHT = 720, 540


def camera_axes(cam):
    """The camera's right and direction of projection (unit vectors)."""
    dop = cam.GetDirectionOfProjection()
    up = cam.GetViewUp()
    right = [dop[1] * up[2] - dop[2] * up[1], dop[2] * up[0] - dop[0] * up[2], dop[0] * up[1] - dop[1] * up[0]]
    n = sum(v * v for v in right) ** 0.5
    return [v / n for v in right], dop


def move_light(light, cam, right, farther):
    """Moves the light along the camera's right and its direction of projection:
    the slit stays parallel to the view-up."""
    r, dop = camera_axes(cam)
    p = light.GetPosition()
    light.SetPosition(*(p[a] + right * r[a] + farther * dop[a] for a in range(3)))


def actor(source, colour):
    """An opaque actor of a polygonal source."""
    mapper = vtkPolyDataMapper()
    mapper.SetInputConnection(source.GetOutputPort())
    a = vtkActor()
    a.SetMapper(mapper)
    prop = a.GetProperty()
    prop.SetColor(*colour)
    prop.SetAmbient(0.25)
    prop.SetDiffuse(0.8)
    prop.SetSpecular(0.2)
    return a


def add_geometry(ren, image, cam):
    """A plate under the head and a sphere on it, on the viewer's right of
    the head and in front of it, so that it hides part of the volume."""
    b = image.GetBounds()
    c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    ext = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
    size = max(ext)
    up = cam.GetViewUp()
    right, dop = camera_axes(cam)
    half_height = 0.5 * sum(abs(up[a]) * ext[a] for a in range(3))
    thick = 0.06 * size
    plate = vtkCubeSource()  # 1.6 x 1.2 volume sizes across the view-up, thick along it
    plate.SetXLength(1.6 * size if abs(up[0]) < 0.5 else thick)
    plate.SetYLength(1.2 * size if abs(up[1]) < 0.5 else thick)
    plate.SetZLength(1.2 * size if abs(up[2]) < 0.5 else thick)
    plate.SetCenter(*(c[a] - up[a] * (half_height + 0.5 * thick) for a in range(3)))
    radius = 0.13 * size
    ball = vtkSphereSource()
    ball.SetRadius(radius)
    ball.SetThetaResolution(48)
    ball.SetPhiResolution(24)
    ball.SetCenter(*(c[a] + 0.55 * size * right[a] - 0.3 * size * dop[a] - (half_height - radius) * up[a]
                     for a in range(3)))
    actors = [actor(plate, (0.45, 0.5, 0.6)), actor(ball, (0.8, 0.25, 0.2))]
    for a in actors:
        ren.AddActor(a)
    return actors


class Scene:
    """The head, its polygons, a parallel camera and a positional slit light."""

    def __init__(self, volume=None, light_x=-0.6):
        self.image = scenes.read_volume(volume) if volume else scenes.phantom()
        window = scenes.CTHEAD_SOFT_TISSUE if volume else scenes.PHANTOM_SOFT_TISSUE
        prop, fs = scenes.paper_property(window, scattering=0.06, opacity_unit=self.image.GetSpacing()[0])
        self.ren, self.win = scenes.make_renderer(WIDTH, HEIGHT)
        self.ren.SetBackground(0.1, 0.1, 0.15)
        self.vol, self.mapper = scenes.volume_actor(self.image, prop, fs)
        self.mapper.SetDensityWindow(*window)
        self.ren.AddVolume(self.vol)
        # CThead's z = 0 is the top of the skull: view-up -z shows it upright.
        up = (0.0, 0.0, -1.0) if volume else (0.0, 0.0, 1.0)
        self.cam = scenes.look_at_volume(self.ren, self.image, up=up, fill=1.4)
        self.actors = add_geometry(self.ren, self.image, self.cam)
        self.ren.ResetCameraClippingRange()
        b = self.image.GetBounds()
        self.size = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
        self.step = 0.1 * self.size
        self.light = scenes.add_light(self.ren, position=self.cam.GetFocalPoint())
        move_light(self.light, self.cam, light_x * self.size, -1.5 * self.size)

    def report(self, what):
        x, y, z = self.light.GetPosition()
        print(f"{what}: light at ({x:.1f}, {y:.1f}, {z:.1f}), volume {self.mapper.GetLastRenderTime():.3f} s",
              flush=True)

    def write_offscreen(self, path):
        """The volume alone, headless, to an 8-bit PNG."""
        out = self.mapper.RenderToImage(self.ren, self.vol)
        if out is None:
            raise RuntimeError("the mapper rendered nothing")
        scenes.write_png(scenes.image_to_numpy(out), path)

    def interact(self, frames=0):
        """Opens the window; with frames, renders that many moving the light, then returns."""
        self.win.SetOffScreenRendering(0)
        self.win.SetWindowName("slitlight_head")
        iren = vtkRenderWindowInteractor()
        iren.SetRenderWindow(self.win)
        iren.SetInteractorStyle(vtkInteractorStyleTrackballCamera())
        moves = {"Left": (-1, 0), "Right": (1, 0), "Up": (0, 1), "Down": (0, -1)}

        def on_key(obj, _event):
            key = obj.GetKeySym()
            if key not in moves:
                return
            right, farther = moves[key]
            move_light(self.light, self.cam, right * self.step, farther * self.step)
            self.win.Render()
            self.report(key)

        left = [frames]

        def on_timer(_obj, _event):
            if left[0] <= 0:
                return
            move_light(self.light, self.cam, self.step, 0.0)
            self.win.Render()
            left[0] -= 1
            self.report(f"frame {frames - left[0]}")
            if left[0] == 0:
                iren.TerminateApp()

        iren.AddObserver("KeyPressEvent", on_key)
        print(KEY_HELP, flush=True)
        iren.Initialize()
        self.win.Render()
        self.report("first frame")
        if frames > 0:
            iren.AddObserver("TimerEvent", on_timer)
            iren.CreateRepeatingTimer(10)
        iren.Start()
        return iren


def positive_int(text):
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError("wants a positive whole number")
    return n


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("volume", nargs="?", help="a MetaImage, NIfTI file or DICOM folder (default: the phantom)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--offscreen", metavar="PNG", help="render the volume alone headless to PNG and exit")
    mode.add_argument("--frames", type=positive_int, metavar="N",
                      help="render N frames moving the light, then exit")
    parser.add_argument("--light-x", type=float, default=-0.6, metavar="X",
                        help="the light's start, X volume sizes right of the head's centre (default -0.6)")
    args = parser.parse_args(argv)

    try:
        scene = Scene(args.volume, args.light_x)
    except ValueError as e:
        print(f"slitlight_head: error: {e}", file=sys.stderr)
        return 1
    if args.offscreen:
        scene.write_offscreen(args.offscreen)
        scene.report(f"wrote {args.offscreen}")
        return 0
    scene.interact(args.frames or 0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
