"""Each preset (and the defaults) against the Reference preset with shadows on and lights
whose shadows show: mean brightness ratio and RMS in 8-bit levels, native views.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
        /usr/bin/python3 bench/presets_shadows.py

Scenes: CThead 256x256x113 (the paper's soft tissue) and bench/lights.py's
semi-transparent shells 128^3; lights: directional 45 degrees, positional 90
degrees to the side (lights.place_light); azimuths 0 and 30; 256x256."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lights
from slitlight import scenes
from vtkmodules.vtkIOImage import vtkMetaImageReader
r = vtkMetaImageReader(); r.SetFileName(scenes.data_file('cthead_256x256x113.mhd')); r.Update()
ct = r.GetOutput()
cases = [("cthead", ct, lambda: scenes.paper_property(scenes.CTHEAD_SOFT_TISSUE)[0], scenes.CTHEAD_SOFT_TISSUE),
         ("shells", lights.shells(128), lambda: lights.property_of("semi"), None)]
keep = []
for name, image, mk, window in cases:
    for key in ["dir45", "side"]:
        for az in [0.0, 30.0]:
            out = {}
            for preset in ["Reference", "Accurate", "Balanced", "Fast", "defaults"]:
                ren, win = scenes.make_renderer(256, 256); keep.append((ren, win))
                vol, m = scenes.volume_actor(image, mk())
                if window: m.SetDensityWindow(*window)
                if preset != "defaults": getattr(m, "SetPresetTo" + preset)()
                ren.AddVolume(vol)
                scenes.look_at_volume(ren, image, azimuth=az, up=(0.0, 0.0, 1.0))
                lights.place_light(ren, key, image)
                a = scenes.image_to_numpy(m.RenderToImage(ren, vol))[..., :3].astype(float) * 255
                keep.append((vol, m)); out[preset] = a
            ref = out["Reference"]
            print(name, key, az, " ".join(f"{p}: b {out[p].mean()/ref.mean():.3f} rms {np.sqrt(((out[p]-ref)**2).mean()):.2f}" for p in out if p != "Reference"), flush=True)
