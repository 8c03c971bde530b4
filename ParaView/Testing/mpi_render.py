"""pvbatch script (run under mpirun for several ranks): renders a .vti as
"Slit Light" and saves the image. Arguments: VTI OUT.png WINDOW_LO WINDOW_HI
LIGHT (front|side|behind|kit) [SHADOWS 0|1 [SPLIT [SHADE 0|1
[slitlight|fixedpoint]]]]. The camera is the project's
native view (pvscene.camera_of), the scene pvscene.Scene's."""
import os
import sys

from paraview import simple
from vtkmodules.vtkIOXML import vtkXMLImageDataReader

import pvscene

vti, out, lo, hi, light = sys.argv[1:6]
shadows = int(sys.argv[6]) if len(sys.argv) > 6 else 1
split = sys.argv[7] if len(sys.argv) > 7 else "Z Slabs"
shade = int(sys.argv[8]) if len(sys.argv) > 8 else 1
# "fixedpoint": ParaView's Volume by vtkFixedPointVolumeRayCastMapper instead
mapper = sys.argv[9] if len(sys.argv) > 9 else "slitlight"
r = vtkXMLImageDataReader()
r.SetFileName(vti)
r.Update()
camera = pvscene.camera_of(r.GetOutput())
with pvscene.Scene(vti, (float(lo), float(hi)), camera=camera, light_kit=(light == "kit"), shade=bool(shade)) as scene:
    azimuth = {"front": 0.0, "side": 70.0, "behind": 160.0}.get(light)
    if azimuth is not None:
        scene.add_side_light(azimuth_deg=azimuth)
    scene.display.Shadows = shadows
    scene.display.SplitMode = split
    scene.display.DensityWindow = [float(lo), float(hi)]
    scene.display.Preset = os.environ.get("SLITLIGHT_MPI_PRESET", "Balanced")
    if mapper == "fixedpoint":
        scene.display.Representation = "Volume"
        scene.display.VolumeRenderingMode = "Ray Cast Only"
    scene.render_to(out)
