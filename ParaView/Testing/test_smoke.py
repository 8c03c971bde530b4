import os
from paraview import simple

def test_loads():
    simple.LoadPlugin(os.environ["SLITLIGHT_PLUGIN"], remote=False, ns=globals())
    src = simple.Wavelet()
    view = simple.CreateRenderView()
    d = simple.Show(src, view)
    print(d.Representation.Available)
    d.Representation = "Slit Light"
    simple.ColorBy(d, ("POINTS", "RTData"))
    simple.Render(view)
    simple.SaveScreenshot(os.path.join(os.environ["SLITLIGHT_OUTPUT_DIR"], "smoke.png"), view, ImageResolution=[300, 300])
