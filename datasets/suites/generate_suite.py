#!/usr/bin/env python3
"""Writes a suite of manipulation tasks for `cellplan bench --suite`: cell layouts unlike the
paper's (suite_layouts.py: cells/<layout>/scene.json and meshes, as datasets/cells/generate_cells.py
writes them), objects (suite_objects.py: objects/*.obj) and tasks (tasks/*.json, the task.json
format, paths relative to the task file, with a "suite" block saying what each is meant to test).

Tasks are drawn from a seed: for each layout, an object resting in one of its stable poses on one
of the layout's spots, and a target spot (half the time on the robot's other side, a quarter of
the time upside down, sometimes at a given yaw). `cellplan task check` says whether the object
rests clear at its start and which arms reach it (grasp it and lift it off) there and at the
target's candidate placements: the first PER_LAYOUT of a layout's draws that pass are kept, each
labelled with what it needs ("change-of-hands" when no arm reaches both ends, "upside-down",
"wall-between"). Each layout also has a task made impossible on purpose, kept only when the check
refuses it.
The same seed and the same cellplan write the same files, byte for byte.

Run from the repository: python3 datasets/suites/generate_suite.py [--seed N] [--out DIR]
[--cellplan build/app/cellplan] [--jobs 2]. The tasks name the robot ../../../robots/hironx/:
DIR is a folder two below the datasets folder (datasets/suites/NAME), or has robots/ beside its parent.
"""
import argparse
import json
import math
import os
import random
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

sys.dont_write_bytecode = True  # no __pycache__ in the datasets
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "cells"))
sys.path.insert(0, HERE)
import generate_cells as cells  # noqa: E402
from suite_layouts import LAYOUTS, Spot, side_of  # noqa: E402
from suite_objects import OBJECTS, mesh_vertices  # noqa: E402

DEFAULT_SEED = 2014
DRAWS_PER_LAYOUT = 16
PER_LAYOUT = 8
ROBOT = "../../../robots/hironx/hironx.robot.json"
OPTIONS = {"seed": 1, "time_limit": 10.0}
YAWS = [0.0, math.pi / 2, math.pi / 4, -math.pi / 4]
AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}


def rotation(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll), rows of a 3 x 3 matrix."""
    (cr, sr), (cp, sp), (cy, sy) = [(math.cos(a), math.sin(a)) for a in rpy]
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def face_down(rpy):
    """The object-frame axis that points down when the object is turned by rpy (as "+z" names it)."""
    R = rotation(rpy)
    down = [-R[2][i] for i in range(3)]  # R^T (0, 0, -1)
    return max(AXES, key=lambda name: sum(a * b for a, b in zip(AXES[name], down)))


def opposite(face):
    return ("-" if face[0] == "+" else "+") + face[1]


def resting_pose(object_name, rest, spot, surfaces):
    """The object resting on the spot's surface: its lowest point on it."""
    rpy = OBJECTS[object_name][2][rest]
    R = rotation(rpy)
    lowest = min(sum(R[2][i] * v[i] for i in range(3)) for v in mesh_vertices(OBJECTS[object_name][0]))
    z = surfaces[spot.surface]["height"] - lowest
    return {"xyz": [round(spot.x, 6), round(spot.y, 6), round(z, 6) + 0.0], "rpy": list(rpy)}


def task_json(name, note, layout, object_name, initial, target, suite):
    return {"format": "cellplan.task", "version": 1, "name": name, "note": note,
            "scene": f"../cells/{layout.name}/scene.json", "robot": ROBOT,
            "object": {"mesh": f"../objects/{object_name}.obj", "mass": OBJECTS[object_name][1]},
            "initial_pose": initial, "target": target, "options": OPTIONS, "suite": suite}


def draw(layout, rng):
    """One task drawn at random in the layout: (object, rest, start spot, target, target spot)."""
    object_name = rng.choice(sorted(OBJECTS))
    rest = rng.choice(sorted(OBJECTS[object_name][2]))
    start = rng.choice(layout.spots)
    others = [s for s in layout.spots if s != start]
    across = [s for s in others if {s.side, start.side} == {"left", "right"}]
    spot = rng.choice(across if across and rng.random() < 0.5 else others)
    target = {"surface": spot.surface, "point": [spot.x, spot.y]}
    if rng.random() < 0.25:
        target["face_down"] = opposite(face_down(OBJECTS[object_name][2][rest]))
    if rng.random() < 0.3:
        target["yaw"] = round(rng.choice(YAWS), 6)
    return object_name, rest, start, target, spot


def target_spot(target):
    x, y = target["point"]
    return Spot(target["surface"], x, y, side_of(y))


def describe(object_name, rest, start, target, spot):
    note = f"{object_name} {rest.replace('_', ' ')} on {start.surface} ({start.side}) to {spot.surface} ({spot.side})"
    if "face_down" in target:
        note += f", upside down ({target['face_down']} down)"
    if "yaw" in target:
        note += f", at yaw {math.degrees(target['yaw']):g} deg"
    return note


def needs(layout, object_name, rest, start, target, spot, check):
    out = []
    if check["change_of_hands"]:
        out.append("change-of-hands")
    if target.get("face_down") == opposite(face_down(OBJECTS[object_name][2][rest])):
        out.append("upside-down")
    if layout.wall and {start.side, spot.side} == {"left", "right"}:
        out.append("wall-between")
    return out


def arms(counts):
    return sorted(arm for arm, n in counts.items() if n > 0)


def write_json(path, value):
    with open(path, "w") as f:
        json.dump(value, f, indent=1)
        f.write("\n")


def run_checks(cellplan, files, jobs):
    """`cellplan task check --json` of each file: (exit code, its answer), in the files' order."""
    def check(path):
        done = subprocess.run([cellplan, "task", "check", path, "--json"], capture_output=True, text=True)
        if done.returncode not in (0, 1):
            sys.exit(f"generate_suite: cellplan task check {path}: exit {done.returncode}: {done.stderr.strip()}")
        return done.returncode, json.loads(done.stdout)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(check, files))


def write_cells_and_objects(out):
    for layout in LAYOUTS:
        cells.write_cell(os.path.join(out, "cells", layout.name),
                         f"suite layout {layout.name}: {layout.note}; written by datasets/suites/generate_suite.py",
                         layout.surfaces, layout.obstacles)
    os.makedirs(os.path.join(out, "objects"))
    for name, (text, _, _) in sorted(OBJECTS.items()):
        with open(os.path.join(out, "objects", name + ".obj"), "w") as f:
            f.write(text)


def layout_tasks(layout, seed, tasks_dir, cellplan, jobs, verbose):
    """The layout's kept tasks as (file name, task JSON), and how many draws were not kept."""
    surfaces = {s["id"]: s for s in layout.surfaces}
    rng = random.Random(f"{seed}/{layout.name}")
    drawn = [draw(layout, rng) for _ in range(DRAWS_PER_LAYOUT)]
    impossible = [(i.object, i.rest, i.start, i.target, target_spot(i.target)) for i in layout.impossible]
    candidates = []
    for k, (object_name, rest, start, target, spot) in enumerate(drawn + impossible):
        task = task_json(f"candidate_{k}", describe(object_name, rest, start, target, spot), layout, object_name,
                         resting_pose(object_name, rest, start, surfaces), target, {})
        path = os.path.join(tasks_dir, f".candidate_{layout.name}_{k:02d}.json")
        write_json(path, task)
        candidates.append(path)
    checks = run_checks(cellplan, candidates, jobs)
    for path in candidates:
        os.remove(path)

    kept = []
    for k, ((object_name, rest, start, target, spot), (code, check)) in enumerate(zip(drawn, checks)):
        if code != 0 and verbose:
            print(f"  dropped: {describe(object_name, rest, start, target, spot)}: {'; '.join(check['problems'])}",
                  file=sys.stderr)
        if code == 0 and len(kept) < PER_LAYOUT:
            suite = {"layout": layout.name, "expect": "feasible",
                     "needs": needs(layout, object_name, rest, start, target, spot, check),
                     "reach": {"start": arms(check["start"]["arms"]), "target": arms(check["target"]["arms"])}}
            kept.append((object_name, rest, start, target, spot, suite))
    for i, (code, check) in zip(layout.impossible, checks[len(drawn):]):
        if code != 1:
            sys.exit(f"generate_suite: {layout.name}: the task made impossible ({i.why}) passes the check")
        suite = {"layout": layout.name, "expect": "infeasible", "why": i.why, "needs": [], "check": check["problems"]}
        kept.append((i.object, i.rest, i.start, i.target, target_spot(i.target), suite))

    files = []
    for k, (object_name, rest, start, target, spot, suite) in enumerate(kept):
        kind = "infeasible_" + suite["why"].replace("-", "_") if suite["expect"] == "infeasible" else object_name
        name = f"{layout.name}_{k:02d}_{kind}"
        files.append((name + ".json", task_json(name, describe(object_name, rest, start, target, spot), layout, object_name,
                                                 resting_pose(object_name, rest, start, surfaces), target, suite)))
    return files, DRAWS_PER_LAYOUT - sum(1 for *_, s in kept if s["expect"] == "feasible")


def manifest(seed, tasks, dropped):
    feasible = [t for _, t in tasks if t["suite"]["expect"] == "feasible"]
    by_need = {}
    for t in feasible:
        for n in t["suite"]["needs"]:
            by_need[n] = by_need.get(n, 0) + 1
    return {"format": "cellplan.suite", "version": 1, "seed": seed, "written_by": "datasets/suites/generate_suite.py",
            "layouts": [{"name": l.name, "note": l.note} for l in LAYOUTS], "objects": sorted(OBJECTS),
            "tasks": {"feasible": len(feasible), "infeasible": len(tasks) - len(feasible),
                      "feasible_by_need": dict(sorted(by_need.items())), "draws_not_kept": dropped}}


def generate(seed, out, cellplan, jobs, verbose=False):
    robot = os.path.normpath(os.path.join(out, "tasks", ROBOT))
    if not os.path.isfile(robot):
        sys.exit(f"generate_suite: the tasks name the robot {ROBOT}, and {robot} is not there: --out must be "
                 "datasets/suites/NAME, or have robots/ beside its parent")
    work = out.rstrip("/") + ".tmp"
    shutil.rmtree(work, ignore_errors=True)
    write_cells_and_objects(work)
    tasks_dir = os.path.join(work, "tasks")
    os.makedirs(tasks_dir)
    tasks, dropped = [], 0
    for layout in LAYOUTS:
        files, n = layout_tasks(layout, seed, tasks_dir, cellplan, jobs, verbose)
        tasks += files
        dropped += n
        print(f"{layout.name}: {len(files)} tasks", file=sys.stderr)
    for name, task in tasks:
        write_json(os.path.join(tasks_dir, name), task)
    write_json(os.path.join(work, "suite.json"), manifest(seed, tasks, dropped))
    old = out.rstrip("/") + ".old"
    if os.path.exists(out):
        os.rename(out, old)
    os.rename(work, out)
    shutil.rmtree(old, ignore_errors=True)
    return manifest(seed, tasks, dropped)["tasks"]


def main():
    root = os.path.normpath(os.path.join(HERE, "..", ".."))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"draws' seed (default {DEFAULT_SEED})")
    parser.add_argument("--out", default=os.path.join(HERE, "default"), help="suite folder to write (replaced whole)")
    parser.add_argument("--cellplan", default=os.path.join(root, "build", "app", "cellplan"), help="the cellplan program")
    parser.add_argument("--jobs", type=int, default=2, help="checks at a time")
    parser.add_argument("--verbose", action="store_true", help="say why each dropped draw was dropped")
    args = parser.parse_args()
    if not os.access(args.cellplan, os.X_OK):
        sys.exit(f"generate_suite: {args.cellplan}: no cellplan program there (build it, or give --cellplan)")
    print(json.dumps(generate(args.seed, os.path.abspath(args.out), args.cellplan, max(1, args.jobs), args.verbose), indent=1))


if __name__ == "__main__":
    main()
