"""One scene rendered N times, for counting instructions per frame with
callgrind (repeatable where wall time is not):

    valgrind --tool=callgrind /usr/bin/python3 bench/callgrind_frame.py head|side 1
    valgrind --tool=callgrind /usr/bin/python3 bench/callgrind_frame.py head|side 3

A frame costs (the 3-frame total - the 1-frame total) / 2. The scene: CThead
256x256x113, soft tissue (600..1400), the Balanced preset, one thread,
512x512, azimuth 4; `head` the headlight, `side` a directional side light.
"""
import os
import sys

from vtkmodules.vtkIOImage import vtkMetaImageReader
from vtkmodules.vtkRenderingCore import vtkVolume

from slitlight import scenes, vtkSlitLightVolumeMapper

DATA = os.environ.get("SLITLIGHT_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))


def main(light="head", frames=1):
    reader = vtkMetaImageReader()
    reader.SetFileName(os.path.join(DATA, "cthead_256x256x113.mhd"))
    reader.Update()
    image = reader.GetOutput()
    ren, win = scenes.make_renderer(512, 512)
    prop, _ = scenes.paper_property(scenes.CTHEAD_SOFT_TISSUE)
    mapper = vtkSlitLightVolumeMapper()
    mapper.SetInputData(image)
    mapper.SetDensityWindow(*scenes.CTHEAD_SOFT_TISSUE)
    mapper.SetPresetToBalanced()
    mapper.SetNumberOfThreads(1)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    scenes.look_at_volume(ren, image, azimuth=4.0, up=(0, 0, -1))
    if light == "side":
        scenes.add_light(ren, direction=(1.0, 0.3, 0.0))
    for _ in range(frames):
        mapper.RenderToImage(ren, volume)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "head", int(sys.argv[2]) if len(sys.argv) > 2 else 1)
