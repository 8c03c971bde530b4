"""Slit-light volume rendering (Li, Xie and Attikiouzel, ICIP 1994) for VTK.

    from slitlight import vtkSlitLightVolumeMapper, vtkSlitLightHeadPhantom
"""
from vtkmodules import vtkRenderingVolume  # noqa: F401  (base classes)

try:  # the OpenGL display helper, for Render() in a window; headless use works without it
    from vtkmodules import vtkRenderingVolumeOpenGL2  # noqa: F401
    from vtkmodules import vtkRenderingOpenGL2  # noqa: F401
except ImportError:  # pragma: no cover
    pass

from .vtkSlitLight import vtkSlitLightHeadPhantom, vtkSlitLightVolumeMapper  # noqa: F401

__all__ = ["vtkSlitLightVolumeMapper", "vtkSlitLightHeadPhantom"]
