"""What each light placement costs (docs/model.md quotes this table).

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 bench/light_cases.py [--size 512] [--repeat 5]

Renders the embedded phantom (128x128x113, spacing 2) headless with shadows
and shading on, for a light in each place the model distinguishes, and
prints the median seconds per frame and the ratio to the headlight.
"""
import argparse
import os
import statistics
import sys
import time

from slitlight import scenes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()

    image = scenes.phantom()
    b = image.GetBounds()
    c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    size = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    cases = [
        ("headlight (directional, along the view)", None),
        ("positional, in front (within 45 degrees)", ("pos", (c[0], c[1] - 2.5 * size, c[2]))),
        ("positional, in front and close", ("pos", (c[0] - 0.4 * size, c[1] - 0.8 * size, c[2]))),
        ("positional, beside", ("pos", (c[0] - 1.5 * size, c[1], c[2]))),
        ("positional, inside", ("pos", (c[0], c[1], c[2]))),
        ("positional, behind", ("pos", (c[0], c[1] + 2.5 * size, c[2]))),
        ("directional, from the side", ("dir", (1.0, 0.3, 0.0))),
        ("shadows off (headlight)", "noshadow"),
        ("shadows and shading off (headlight)", "flat"),
    ]
    print(f"# {' '.join(sys.argv)}")
    print(f"# {os.cpu_count()} cores; phantom 128x128x113 -> {args.size}x{args.size}; median of {args.repeat}")
    print(f"{'light':45s} {'s/frame':>9s} {'x headlight':>12s}")
    base = None
    for name, light in cases:
        prop, fs = scenes.paper_property(scenes.PHANTOM_SOFT_TISSUE, scattering=0.06, opacity_unit=2.0)
        ren, win = scenes.make_renderer(args.size, args.size)
        vol, m = scenes.volume_actor(image, prop, fs)
        m.SetNumberOfThreads(args.threads)
        ren.AddVolume(vol)
        scenes.look_at_volume(ren, image, azimuth=20.0)
        if isinstance(light, tuple):
            if light[0] == "pos":
                scenes.add_light(ren, position=light[1])
            else:
                scenes.add_light(ren, direction=light[1])
        elif light == "noshadow":
            m.ShadowsOff()
        elif light == "flat":
            m.ShadowsOff()
            prop.SetShade(0)
        m.RenderToImage(ren, vol)  # warm-up: preprocessing and gradients
        times = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            m.RenderToImage(ren, vol)
            times.append(time.perf_counter() - t)
        med = statistics.median(times)
        base = base or med
        print(f"{name:45s} {med:9.3f} {med / base:12.2f}")


if __name__ == "__main__":
    main()
