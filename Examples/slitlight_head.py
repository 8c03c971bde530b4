"""A slit-light rendering of a head in an interactive window.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Examples/slitlight_head.py [volume.mhd]

Drag to rotate; the arrow keys move the slit light so that the shadows move.
With --offscreen PNG it renders one frame to PNG without a window instead.
"""
import argparse

from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
from vtkmodules.vtkRenderingCore import vtkRenderWindowInteractor

from slitlight import scenes


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("volume", nargs="?", help="a MetaImage, NIfTI file or DICOM folder (default: the phantom)")
    parser.add_argument("--offscreen", metavar="PNG", help="render one frame headless to PNG and exit")
    args = parser.parse_args()

    image = scenes.read_volume(args.volume) if args.volume else scenes.phantom()
    window = scenes.CTHEAD_SOFT_TISSUE if args.volume else scenes.PHANTOM_SOFT_TISSUE
    prop, fs = scenes.paper_property(window, scattering=0.06, opacity_unit=image.GetSpacing()[0])
    ren, win = scenes.make_renderer(512, 512)
    vol, mapper = scenes.volume_actor(image, prop, fs)
    mapper.SetDensityWindow(*window)
    ren.AddVolume(vol)
    cam = scenes.look_at_volume(ren, image, up=(0, 0, -1) if args.volume else (0, 0, 1))
    c = cam.GetFocalPoint()
    b = image.GetBounds()
    size = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    light = scenes.add_light(ren, position=(c[0] - 0.6 * size, c[1] - 1.5 * size, c[2]))

    if args.offscreen:
        out = mapper.RenderToImage(ren, vol)
        scenes.write_png(scenes.image_to_numpy(out), args.offscreen)
        print(f"wrote {args.offscreen}")
        return

    win.SetOffScreenRendering(0)
    iren = vtkRenderWindowInteractor()
    iren.SetRenderWindow(win)
    iren.SetInteractorStyle(vtkInteractorStyleTrackballCamera())

    def on_key(obj, _event):
        x, y, z = light.GetPosition()
        step = 0.1 * size
        moves = {"Left": (-step, 0), "Right": (step, 0), "Up": (0, step), "Down": (0, -step)}
        dx, dy = moves.get(obj.GetKeySym(), (None, None))
        if dx is None:
            return
        light.SetPosition(x + dx, y + dy, z)
        win.Render()

    iren.AddObserver("KeyPressEvent", on_key)
    win.Render()
    iren.Start()


if __name__ == "__main__":
    main()
