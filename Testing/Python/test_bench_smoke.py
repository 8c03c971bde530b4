"""bench/bench.py --quick runs and prints sane tables (it does not check speed)."""
import importlib.util
import os
import subprocess
import sys

import pytest

SOURCE_DIR = os.environ.get("SLITLIGHT_SOURCE_DIR") or os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir))
BENCH = os.path.join(SOURCE_DIR, "bench", "bench.py")
ACCURACY = os.path.join(SOURCE_DIR, "bench", "accuracy.py")


def load_bench():
    spec = importlib.util.spec_from_file_location("slitlight_bench", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tables(text):
    """{section title: [row dict keyed by column title]} of the '## title' Markdown tables."""
    out, title, header = {}, None, None
    for line in text.splitlines():
        if line.startswith("## "):
            title, header = line[3:].strip(), None
            out[title] = []
        elif title and line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if header is None:
                header = cells
            elif not line.startswith("|---"):
                assert len(cells) == len(header), line
                out[title].append(dict(zip(header, cells)))
    return out


def section(found, prefix):
    titles = [t for t in found if t.startswith(prefix)]
    assert len(titles) == 1, (prefix, list(found))
    rows = found[titles[0]]
    assert rows, titles[0]
    return rows


def run_bench(args, env=None, script=BENCH):
    proc = subprocess.run([sys.executable, script] + args, capture_output=True, text=True, timeout=600,
                          env=env if env is not None else dict(os.environ))
    assert proc.returncode == 0, f"bench failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_option_parsing():
    bench = load_bench()
    assert bench.parse_numbers("0:10:2") == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    assert bench.parse_numbers("0, 15,30") == [0.0, 15.0, 30.0]
    assert bench.parse_size("512") == (512, 512) and bench.parse_size("640x480") == (640, 480)
    assert bench.parse_ints("64,128") == [64, 128]
    assert bench.parse_choices("terms, speed", bench.SECTIONS, "section") == ["terms", "speed"]
    with pytest.raises(Exception):
        bench.parse_choices("speed,nope", bench.SECTIONS, "section")


@pytest.mark.skipif(not os.environ.get("DISPLAY"),
                    reason="no DISPLAY: the fixed-point mapper needs a render window "
                           "(tools/test.sh runs ctest under xvfb-run)")
def test_bench_quick(tmp_path):
    out_md = tmp_path / "bench.md"
    text = run_bench(["--quick", "--output", str(out_md)])
    assert "command:" in text and "machine: nproc" in text and "VTK " in text and "preset balanced" in text
    found = tables(text)

    speed = section(found, "speed")
    classes = {r["class"] for r in speed}
    assert classes == {"semi-transparent", "opaque"}, speed
    assert any("elevation 0" in r["view"] for r in speed) and any("elevation 30" in r["view"] for r in speed)
    for r in speed:
        assert float(r["slit-light first frame (s)"]) > 0 and float(r["slit-light median (s/frame)"]) > 0, r
        assert float(r["fixed-point median (s/frame)"]) > 0 and float(r["fixed-point / slit-light"]) > 0, r
        assert r["target"].startswith(">=") and r["met"] in ("yes", "no"), r
        resliced, frames = (int(x) for x in r["frames resliced"].split("/"))
        if "elevation 0" in r["view"]:
            assert resliced == 0 and not r["slit-light again, reslice reused (s/frame)"], r
        elif resliced:
            # Resliced frames (ResliceObliqueViews on) are timed again with the reslice reused.
            assert resliced == frames and float(r["slit-light again, reslice reused (s/frame)"]) > 0, r
        else:
            # The presets sample oblique planes in place: nothing to reuse.
            assert not r["slit-light again, reslice reused (s/frame)"], r
        # the same camera: the two images cover nearly the same pixels
        assert float(r["same-view IoU"]) > 0.8, r

    threads = section(found, "threads")
    assert {int(r["threads"]) for r in threads} >= {1}
    for r in threads:
        assert float(r["median (s/frame)"]) > 0 and float(r["speed-up vs 1 thread"]) > 0, r

    voxels = section(found, "voxels")
    assert [r["phantom"] for r in voxels] == ["16^3", "32^3", "48^3"]
    for r in voxels:
        assert float(r["slit-light s/voxel"]) > 0 and float(r["fixed-point s/voxel"]) > 0, r

    terms = section(found, "terms")
    assert len(terms) == 8 and terms[0]["term"] == "base" and float(terms[0]["x base"]) == 1.0
    assert {r["term"] for r in terms} == {"base", "shadows", "shading", "light", "scattering", "interpolation"}
    for r in terms:
        assert float(r["median (s/frame)"]) > 0 and float(r["x base"]) > 0, r

    summary = section(found, "targets")
    assert {r["section"] for r in summary} >= {"speed"} and all(r["met"] in ("yes", "no") for r in summary)

    md = tables(out_md.read_text())
    assert set(md) == set(found)


def test_bench_headless_sections():
    """threads and terms are slit-light only: they run without any display."""
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    text = run_bench(["--quick", "--sections", "terms", "--azimuths", "0"], env=env)
    found = tables(text)
    assert len(section(found, "terms")) == 8 and not any(t.startswith("speed") for t in found)


def test_accuracy_quick(tmp_path):
    """bench/accuracy.py --quick (slit-light only, no display needed): the header,
    one row per preset and knob setting, and the convergence notes."""
    out_md = tmp_path / "accuracy.md"
    text = run_bench(["--quick", "--output", str(out_md)], script=ACCURACY)
    assert "command:" in text and "machine: nproc" in text and "scenes phantom" in text
    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in out_md.read_text().splitlines() if line.startswith("| phantom")]
    presets = {r[2]: float(r[4]) for r in rows if r[1] == "preset"}
    assert set(presets) == {"fast", "balanced", "accurate"}, rows
    assert len({(r[1], r[2]) for r in rows}) > 25
    for r in rows:
        assert float(r[3]) >= 0 and float(r[4]) >= 0, r
    assert "halving its step" in text and "observed order" in text


def test_larger_than_ram_bench_runs_and_prints_its_table(tmp_path):
    # bench/larger_than_ram.py at a thousandth of RAM (24 MB here, in core):
    # the command line's exit, the table's one row; the files are removed.
    script = os.path.join(SOURCE_DIR, "bench", "larger_than_ram.py")
    text = run_bench(["--dir", str(tmp_path), "--ram-multiple", "0.001"], script=script)
    assert "exit 0" in text and "| file / RAM |" in text, text
    row = [l for l in text.splitlines() if l.startswith("| 0.00")]
    assert len(row) == 1, text
    assert os.listdir(tmp_path) == []
