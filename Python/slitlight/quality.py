"""Speed-and-accuracy presets and the error measures they are chosen by.

Errors are in 8-bit display terms: both images are composited over black,
clipped to [0, 1] (what a display shows), and compared per channel; full
scale is 1. ``over1`` and ``over4`` are the shares of pixels whose largest
channel differs by more than 1 and 4 levels of 255 after rounding to 8 bits.
"""

#: vtkSlitLightVolumeMapper.SetPreset values.
PRESETS = {"fast": 0, "balanced": 1, "accurate": 2, "reference": 3}


def apply_preset(mapper, name):
    """Sets mapper to the named preset (fast, balanced, accurate, reference)."""
    try:
        value = PRESETS[name.lower()]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}: choose one of {', '.join(PRESETS)}") from None
    mapper.SetPreset(value)


def image_error(image, reference):
    """RMS, max and the shares over 1/255 and 4/255 of two (h, w, >=3) float images."""
    import numpy as np

    a = np.clip(np.asarray(image, dtype=np.float64)[..., :3], 0.0, 1.0)
    b = np.clip(np.asarray(reference, dtype=np.float64)[..., :3], 0.0, 1.0)
    d = np.abs(a - b)
    qa = np.rint(a * 255.0)
    qb = np.rint(b * 255.0)
    levels = np.abs(qa - qb).max(axis=-1)
    return {
        "rms": float(np.sqrt(np.mean(d * d))),
        "max": float(d.max()) if d.size else 0.0,
        "over1": float(np.mean(levels > 1)),
        "over4": float(np.mean(levels > 4)),
    }
