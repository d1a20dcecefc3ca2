#!/usr/bin/env python3
"""Writes the ground-truth description of the project's default cells, in the scene.json format
(DESIGN.md) with obstacle meshes beside it, in the robot's WAIST frame (metres).

paper_cell: the cell of the first experiment of Harada, Tsuji and Laumond (ICRA 2014): a table in
front of the robot, a cage on the robot's right holding the object, a box on its left. The table
top is 0.20 m below WAIST (demo tables are 0.20-0.25 m below it).
tray_cell: the cell of the paper's real experiment: the same table with a shallow tray within
reach of the right arm and the same box on the left.
bimanual_cell: the same table with a shelf behind the objects' places, 10 cm above the table,
for a tray both hands carry onto it.
table_cell: the same table alone, for the carries across it (a heavy box, a long bar).

Run: python3 generate_cells.py (from this folder).
"""
import json
import os

TABLE_TOP = -0.20


def box_obj(lo, hi):
    """A closed box mesh from its min and max corners, outward winding, as OBJ text."""
    v = [(hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]) for i in range(8)]
    faces = [(0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
             (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5)]
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def surface(id_, x0, x1, y0, y1, z):
    polygon = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]  # counter-clockwise from above
    return {"id": id_, "normal": [0, 0, 1], "offset": -z, "polygon": polygon,
            "area_m2": round((x1 - x0) * (y1 - y0), 6), "height": z}


def walls(prefix, x0, x1, y0, y1, z0, z1, t):
    """Four walls of thickness t standing around the inner rectangle [x0,x1] x [y0,y1]."""
    return [(f"{prefix}_wall_back", (x1, y0 - t, z0), (x1 + t, y1 + t, z1)),
            (f"{prefix}_wall_front", (x0 - t, y0 - t, z0), (x0, y1 + t, z1)),
            (f"{prefix}_wall_right", (x0, y0 - t, z0), (x1, y0, z1)),
            (f"{prefix}_wall_left", (x0, y1, z0), (x1, y1 + t, z1))]


def table(top=TABLE_TOP, x0=0.15, x1=0.75, y0=-0.60, y1=0.60, id_="table"):
    """The table in front of the robot, 4 cm thick: its obstacle and its support surface."""
    return ([(id_, (x0, y0, top - 0.04), (x1, y1, top), "support_slab")],
            surface(id_, x0, x1, y0, y1, top))


def open_box(prefix, x0, x1, y0, y1, wall_top, base=TABLE_TOP):
    """An open box standing on the table (its top at base): a 1 cm floor under 1 cm walls around
    [x0,x1] x [y0,y1] inside, the walls reaching wall_top. Returns its obstacles and its floor's
    support surface."""
    floor_top = base + 0.01
    obstacles = [(f"{prefix}_floor", (x0 - 0.01, y0 - 0.01, base), (x1 + 0.01, y1 + 0.01, floor_top),
                  "support_slab")]
    obstacles += [(n, lo, hi, "wall_slab") for n, lo, hi in walls(prefix, x0, x1, y0, y1, floor_top, wall_top, 0.01)]
    return obstacles, surface(prefix, x0, x1, y0, y1, floor_top)


def cage(prefix, x0, x1, y0, y1, height, base=TABLE_TOP):
    """A cage: 1 cm walls of the given height around [x0,x1] x [y0,y1], standing on the table (its
    top at base) without a floor: what stands inside rests on the table."""
    return [(n, lo, hi, "wall_slab") for n, lo, hi in walls(prefix, x0, x1, y0, y1, base, base + height, 0.01)]


def left_box():
    # Box on the left: 1 cm floor, 6 cm walls, 16 x 16 cm inside.
    return open_box("left_box", 0.20, 0.36, 0.21, 0.37, TABLE_TOP + 0.06)


def write_cell(out, note, surfaces, obstacles):
    os.makedirs(os.path.join(out, "meshes"), exist_ok=True)
    scene = {
        "format": "cellplan.scene", "version": 1, "frame": "WAIST", "up": [0, 0, 1],
        "note": note,
        "support_surfaces": surfaces,
        "obstacles": [],
    }
    for name, lo, hi, kind in obstacles:
        path = os.path.join("meshes", name + ".obj")
        with open(os.path.join(out, path), "w") as f:
            f.write(box_obj(lo, hi))
        scene["obstacles"].append({"id": name, "mesh": path, "kind": kind})
    with open(os.path.join(out, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


def paper_cell(out):
    obstacles, table_top = table()
    # Cage on the right: 16 x 16 cm inside, 8 cm walls, standing on the table.
    obstacles += cage("right_cage", 0.20, 0.36, -0.36, -0.20, 0.08)
    box_obstacles, box_floor = left_box()
    write_cell(out, "ground truth of the paper's first experiment cell, written by generate_cells.py",
               [table_top, box_floor], obstacles + box_obstacles)


def tray_cell(out):
    table_obstacles, table_top = table()
    # Tray within reach of the right arm: 1 cm floor, 3 cm walls, 20 x 26 cm inside.
    tray_obstacles, tray_floor = open_box("tray", 0.20, 0.40, -0.45, -0.19, TABLE_TOP + 0.03)
    box_obstacles, box_floor = left_box()
    write_cell(out, "ground truth of the paper's real experiment cell (a tray and a box on the table), "
               "written by generate_cells.py",
               [table_top, tray_floor, box_floor], table_obstacles + tray_obstacles + box_obstacles)


def bimanual_cell(out):
    table_obstacles, table_top = table()
    # A shelf: a 24 x 70 cm board 10 cm above the table (a block standing on it), out of the way of
    # the objects' places in front of it.
    shelf_top = TABLE_TOP + 0.10
    shelf = [("shelf", (0.36, -0.35, TABLE_TOP), (0.60, 0.35, shelf_top), "support_slab")]
    write_cell(out, "a table with a shelf 10 cm above it behind the objects' places, for two-hand carries, "
               "written by generate_cells.py",
               [table_top, surface("shelf", 0.36, 0.60, -0.35, 0.35, shelf_top)], table_obstacles + shelf)


def table_cell(out):
    obstacles, table_top = table()
    write_cell(out, "the table alone, written by generate_cells.py", [table_top], obstacles)


def extruded_obj(profile, caps, x0, x1):
    """A closed prism: the (y, z) profile (counter-clockwise seen from +x) extruded from x0 to x1,
    its end caps the given triangles of profile indices (counter-clockwise seen from +x)."""
    n = len(profile)
    v = [(x, y, z) for x in (x0, x1) for (y, z) in profile]  # 0..n-1 at x0, n..2n-1 at x1
    faces = [(n + a, n + b, n + c) for a, b, c in caps] + [(c, b, a) for a, b, c in caps]
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]  # outward: the profile's interior is on its left
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def objects(out):
    # The rectangular object of the experiments: 5 x 5 x 10 cm, centred, long axis z.
    with open(os.path.join(out, "box_5x5x10.obj"), "w") as f:
        f.write(box_obj((-0.025, -0.025, -0.05), (0.025, 0.025, 0.05)))
    # A tray 40 cm wide (y) and 16 cm deep (x): a 1 cm floor between two 1 cm end walls 6 cm
    # high, the handles one hand each takes; the frame's origin under its middle. One closed
    # mesh: its U-shaped profile extruded along x.
    profile = [(-0.20, 0.0), (-0.19, 0.0), (0.19, 0.0), (0.20, 0.0), (0.20, 0.06), (0.19, 0.06),
               (0.19, 0.01), (-0.19, 0.01), (-0.19, 0.06), (-0.20, 0.06)]
    caps = [(0, 1, 7), (0, 7, 8), (0, 8, 9), (1, 2, 6), (1, 6, 7), (3, 4, 5), (3, 5, 6), (3, 6, 2)]
    with open(os.path.join(out, "tray_40x16.obj"), "w") as f:
        f.write(extruded_obj(profile, caps, -0.08, 0.08))
    # A box 24 cm long (y), 6 cm across (x) and 8 cm high, centred: heavy, a hand at each end.
    with open(os.path.join(out, "box_6x24x8.obj"), "w") as f:
        f.write(box_obj((-0.03, -0.12, -0.04), (0.03, 0.12, 0.04)))
    # A bar 30 cm long (y), 3 x 3 cm, centred.
    with open(os.path.join(out, "bar_3x30x3.obj"), "w") as f:
        f.write(box_obj((-0.015, -0.15, -0.015), (0.015, 0.15, 0.015)))


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    paper_cell(os.path.join(here, "paper_cell"))
    tray_cell(os.path.join(here, "tray_cell"))
    bimanual_cell(os.path.join(here, "bimanual_cell"))
    table_cell(os.path.join(here, "table_cell"))
    objects(os.path.join(here, "..", "objects"))
