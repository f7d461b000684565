"""The Blender add-on, tested in Debian's Blender run headless: import, play and scrub against the
Python module, an empty keyed by hand against the same path in a scene file, a bake that plays
after reopening the .blend without the add-on, a Workbench render, and the export back to TOML.

Each test runs a script inside `blender -b --factory-startup` (in_blender/) and reads the RESULT
line it prints; the scripts assert as they go, so any failure there fails the test."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENES = SOURCE / "scenes"
SCRIPTS = Path(__file__).resolve().parent / "in_blender"
BLENDER = os.environ.get("ANEMONE_BLENDER") or shutil.which("blender")

pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed")


def module_path():
    for entry in os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if entry and (Path(entry) / "anemone").is_dir():
            return entry
    import anemone
    return str(Path(anemone.__file__).resolve().parents[1])


def run_blender(script, *arguments, blend=None, addon=True):
    command = [BLENDER, "-b"]
    if blend:
        command.append(str(blend))
    command += ["--factory-startup", "--python-exit-code", "1", "--python", str(SCRIPTS / script),
                "--", "--module-path", module_path(), "--addon-path", str(SOURCE / "blender")]
    command += [str(a) for a in arguments]
    env = dict(os.environ, PYTHONPATH=str(SCRIPTS))
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    output = done.stdout + done.stderr
    assert done.returncode == 0, output[-6000:]
    lines = [l for l in output.splitlines() if l.startswith("RESULT ")]
    assert lines, output[-6000:]
    return json.loads(lines[-1][len("RESULT "):])


@pytest.mark.parametrize("scene", ["fig16-fish-pass", "paper-performance"])
def test_play_and_scrub_match_the_python_module(scene, tmp_path):
    render = tmp_path / f"{scene}.png"
    r = run_blender("play.py", "--scene", SCENES / f"{scene}.toml", "--frame", 40, "--back", 20,
                    "--render", render)
    assert r["forward"] <= 1e-6 and r["backward"] <= 1e-6, r
    assert r["moved"] > 1e-3, r  # the fibers did move by frame 40: the comparison means something
    import anemone
    duration = anemone.load_scene(SCENES / f"{scene}.toml").duration
    assert r["fps"] == 20 and r["frame_end"] == round(20 * duration), r  # one frame per step
    # A frame of the scene, not an empty picture.
    assert r["rendered"]["width"] == 640 and r["rendered"]["std"] > 0.05, r
    out = os.environ.get("ANEMONE_BLENDER_PICTURES")
    if out:
        shutil.copy(render, Path(out) / render.name)
    print(scene, r)
