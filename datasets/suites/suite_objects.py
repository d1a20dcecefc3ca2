"""The suite's objects: closed meshes in metres, centred on their bounding box, each with a side
under 8 cm for the HiroNX's 100 mm-stroke parallel hands, and the ways each is set down at a
task's start (rpy, the URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)), each a stable resting pose.
"""
import math

import generate_cells as cells

HALF_PI = math.pi / 2


def _number(x):
    return f"{round(x, 6) + 0.0:.6f}"  # + 0.0: never "-0.000000"


def prism_obj(profile, depth, lay_down=False):
    """A prism of `depth` along z over the counter-clockwise `profile` [(x, y), ...], outward
    winding, as OBJ text. Its caps are fans from the profile's first corner, which must see every
    other corner (any corner of a convex profile, the inner corner of an L). With lay_down the
    profile stands in the x-z plane instead, extruded along y (a rotation: (x, y, z) -> (x, -z, y))."""
    n = len(profile)
    v = [(x, y, z) for z in (-depth / 2, depth / 2) for x, y in profile]  # bottom 0..n-1, top n..2n-1
    if lay_down:
        v = [(x, -z, y) for x, y, z in v]
    faces = [(0, k + 1, k) for k in range(1, n - 1)]              # bottom, seen from below
    faces += [(n, n + k, n + k + 1) for k in range(1, n - 1)]      # top
    for k in range(n):
        a, b = k, (k + 1) % n
        faces += [(a, b, n + b), (a, n + b, n + a)]                # sides
    lines = [f"v {_number(x)} {_number(y)} {_number(z)}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def box(sx, sy, sz):
    return cells.box_obj((-sx / 2, -sy / 2, -sz / 2), (sx / 2, sy / 2, sz / 2))


def cylinder(sides, diameter, height):
    """A `sides`-sided prism around z, flat faces facing +-x and +-y (it can lie on one)."""
    r = diameter / 2 / math.cos(math.pi / sides)  # the faces, not the corners, at diameter / 2
    step = 2 * math.pi / sides
    return prism_obj([(r * math.cos((k + 0.5) * step), r * math.sin((k + 0.5) * step)) for k in range(sides)], height)


def l_block(length, thickness, depth):
    """An L standing in the x-z plane on its foot (length along x, `thickness` high), its upright
    (`thickness` wide) at -x, both `length` long, `depth` deep along y: not convex."""
    a, t = length / 2, thickness
    inner = (-a + t, -a + t)
    profile = [inner, (-a + t, a), (-a, a), (-a, -a), (a, -a), (a, -a + t)]
    return prism_obj(profile, depth, lay_down=True)


# name: (OBJ text, kg, {rest name: rpy at the start}).
OBJECTS = {
    "box_4x4x14": (box(0.04, 0.04, 0.14), 0.15,
                   {"standing": (0, 0, 0), "lying": (0, HALF_PI, 0), "lying_across": (HALF_PI, 0, HALF_PI)}),
    "box_6x3x8": (box(0.06, 0.03, 0.08), 0.1,
                  {"standing": (0, 0, 0), "on_its_face": (HALF_PI, 0, 0), "on_its_side": (0, HALF_PI, 0)}),
    "cylinder16_5x10": (cylinder(16, 0.05, 0.10), 0.15, {"standing": (0, 0, 0), "lying": (HALF_PI, 0, 0)}),
    "l_block_8x3x8": (l_block(0.08, 0.03, 0.03), 0.1,
                      {"standing": (0, 0, 0), "lying": (HALF_PI, 0, 0), "on_its_back": (0, -HALF_PI, 0)}),
}


def mesh_vertices(obj_text):
    return [tuple(float(c) for c in line.split()[1:]) for line in obj_text.splitlines() if line.startswith("v ")]
