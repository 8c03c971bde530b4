"""Seeded fuzzing of hostile input (issue 14): files with hostile headers and
data through the command line, and scenes with hostile volumes, cameras,
lights, properties and mapper settings through the Python API. Each case
runs in its own subprocess with a time limit and an address-space limit
(RLIMIT_AS; none in a sanitized build, whose shadow memory needs terabytes
of address space), and fails on a crash (a signal, exit status >= 128), a
hang (the time limit), a Python traceback, NaN or Inf in an image, an
error without a message, or an unexplained image: no picture (or a black
one) where only benign changes were made.

The cases are generated from fixed seeds (fuzz_cases.py); a failure names
the seed, so `python3 Testing/Python/test_fuzz.py api 1234` (or `files`)
reruns one case and prints what it did.
"""
import concurrent.futures
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import fuzz_cases

HERE = os.path.dirname(os.path.abspath(__file__))
SANITIZED = bool(os.environ.get("ASAN_OPTIONS")) or "asan" in os.environ.get("LD_PRELOAD", "")
TIMEOUT = 60.0 * float(os.environ.get("SLITLIGHT_TIMEOUT_SCALE", "1"))
MEMORY = 1536 << 20  # bytes of address space (a 40^3 render needs about 300 MB)
FILE_CASES = 40 if SANITIZED else 150
API_CASES = 40 if SANITIZED else 200
SEED = 1400


def limit_memory():
    if not SANITIZED:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run(argv, cwd=None):
    """(exit status or "timeout", stdout, stderr) of argv run with the limits."""
    env = dict(os.environ)
    paths = [os.path.abspath(p) for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join([HERE] + paths)  # (absolute: the file cases run in their folder)
    try:
        p = subprocess.run(argv, capture_output=True, text=True, timeout=TIMEOUT, env=env, cwd=cwd,
                           preexec_fn=limit_memory, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as e:
        return "timeout", e.stdout or "", e.stderr or ""
    return p.returncode, p.stdout, p.stderr


def crash_or_hang(rc, err):
    if rc == "timeout":
        return f"hang (over {TIMEOUT:g} s)"
    if rc < 0 or rc >= 128:
        return f"crash (exit status {rc}): {err.strip().splitlines()[-1:] or ''}"
    if "Traceback" in err:
        return "Python traceback: " + " | ".join(err.strip().splitlines()[-2:])
    return None


def png_max(path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader

    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    scalars = reader.GetOutput().GetPointData().GetScalars()
    return int(vtk_to_numpy(scalars).max()) if scalars is not None else -1


def file_case_problem(seed):
    """None, or what went wrong with file case `seed` (and what it was)."""
    rng = np.random.default_rng(seed)
    folder = tempfile.mkdtemp(prefix="slitlight-fuzz-")
    try:
        path, options, out, benign, desc = fuzz_cases.file_case(rng, folder)
        argv = [sys.executable, "-m", "slitlight", "render", path, "-o", out, "--size", "24", "24", *options]
        rc, _, err = run(argv, folder)
        problem = crash_or_hang(rc, err)
        lines = [line for line in err.splitlines() if line.strip()]
        if problem is None and rc != 0:
            if rc not in (1, 2) or not lines or not lines[-1].startswith("slitlight: error: ") \
                    or len(lines[-1]) < 30:
                problem = f"exit status {rc} without one clear error line: {lines[-3:]}"
            elif benign:
                problem = f"an error for a benign file: {lines[-1]}"
        elif problem is None and rc == 0 and out != "/dev/null":
            brightest = png_max(out)
            if brightest < 0:
                problem = "exit status 0 but no PNG"
            elif benign and brightest < 8 and not any("warning" in line for line in lines):
                problem = f"a black picture (max {brightest}) of a benign file, without a warning"
        return f"files seed {seed} ({desc}): {problem}" if problem else None
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def api_case_problem(seed):
    rng = np.random.default_rng(seed)
    spec, benign = fuzz_cases.api_case(rng)
    rc, out, err = run([sys.executable, os.path.join(HERE, "fuzz_scene.py"), fuzz_cases.spec_json(spec)])
    problem = crash_or_hang(rc, err)
    lines = [line[len("RESULT "):] for line in out.splitlines() if line.startswith("RESULT ")]
    if problem is None and (rc != 0 or not lines):
        problem = f"exit status {rc}, no result: {err.strip().splitlines()[-2:]}"
    if problem is None:
        r = json.loads(lines[-1])
        errors = [e for e in r["errors"] if e.strip()]
        if not r["image"] and not errors:
            problem = "no image and no error"
        elif r["image"] and not r["finite"]:
            problem = "NaN or Inf in the image"
        elif r["image"] and not (0.0 <= r["amin"] and r["amax"] <= 1.0 and r["cmin"] >= 0.0):
            problem = f"alpha outside [0, 1] or a negative colour: {r}"
        elif r.get("stale", 0.0) != 0.0:
            problem = f"a stale image after switching inputs sharing scalars (differs by {r['stale']})"
        elif any("raise SampleDistance" in e for e in errors) and \
                not any(name == "mapper" and value[0] in ("SampleDistance", "SamplesPerVoxel", "InteractiveSampleDistance")
                        for name, value in spec["changes"]):
            problem = f"'raise SampleDistance' for a scene whose step was not changed: {errors}"
        elif benign and (not r["image"] or errors or r["amax"] < 0.05):
            problem = f"no picture for a benign scene: {r}"
    return f"api seed {seed} ({fuzz_cases.describe(spec)}): {problem}" if problem else None


def run_all(check, seeds):
    workers = max(1, min(2, os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        return [p for p in pool.map(check, seeds) if p]


def test_hostile_files_through_the_command_line():
    problems = run_all(file_case_problem, range(SEED, SEED + FILE_CASES))
    assert not problems, f"{len(problems)} of {FILE_CASES} cases:\n" + "\n".join(problems)


def test_hostile_scenes_through_the_python_api():
    problems = run_all(api_case_problem, range(SEED, SEED + API_CASES))
    assert not problems, f"{len(problems)} of {API_CASES} cases:\n" + "\n".join(problems)


def test_the_benign_cases_give_pictures_and_the_hostile_ones_errors():
    # The generator itself: both kinds occur, so that the checks above bite.
    kinds = [fuzz_cases.api_case(np.random.default_rng(s))[1] for s in range(SEED, SEED + API_CASES)]
    assert 0.15 < np.mean(kinds) < 0.5


if __name__ == "__main__":  # pragma: no cover
    kind, seed = sys.argv[1], int(sys.argv[2])
    print((file_case_problem if kind == "files" else api_case_problem)(seed) or "fine")
