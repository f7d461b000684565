#!/usr/bin/python3
"""A property-based hostile generator for the `anemone` command.

Each case builds a random scene tree from the scene format's tables, mutates it (types, magnitudes,
nesting, sizes, references) and writes it with hostile imported files beside it (cycles, DAGs,
FIFOs, symbolic links to devices and in loops, huge sparse files, buffers outside the folder,
over-long chains, garbage). It then runs one command on it, under a memory limit (RLIMIT_AS) and
a time limit, with its output files already on disk, and checks the properties every run must
have, whatever the input:

  * it exits with 0, or with 2 and an error that names the file (and the line and column where
    the problem is in it), an option, or an output; never a signal, never "internal error";
  * it finishes within the time limit and the memory limit;
  * a run that fails leaves every file as it was and no temporary file behind; a run that
    succeeds replaces its outputs in full;
  * an interrupted run (any signal whose default action ends it) leaves no temporary file and
    no damaged output;
  * its outputs' surroundings cannot steer it: links and folders planted at temporary names
    are never followed, written or removed; an output that is a link updates its target and
    stays a link; two spellings of one file are one output (exit 2); stdout as an output gets
    only the data.

    tests/hostile/hostile.py --cli build/release/apps/anemone/anemone --seed 1 --cases 200
    tests/hostile/hostile.py --cli ... --seed 7 --seconds 600     # open-ended, by hand

A failing case is kept in --keep (default: a temporary folder) with the command that failed.
Only the Python standard library is used.
"""

import argparse
import hashlib
import json
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SPECIES = ["actinia-fragacea", "anthopleura-xanthogrammica", "stomphia-coccinea",
           "anthothoe-chilensis"]
MEMORY_LIMIT = 4 << 30          # bytes of address space for one run
TIME_LIMIT = 60                 # seconds for one run
HUGE_NUMBERS = [0, -1, 1e308, -1e308, 1e-308, 5e-324, 1e300, 1e-300, 2**63 - 1, -2**63, 1e12,
                -1e12, 1e6, 0.5, 1.9, float("nan"), float("inf"), float("-inf")]


# ---- scene trees --------------------------------------------------------------------------

def vec(r, scale=1.0):
    return [round(r.uniform(-scale, scale), 4) for _ in range(3)]


def base_tables(r):
    """A plausible scene: each table the format has, with small valid values."""
    scene = {"scene": {"duration": 0.2}, "solver": {"time_step": 0.05}}
    if r.random() < 0.5:
        scene["solver"]["mode"] = r.choice(["paper", "dynamic"])
        scene["solver"]["substeps"] = r.randint(1, 4)
    if r.random() < 0.3:
        scene["solver"]["precision"] = r.choice(["double", "single"])
    scene["fiber"] = [{"nodes": [[0, 0, 0], [0, 0, 0.01], [0, 0.001, 0.02]],
                       "radius": 0.001, "stiffness": 1.0}]
    if r.random() < 0.6:
        scene["fiber_grid"] = [{"count": [r.randint(1, 4), r.randint(1, 4)],
                                "spacing": [0.01, 0.01], "node_count": r.randint(2, 8),
                                "segment_length": 0.01, "radius": 0.001}]
    if r.random() < 0.5:
        a = {"species": r.choice(SPECIES), "position": [0.1, 0, 0]}
        if r.random() < 0.3:
            del a["position"]
            a["scatter"] = {"count": r.randint(1, 4), "size": [0.5, 0.5], "spacing": 0.05}
        scene["anemone"] = [a]
    if r.random() < 0.4:
        scene["seagrass"] = [{"size": [0.2, 0.2], "shoot_density": 50, "blade_nodes": 4}]
    if r.random() < 0.3:
        scene["guided_plant"] = [{"guides": 3, "interpolated": 5, "node_count": 4}]
    if r.random() < 0.3:
        scene["terrain"] = {"size": [1, 1], "cell_size": 0.1, "amplitude": 0.01}
    if r.random() < 0.3:
        scene["rock"] = [{"position": [0.3, 0.3, 0], "radius": 0.05}]
    scene["carrier"] = [{"name": "fish", "path": {"keys": [[0, 0, 0, 0.1], [1, 0.1, 0, 0.1]]}}]
    scene["singularity"] = [
        {"kind": "hole", "phi": -1.0, "phi_max": 2.0, "carrier": "fish"},
        {"kind": "directional", "phi": 0.1, "direction": [1, 0, 0]},
        {"kind": r.choice(["source", "whirlwind"]), "phi": 0.5, "position": vec(r, 0.2)},
    ]
    return scene


def paths(tree, prefix=()):
    """Every (container, key) in the tree, for mutations to pick from."""
    out = []
    items = tree.items() if isinstance(tree, dict) else enumerate(tree)
    for k, v in items:
        out.append((tree, k))
        if isinstance(v, (dict, list)):
            out.extend(paths(v, prefix + (k,)))
    return out


def mutate(r, scene, imports):
    """One hostile change to the tree, by class."""
    kind = r.choice(["type", "magnitude", "magnitude", "size", "reference", "import", "drop",
                     "integer-fraction"])
    spots = paths(scene)
    container, key = r.choice(spots)
    value = container[key]
    if kind == "type":
        container[key] = r.choice(["text", True, [], {}, [1, "a"], {"x": 1}, 7, 0.5])
    elif kind in ("magnitude", "integer-fraction"):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            container[key] = r.choice(HUGE_NUMBERS if kind == "magnitude" else [1.9, 2.5, 1e3])
        elif isinstance(value, list) and value and all(isinstance(x, (int, float)) for x in value):
            container[key] = [r.choice(HUGE_NUMBERS) for _ in value]
    elif kind == "size":
        size_kind = r.choice(["count", "repeat", "thin", "long-name", "substeps"])
        if size_kind == "count":
            scene.setdefault("fiber_grid", []).append(
                {"count": [r.choice([1000, 100000]), r.choice([1000, 100000])],
                 "spacing": [0.01, 0.01], "node_count": r.choice([10, 100000]),
                 "segment_length": 0.01, "radius": 0.001})
        elif size_kind == "repeat":
            table = r.choice(["fiber", "singularity", "carrier"])
            if table in scene and 0 < len(scene[table]) < 10:  # once: the file stays < 1 MB
                scene[table] = scene[table] * r.choice([100, 2000])
        elif size_kind == "thin":
            target = r.choice(["terrain", "seagrass"])
            if target == "terrain":
                scene["terrain"] = {"size": [1e12, 1e-3], "cell_size": r.choice([1e4, 1e-3])}
            else:
                scene["seagrass"] = [{"size": [1e12, 1e-3], "shoot_density": 1}]
        elif size_kind == "long-name":
            scene.setdefault("fluid", {})["d" * r.choice([100, 100000])] = 1
        else:
            scene["solver"].update({"mode": "dynamic", "substeps": 10000})
    elif kind == "reference":
        for s in scene.get("singularity", []):
            if "carrier" in s:
                s["carrier"] = r.choice(["fsh", "", "x" * 10000, "fish\u0000"])
        if r.random() < 0.5 and scene.get("carrier"):
            scene["carrier"].append(dict(scene["carrier"][0]))  # a duplicate name
    elif kind == "import":
        name = r.choice(sorted(imports))
        scene.setdefault("import", []).append({"file": name, "radius": 0.001})
    elif kind == "drop" and isinstance(container, dict):
        del container[key]


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(max(min(v, 2**63 - 1), -2**63))
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{ " + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + " }"


def to_toml(scene):
    lines = []
    for name, value in scene.items():
        if isinstance(value, dict):
            lines.append(f"[{name}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()]
        elif isinstance(value, list) and all(isinstance(t, dict) for t in value):
            for table in value:
                lines.append(f"[[{name}]]")
                lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in table.items()]
        else:
            lines.append(f"{json.dumps(name)} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def textual_mutation(r, text):
    """Nesting and byte-level hostility the tree cannot express."""
    kind = r.choice(["none"] * 8 + ["dotted", "header", "arrays", "inline", "cut", "garbage"])
    depth = r.choice([100, 5000, 50000])
    if kind == "dotted":
        text += "a" + ".a" * depth + " = 1\n"
    elif kind == "header":
        text += "[" + ".".join(["b"] * depth) + "]\n"
    elif kind == "arrays":
        text += "deep = " + "[" * depth + "]" * depth + "\n"
    elif kind == "inline":
        text += "deep = " + "{ a = " * min(depth, 3000) + "1" + " }" * min(depth, 3000) + "\n"
    elif kind == "cut":
        text = text[: r.randint(0, len(text))]
    elif kind == "garbage":
        at = r.randint(0, len(text))
        text = text[:at] + bytes(r.getrandbits(8) for _ in range(16)).decode("latin-1") + text[at:]
    return text


# ---- hostile imports ----------------------------------------------------------------------

def gltf(nodes, joints, buffers=None):
    doc = {"asset": {"version": "2.0"}, "nodes": nodes, "skins": [{"joints": joints}]}
    if buffers:
        doc["buffers"] = buffers
    return json.dumps(doc)


def write_import_pool(pool, r):
    """The regular files a scene may import, written once; cases hard-link them (a link is a
    regular file of the case's folder, so the folder rule lets it in)."""
    chain = lambda n: [{"children": [i + 1], "translation": [0, 0, 0.01]} for i in range(n - 1)] + \
        [{"translation": [0, 0, 0.01]}]
    files = {
        "good.obj": "v 0 0 0\nv 0 0 0.01\nv 0 0 0.02\nl 1 2 3\n",
        "one.obj": "v 0 0 0\nl 1\n",
        "bad-index.obj": "v 0 0 0\nl 1 9\n",
        "long.obj": "".join(f"v 0 0 {i * 0.001}\n" for i in range(100002)) +
                    "l " + " ".join(str(i + 1) for i in range(100002)) + "\n",
        "good.gltf": gltf(chain(3), [0, 1, 2]),
        "cycle.gltf": gltf([{"children": [1]}, {"children": [0]}], [0, 1]),
        "self.gltf": gltf([{"children": [0]}, {}], [0, 1]),
        "dag.gltf": gltf([{"children": [i + 1, i + 1]} for i in range(39)] + [{}], list(range(40))),
        "two-parents.gltf": gltf([{"children": [2]}, {"children": [2]}, {}], [0, 1, 2]),
        "chain.gltf": gltf(chain(300000), list(range(300000))),
        "outside.gltf": gltf([{}], [0], [{"uri": "../../../../etc/passwd", "byteLength": 5}]),
        "absolute.gltf": gltf([{}], [0], [{"uri": "/etc/hostname", "byteLength": 5}]),
        "image.gltf": json.dumps({"asset": {"version": "2.0"}, "nodes": chain(2),
                                  "skins": [{"joints": [0, 1]}],
                                  "images": [{"uri": "data:image/png;base64," + "A" * 400000}]}),
        "garbage.glb": bytes(r.getrandbits(8) for _ in range(4096)).decode("latin-1"),
        "deep-json.gltf": gltf(chain(2), [0, 1])[:-1] + ', "extras": ' + "[" * 1000000 +
                          "]" * 1000000 + "}",
    }
    os.makedirs(pool)
    for name, text in files.items():
        with open(os.path.join(pool, name), "w", encoding="latin-1") as f:
            f.write(text)
    return sorted(files)


def write_imports(folder, pool, pooled):
    """Every file a scene may import, in its folder; returns their names. Some are not regular
    files."""
    for name in pooled:
        os.link(os.path.join(pool, name), os.path.join(folder, name))
    os.mkfifo(os.path.join(folder, "fifo.obj"))
    os.symlink("/dev/zero", os.path.join(folder, "zero.obj"))
    os.symlink("loop-b.obj", os.path.join(folder, "loop-a.obj"))
    os.symlink("loop-a.obj", os.path.join(folder, "loop-b.obj"))
    os.symlink("/etc/passwd", os.path.join(folder, "escape.obj"))
    os.mkdir(os.path.join(folder, "folder.obj"))
    with open(os.path.join(folder, "sparse.obj"), "wb") as f:
        f.truncate(10 << 30)  # 10 GiB of nothing on disk
    names = list(pooled) + ["fifo.obj", "zero.obj", "loop-a.obj", "escape.obj", "folder.obj",
                           "sparse.obj", "missing.obj", "x" * 300 + ".obj", "../outside.obj"]
    return names


# ---- running ------------------------------------------------------------------------------

SANITIZED = False  # --sanitized: AddressSanitizer reserves terabytes of address space, so the
                  # memory bound is its own hard_rss_limit_mb instead of RLIMIT_AS


def limit_resources():
    # Every ending signal at its default, as a user's shell starts a program (a test runner in
    # the background may have left SIGINT and SIGQUIT ignored, which the program keeps).
    for ending in ENDING_SIGNALS:
        signal.signal(ending, signal.SIG_DFL)
    if not SANITIZED:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def digest(path):
    if os.path.islink(path) or not os.path.isfile(path):
        return None
    info = os.stat(path)
    if info.st_size > 64 << 20:  # the sparse file: its size and time say whether it changed
        return (info.st_size, info.st_mtime_ns)
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshot(folder):
    return {name: digest(os.path.join(folder, name)) for name in sorted(os.listdir(folder))}


LOCATED = re.compile(r"^(?P<where>[^\s:][^:]*?)(?::(?P<line>\d+)(?::(?P<column>\d+))?)?: error: ", re.M)


def command_for(r, cli, folder):
    """One command on scene.toml, with outputs that already exist (their contents must survive
    a failed run)."""
    choice = r.choice(["check", "check", "simulate", "simulate", "export", "render", "field",
                       "export-field"])
    scene = "scene.toml"
    if choice == "check":
        return [cli, "check", scene], []
    if choice == "simulate":
        out = r.choice(["out.bin", "out.bin", "out.csv", scene, "/dev/null", "missing/out.bin"])
        return [cli, "simulate", scene, "--steps", str(r.choice([1, 3])), "-o", out] + \
            r.choice([[], [], ["--dt", r.choice(["nan", "1e-12", "0.01", "inf"])]]), [out]
    if choice == "export":
        out = r.choice(["out.glb", "out.glb", "out.usda", "out.pc2"])
        detail = r.choice([[], [], ["--segments-per-joint", r.choice(["2", "7", "0"])]]) \
            if out == "out.glb" else []
        return [cli, "export", scene, "--duration", "0.1", "-o", out] + detail, \
            [out] + (["out.obj"] if out == "out.pc2" else [])
    if choice == "export-field":
        box = r.choice(["-1,-1,0:1,1,1", "-1,-1,0:1,1,1", "1,1,1:0,0,0", "nan,0,0:1,1,1",
                        "0,0,0:1e300,1,1", "0,0,0:1,1"])
        voxel = r.choice(["0.25", "0.25", "1e-9", "0", "nan"])
        frames = r.choice([[], [], ["--frames", "2"], ["--frames", "0"]])
        return [cli, "export-field", scene, "--box", box, "--voxel", voxel, "-o", "flow.vdb"] + \
            frames, ["flow.vdb", "flow.0000.vdb", "flow.0001.vdb"]
    if choice == "field":
        return [cli, "field", scene, "--time", r.choice(["0", "0", "nan", "1e999"])], []
    size = r.choice(["32x32", "32x32", "48x32", "4294967312x16", "0x0"])
    poster = r.choice([[], [], ["--poster", "poster.png"], ["--poster", "missing/p.png"]])
    camera = r.choice([[], ["--camera", "nan,nan,nan:0,0,0"], ["--camera", "0,-1,0.5:0,0,0"]])
    return [cli, "render", scene, "--frames", "2", "--size", size, "-o", "out.png"] + poster + \
        camera, ["out.png"] + poster[1:]


def check_run(case, argv, outputs, folder, before, result, elapsed):
    problems = []
    code, err = result.returncode, result.stderr.decode("utf-8", "replace")
    if code < 0:
        problems.append(f"killed by signal {-code}")
    elif code not in (0, 2):
        problems.append(f"exit code {code}")
    if "internal error" in err:
        problems.append("an internal error")
    if elapsed >= TIME_LIMIT:
        problems.append(f"no result within {TIME_LIMIT} s")
    if code == 2:
        located = [m for m in LOCATED.finditer(err)]
        names = ("scene.toml", "--", "<stdin>") + tuple(outputs)
        if not any(m.group("where").startswith(names) or m.group("where").endswith(names)
                   for m in located) and "Run with --help" not in err:
            problems.append("exit 2 without an error naming the scene, an option or an output")
        # A problem inside the scene file is placed in it: file:line:column, unless it is about
        # the scene as a whole (its size, its memory), which has no single place.
        whole_scene = ("needs about", "the file is", "more problems are not shown")
        scene_errors = [m for m in located if m.group("where") == "scene.toml"]
        placed = re.search(r"^scene\.toml:\d+:\d+: (error|warning): ", err, re.M)
        if scene_errors and not placed and not any(w in err for w in whole_scene) \
                and "scene.toml" not in outputs:
            problems.append("an error in the scene file without its line and column")
    after = snapshot(folder)
    left = [n for n in after if ".tmp-" in n]
    if left:
        problems.append(f"temporary files left: {left}")
    for name, old in before.items():
        new = after.get(name)
        if code != 0 and new != old:
            problems.append(f"{name} changed by a failed run")
        if code == 0 and name not in outputs and new != old:
            problems.append(f"{name}, not an output, changed")
    return problems, err


def interrupted_run(r, cli, folder):
    """A long run killed by SIGTERM or SIGINT (a simulate; a video, with its ffmpeg child; a
    folder of frames) must leave its old output and no temporary."""
    out, argv = r.choice([
        ("out.bin", ["simulate", "scene.toml", "--steps", "100000000", "-o", "out.bin"]),
        ("out.mp4", ["render", "scene.toml", "--frames", "100000", "--size", "32x32", "-o",
                     "out.mp4"]),
        ("frames", ["render", "scene.toml", "--frames", "100000", "--size", "32x32", "-o",
                    "frames"]),
    ])
    with open(os.path.join(folder, "out.mp4"), "w") as f:
        f.write("an older video\n")
    before = snapshot(folder)
    process = subprocess.Popen([cli] + argv, cwd=folder, stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, preexec_fn=limit_resources)
    time.sleep(r.choice([0.3, 1.0, 2.0]))
    sent = r.choice(ENDING_SIGNALS)
    process.send_signal(sent)
    process.wait(timeout=TIME_LIMIT)
    time.sleep(0.2)  # an orphaned child would still be writing
    after = snapshot(folder)
    problems = [f"temporary left after a signal: {n}" for n in after if ".tmp-" in n]
    if process.returncode not in (0, 2, -sent):
        problems.append(f"exit code {process.returncode} after a signal")
    if after.get(out) != before.get(out) and process.returncode != 0:
        problems.append(f"{out} damaged by an interrupted run")
    return [f"{' '.join(argv)}: {p}" for p in problems]


# Every signal whose default action ends the process (not the program's own faults).
ENDING_SIGNALS = [signal.SIGHUP, signal.SIGINT, signal.SIGQUIT, signal.SIGTERM, signal.SIGUSR1,
                  signal.SIGUSR2, signal.SIGALRM, signal.SIGVTALRM, signal.SIGPROF,
                  signal.SIGXCPU, signal.SIGXFSZ]

PRECIOUS = "precious data that is not the program's\n"


def plant_at_temporary_names(folder, names):
    """What an attacker who can write the folder plants where the old scheme's temporaries went
    (NAME.tmp-PID and NAME.tmp-PID.N for the next few process ids): links to a victim file
    outside the outputs, and folders of somebody else's data. Returns what must survive."""
    victim = os.path.join(folder, "victim.txt")
    with open(victim, "w") as f:
        f.write(PRECIOUS)
    try:
        with open("/proc/sys/kernel/ns_last_pid") as f:
            last = int(f.read())
    except OSError:
        last = os.getpid()
    planted = []
    for pid in range(last + 1, last + 40):
        for name in names:
            for suffix in ("", ".0", ".1"):
                where = os.path.join(folder, f"{name}.tmp-{pid}{suffix}")
                if pid % 2:
                    os.symlink(victim, where)
                else:
                    os.mkdir(where)
                    with open(os.path.join(where, "theirs.txt"), "w") as f:
                        f.write(PRECIOUS)
                planted.append(where)
    return victim, planted


def planted_intact(victim, planted):
    problems = []
    with open(victim) as f:
        if f.read() != PRECIOUS:
            problems.append("the victim behind a planted link was written")
    for where in planted:
        if os.path.islink(where):
            if os.readlink(where) != victim:
                problems.append(f"a planted link was changed: {where}")
        elif not os.path.isdir(where):
            problems.append(f"a planted folder was removed or replaced: {where}")
        else:
            try:
                with open(os.path.join(where, "theirs.txt")) as f:
                    intact = f.read() == PRECIOUS
            except OSError:
                intact = False
            if not intact:
                problems.append(f"somebody else's data in a planted folder was touched: {where}")
    return problems


def output_attack(r, cli, folder):
    """An output's surroundings under attack: links and folders planted at temporary names,
    outputs that are links, other spellings of one file, stdout as an output, and any ending
    signal. Whatever the scene, the run may not touch anything but its outputs."""
    kind = r.choice(["planted", "planted", "link", "spelling", "stdout", "signal"])
    if kind in ("planted", "signal"):
        victim, planted = plant_at_temporary_names(folder, ["out.bin", "frames", "out.png"])
        argv = r.choice([
            ["simulate", "scene.toml", "--steps", "3", "-o", "out.bin"],
            ["render", "scene.toml", "--frames", "2", "--size", "32x32", "-o", "frames"],
            ["render", "scene.toml", "--frames", "1", "--size", "32x32", "-o", "out.png"],
        ])
        if kind == "signal":
            argv = ["simulate", "scene.toml", "--steps", "100000000", "-o", "out.bin"]
        signalled = r.choice(ENDING_SIGNALS) if kind == "signal" else None
        process = subprocess.Popen([cli] + argv, cwd=folder, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                   preexec_fn=limit_resources)
        if signalled is not None:
            time.sleep(r.choice([0.2, 0.5, 1.0]))
            process.send_signal(signalled)
        try:
            _, err = process.communicate(timeout=TIME_LIMIT)
        except subprocess.TimeoutExpired:
            process.kill()
            _, err = process.communicate()
            return argv, [f"no result within {TIME_LIMIT} s"]
        problems = planted_intact(victim, planted)
        code = process.returncode
        if code < 0 and -code != signalled:
            problems.append(f"killed by signal {-code}")
        elif code not in (0, 2) and code >= 0:
            problems.append(f"exit code {code}")
        if b"internal error" in err:
            problems.append("an internal error")
        ours = [n for n in os.listdir(folder) if ".tmp-" in n and
                os.path.join(folder, n) not in planted]
        if ours:
            problems.append(f"temporaries left: {ours}")
        return argv, problems
    if kind == "link":
        with open(os.path.join(folder, "target.bin"), "w") as f:
            f.write("old\n")
        os.symlink("target.bin", os.path.join(folder, "link.bin"))
        argv = ["simulate", "scene.toml", "--steps", "2", "-o", "link.bin"]
        result = subprocess.run([cli] + argv, cwd=folder, capture_output=True,
                                timeout=TIME_LIMIT, preexec_fn=limit_resources)
        problems = [] if result.returncode in (0, 2) else [f"exit code {result.returncode}"]
        if not os.path.islink(os.path.join(folder, "link.bin")):
            problems.append("the output link was replaced by a file")
        with open(os.path.join(folder, "target.bin"), "rb") as f:
            written = f.read(7) == b"ANEMSIM"
        if written != (result.returncode == 0):
            problems.append("the link's target does not hold the run's result")
        return argv, problems
    if kind == "spelling":
        first = r.choice(["out.png", "./out.png"])
        second = r.choice(["./out.png", "sub/../out.png", os.path.join(folder, "out.png")])
        os.makedirs(os.path.join(folder, "sub"), exist_ok=True)
        argv = ["render", "scene.toml", "--size", "32x32", "-o", first, "--poster", second]
        before = snapshot(folder)
        result = subprocess.run([cli] + argv, cwd=folder, capture_output=True,
                                timeout=TIME_LIMIT, preexec_fn=limit_resources)
        err = result.stderr.decode("utf-8", "replace")
        problems = [] if result.returncode == 2 else [f"exit code {result.returncode}, not 2"]
        if result.returncode == 2 and "same file" not in err and "scene.toml" not in err:
            problems.append("two spellings of one output were not named as one file")
        if snapshot(folder) != before:
            problems.append("a refused run changed the folder")
        return argv, problems
    argv = ["simulate", "scene.toml", "--steps", "2", "-o",
            r.choice(["/dev/stdout", "/proc/self/fd/1", "/dev/fd/1"])]
    result = subprocess.run([cli] + argv, cwd=folder, capture_output=True, timeout=TIME_LIMIT,
                            preexec_fn=limit_resources)
    problems = [] if result.returncode in (0, 2) else [f"exit code {result.returncode}"]
    if result.returncode == 0 and not result.stdout.startswith(b"ANEMSIM"):
        problems.append("stdout as an output did not get the recording (or got messages first)")
    if b"simulated " in result.stdout:
        problems.append("the run's messages were mixed into the data on stdout")
    return argv, problems


# ---- the Python module --------------------------------------------------------------------

PYTHON_PATH = None  # --python-path: the folder holding the built `anemone` package

# Hostile calls into the module, each a line of Python with {v} for a random value; every one
# must return or raise one of the exceptions a Python user expects, never crash the process.
PYTHON_CALLS = [
    "anemone.SimulationWriter('out.bin', [{i}, {i}], {i}, {v})",
    "w = anemone.SimulationWriter('out.bin', [3], 2, 0.05); w.frame(0, 0.0, np.zeros(({i}, 3)))",
    "anemone.read_simulation({path})",
    "anemone.read_bake({path})",
    "anemone.merge_bake('.', {path})",
    "anemone.PointCacheWriter('out.pc2', {i})",
    "anemone.WorldDesc().add_fiber(np.array([[0, 0, 0], [0, 0, 0.1]]), np.full(2, 0.01), "
    "stiffness={v}, exponent={v})",
    "anemone.meadow_benchmark(blades={i}, nodes={i}, fish={i}, threads={i})",
    "anemone.World(scene, threads={i})",
    "anemone.Skin(anemone.World(scene), {i})",
    "anemone.rewrite_scene({text}, scene)",
    "anemone.terrain_mesh(anemone.World(scene), {i})",
    "anemone.World(scene).run({i}, every=1)",  # a long one is interruptible, not refused
    "anemone.World(scene).field.velocity(np.full((3, 3), {v}), {v})",
]
PYTHON_INTS = [-2**63, -2**31, -1, 0, 1, 2, 3, 7, 1025, 100001, 2**31, 2**32, 2**63 - 1]
PYTHON_PATHS = ["'fifo'", "'folder'", "'garbage.bin'", "'short.bin'", "'/dev/zero'", "'link'",
                "'out.bin'", "'manifest.json'"]
PYTHON_TEXTS = ["'a' + '.a' * 1000000 + ' = 1'", "'[' + '.'.join(['h'] * 200000) + ']'",
                "'[[fiber]]\\nnodes = 1'", "'\\x00' * 1000"]
PYTHON_ALLOWED = "(ValueError, TypeError, OSError, IndexError, OverflowError, MemoryError)"


def python_case(r, folder, scene):
    """A Python script of 1 to 4 hostile calls among hostile files; it must end with exit 0
    (every call returned or raised an expected exception) and the module still usable."""
    os.mkfifo(os.path.join(folder, "fifo"))
    os.mkdir(os.path.join(folder, "folder"))
    with open(os.path.join(folder, "garbage.bin"), "wb") as f:
        f.write(b"ANEMSIM\0" + bytes(r.randrange(256) for _ in range(r.choice([0, 8, 40, 300]))))
    with open(os.path.join(folder, "short.bin"), "wb") as f:
        f.write(b"ANEMSIM\0\1\0\0\0")
    os.symlink("/etc/hostname", os.path.join(folder, "link"))
    with open(os.path.join(folder, "manifest.json"), "w") as f:
        f.write(r.choice(['{"format": "anemone-bake", "shards": [{"file": "/etc/passwd"}]}',
                          "[" * 100000, '{"format": "anemone-bake", "fiber_count": 1e300}',
                          "garbage"]))
    lines = []
    for _ in range(r.randint(1, 4)):
        template = r.choice(PYTHON_CALLS)
        call = template.format(i=r.choice(PYTHON_INTS), v=repr(r.choice(HUGE_NUMBERS)),
                               path=r.choice(PYTHON_PATHS), text=r.choice(PYTHON_TEXTS))
        call = call.replace("inf", "float('inf')").replace("nan", "float('nan')")
        lines.append(f"try:\n    {call}\nexcept {PYTHON_ALLOWED} as e:\n"
                     f"    print('refused:', type(e).__name__, str(e)[:200])")
    script = ("import numpy as np\nimport anemone\n"
              f"scene = anemone.load_scene({scene!r})\n" + "\n".join(lines) +
              "\nanemone.World(scene).step()\nprint('usable')\n")
    with open(os.path.join(folder, "case.py"), "w") as f:
        f.write(script)
    before = snapshot(folder)
    env = dict(os.environ, PYTHONPATH=PYTHON_PATH)
    start = time.monotonic()
    try:
        result = subprocess.run([sys.executable, "case.py"], cwd=folder, capture_output=True,
                                timeout=TIME_LIMIT, preexec_fn=limit_resources, env=env)
    except subprocess.TimeoutExpired:
        return ["python", script], [f"no result within {TIME_LIMIT} s"], ""
    err = result.stderr.decode("utf-8", "replace")
    problems = []
    if result.returncode < 0:
        problems.append(f"killed by signal {-result.returncode}")
    elif result.returncode != 0:
        problems.append(f"exit code {result.returncode} (an unexpected exception)")
    elif b"usable" not in result.stdout:
        problems.append("the module was not usable afterwards")
    after = snapshot(folder)
    for name in after:
        if ".tmp-" in name:
            problems.append(f"temporary left: {name}")
    for name, old in before.items():
        if name not in ("out.bin", "out.pc2") and after.get(name) != old:
            problems.append(f"{name} changed")
    if time.monotonic() - start >= TIME_LIMIT:
        problems.append(f"no result within {TIME_LIMIT} s")
    return ["python", script], problems, err


def run_case(case, r, cli, root, pooled):
    folder = os.path.join(root, f"case-{case}")
    os.makedirs(folder)
    imports = write_imports(folder, os.path.join(root, "pool"), pooled)
    scene = base_tables(r)
    for _ in range(r.choice([0, 0, 1, 1, 1, 2, 3])):
        try:
            mutate(r, scene, imports)
        except (TypeError, AttributeError, KeyError, IndexError, ValueError):
            pass  # an earlier mutation changed the shape this one expected: skip it
    text = textual_mutation(r, to_toml(scene))
    with open(os.path.join(folder, "scene.toml"), "w", encoding="latin-1") as f:
        f.write(text)
    for name in ("out.bin", "out.csv", "out.glb", "out.usda", "out.png", "poster.png", "flow.vdb"):
        with open(os.path.join(folder, name), "w") as f:
            f.write(f"an older {name} that a failed run must keep\n")
    if r.random() < 0.05:
        return folder, ["interrupted"], interrupted_run(r, cli, folder), "", "signal"
    if r.random() < 0.15:
        argv, problems = output_attack(r, cli, folder)
        return folder, [cli] + argv, problems, "", "outputs"
    if PYTHON_PATH and r.random() < 0.15:
        scene_file = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                  "scenes", "fig12-hole.toml")
        argv, problems, err = python_case(r, folder, os.path.abspath(scene_file))
        return folder, argv, problems, err, "python"
    argv, outputs = command_for(r, cli, folder)
    before = snapshot(folder)
    start = time.monotonic()
    try:
        points = r.choice([b"0 0 0.1\n0.1 0 0\n", b"nan nan nan\n", b"1e999 0 0\n",
                           b"1 2\n", b"0 0 0 " * 100000 + b"\n", b"# only a comment\n"])
        result = subprocess.run(argv, cwd=folder, capture_output=True, timeout=TIME_LIMIT,
                                preexec_fn=limit_resources, input=points)
    except subprocess.TimeoutExpired as e:
        result = subprocess.CompletedProcess(argv, 124, e.stdout or b"", e.stderr or b"")
    problems, err = check_run(case, argv, outputs, folder, before, result,
                              time.monotonic() - start)
    return folder, argv, problems, err, result.returncode


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", required=True)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cases", type=int, default=100)
    parser.add_argument("--seconds", type=float, default=0, help="run until then (open-ended)")
    parser.add_argument("--keep", help="folder for failing cases (default: a temporary one)")
    parser.add_argument("--python-path",
                        help="also throw hostile calls at the Python module found here")
    parser.add_argument("--sanitized", action="store_true",
                        help="the program is built with AddressSanitizer")
    args = parser.parse_args()
    # Under a test runner the standard streams may be closed; a pipe made then would take their
    # numbers and be inherited by every child as its stdin.
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            os.dup2(os.open(os.devnull, os.O_RDWR), fd)
    global SANITIZED, PYTHON_PATH
    SANITIZED = args.sanitized
    if args.python_path and os.path.isdir(os.path.join(args.python_path, "anemone")):
        PYTHON_PATH = os.path.abspath(args.python_path)
    if SANITIZED:
        os.environ["ASAN_OPTIONS"] = (os.environ.get("ASAN_OPTIONS", "") +
                                      f":hard_rss_limit_mb={MEMORY_LIMIT >> 20}:detect_leaks=0")
    cli = os.path.abspath(args.cli)
    root = tempfile.mkdtemp(prefix="anemone-hostile-")
    keep = args.keep or tempfile.mkdtemp(prefix="anemone-hostile-failures-")
    r = random.Random(args.seed)
    pooled = write_import_pool(os.path.join(root, "pool"), r)
    failures, case, start, codes = 0, 0, time.monotonic(), {}
    while (case < args.cases) if args.seconds <= 0 else (time.monotonic() - start < args.seconds):
        folder, argv, problems, err, code = run_case(case, r, cli, root, pooled)
        command = "python" if argv[0] == "python" else \
            f"{argv[1] if len(argv) > 1 else argv[0]}:{code}"
        codes[command] = codes.get(command, 0) + 1
        if problems:
            failures += 1
            kept = os.path.join(keep, os.path.basename(folder))
            shutil.copytree(folder, kept, symlinks=True, ignore=shutil.ignore_patterns("*.obj", "fifo"))
            print(f"FAIL case {case} (seed {args.seed}): {' '.join(map(str, argv))}")
            for p in problems:
                print(f"    {p}")
            print("    stderr: " + err.strip().replace("\n", "\n            ")[:2000])
            print(f"    kept in {kept}")
        shutil.rmtree(folder)
        case += 1
    shutil.rmtree(root)
    print(f"hostile: {case} cases, seed {args.seed}, {failures} failing, "
          f"{time.monotonic() - start:.0f} s; command:exit code counts {dict(sorted(codes.items()))}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
