"""The suite's cell layouts, unlike the paper's cell: tables 0.10 to 0.25 m below WAIST; open boxes,
cages and trays on the left, right and in the centre; a low and a tall wall standing across the
table between the arms (along x at y = 0); shelves (a board on posts). Each layout names the spots
where an object may start or be put, on its support surfaces, in the WAIST frame (metres).
"""
from collections import namedtuple

import generate_cells as cells

# A place on a support surface where an object may rest. side: which of the robot's sides it is
# on (right y < 0, left y > 0, centre), what a wall between the arms separates.
Spot = namedtuple("Spot", "surface x y side")
# A task the layout makes impossible on purpose: why (a short tag), the object and how it
# starts, and the target as task.json gives it.
Impossible = namedtuple("Impossible", "why object rest start target")
Layout = namedtuple("Layout", "name note surfaces obstacles spots wall impossible")


def side_of(y):
    return "right" if y < -0.02 else "left" if y > 0.02 else "centre"


def spots(surface, *points):
    return [Spot(surface, x, y, side_of(y)) for x, y in points]


def tray(prefix, x0, x1, y0, y1, base):
    """A tray: an open box with 3 cm walls."""
    return cells.open_box(prefix, x0, x1, y0, y1, base + 0.03, base)


def deep_box(prefix, x0, x1, y0, y1, base):
    """An open box with 6 cm walls, as the paper cell's."""
    return cells.open_box(prefix, x0, x1, y0, y1, base + 0.06, base)


def wall_across(height, x0, x1, base, thickness=0.02):
    """A wall standing on the table along x at y = 0, between the arms, and its top (too narrow to
    put anything on)."""
    top = base + height
    return ([("wall", (x0, -thickness / 2, base), (x1, thickness / 2, top), "wall_slab")],
            cells.surface("wall_top", x0, x1, -thickness / 2, thickness / 2, top))


def shelf(prefix, x0, x1, y0, y1, top, base):
    """A shelf: a 2 cm board over [x0,x1] x [y0,y1] with its top at `top`, on four 2 x 2 cm posts
    standing on the table under its corners. Returns its obstacles and the board's surface."""
    board = [(f"{prefix}_board", (x0, y0, top - 0.02), (x1, y1, top), "support_slab")]
    posts = [(f"{prefix}_post_{i}", (x, y, base), (x + 0.02, y + 0.02, top - 0.02), "convex")
             for i, (x, y) in enumerate([(x0, y0), (x1 - 0.02, y0), (x0, y1 - 0.02), (x1 - 0.02, y1 - 0.02)])]
    return board + posts, cells.surface(prefix, x0, x1, y0, y1, top)


def layout(name, note, top, parts, spot_list, impossible, wall=False):
    obstacles, table = cells.table(top)
    surfaces = [table]
    for part_obstacles, part_surface in parts:
        obstacles += part_obstacles
        if part_surface:
            surfaces.append(part_surface)
    return Layout(name, note, surfaces, obstacles, spot_list, wall, impossible)


def two_boxes_low():
    top = -0.25
    return layout("two_boxes_low", "a low table (0.25 m below WAIST) with an open box on each side", top,
                  [deep_box("right_box", 0.21, 0.35, -0.36, -0.22, top), deep_box("left_box", 0.21, 0.35, 0.22, 0.36, top)],
                  spots("right_box", (0.28, -0.29)) + spots("left_box", (0.28, 0.29))
                  + spots("table", (0.20, -0.10), (0.20, 0.10), (0.20, 0.0), (0.32, 0.0)),
                  [Impossible("target-out-of-reach", "box_6x3x8", "standing", Spot("right_box", 0.28, -0.29, "right"),
                              {"surface": "table", "point": [0.70, 0.0]})])


def centre_cage_high():
    top = -0.10
    return layout("centre_cage_high", "a high table (0.10 m below WAIST), a cage in the centre, a tray on the right", top,
                  [(cells.cage("centre_cage", 0.25, 0.39, -0.07, 0.07, 0.08, top), None),
                   tray("right_tray", 0.20, 0.38, -0.45, -0.21, top)],
                  spots("table", (0.32, 0.0), (0.28, 0.22), (0.28, 0.36), (0.42, 0.22), (0.42, -0.14))
                  + spots("right_tray", (0.29, -0.33), (0.25, -0.27)),
                  [Impossible("start-out-of-reach", "cylinder16_5x10", "standing", Spot("table", 0.66, 0.35, "left"),
                              {"surface": "table", "point": [0.32, 0.0]})])


def left_tray_right_cage():
    top = -0.15
    return layout("left_tray_right_cage", "a table 0.15 m below WAIST, a tray on the left, a cage on the right", top,
                  [tray("left_tray", 0.20, 0.38, 0.20, 0.44, top), (cells.cage("right_cage", 0.21, 0.35, -0.35, -0.21, 0.08, top), None)],
                  spots("left_tray", (0.29, 0.32), (0.25, 0.26)) + spots("table", (0.28, -0.28), (0.30, 0.0), (0.25, -0.12), (0.25, 0.12)),
                  [Impossible("target-in-collision", "box_4x4x14", "lying", Spot("left_tray", 0.29, 0.32, "left"),
                              {"surface": "table", "point": [0.355, -0.28]})])


def three_trays():
    top = -0.12
    return layout("three_trays", "a table 0.12 m below WAIST with trays on the left, in the centre and on the right", top,
                  [tray("left_tray", 0.20, 0.36, 0.22, 0.40, top), tray("centre_tray", 0.22, 0.38, -0.08, 0.08, top),
                   tray("right_tray", 0.20, 0.36, -0.40, -0.22, top)],
                  spots("left_tray", (0.28, 0.31), (0.25, 0.27)) + spots("centre_tray", (0.30, 0.0), (0.27, 0.04))
                  + spots("right_tray", (0.28, -0.31), (0.25, -0.27)),
                  [Impossible("no-stable-face-down", "l_block_8x3x8", "standing", Spot("right_tray", 0.28, -0.31, "right"),
                              {"surface": "left_tray", "point": [0.28, 0.31], "face_down": "+z"})])


def low_wall():
    top = -0.20
    return layout("low_wall", "a table 0.20 m below WAIST with a low wall (8 cm) across it between the arms", top,
                  [wall_across(0.08, 0.16, 0.70, top)],
                  spots("table", (0.25, -0.15), (0.32, -0.25), (0.25, -0.35), (0.22, -0.07),
                        (0.25, 0.15), (0.32, 0.25), (0.25, 0.35), (0.22, 0.07)),
                  [Impossible("target-surface-too-small", "box_6x3x8", "standing", Spot("table", 0.25, -0.15, "right"),
                              {"surface": "wall_top", "point": [0.30, 0.0]})],
                  wall=True)


def tall_wall():
    top = -0.12
    return layout("tall_wall", "a table 0.12 m below WAIST with a tall wall (28 cm) across its far part between the arms",
                  top, [wall_across(0.28, 0.36, 0.75, top)],
                  spots("table", (0.42, -0.15), (0.42, 0.15), (0.30, -0.25), (0.30, 0.25), (0.25, -0.12), (0.25, 0.12),
                        (0.45, -0.28), (0.45, 0.28)),
                  [Impossible("target-out-of-reach", "box_4x4x14", "standing", Spot("table", 0.42, -0.15, "right"),
                              {"surface": "table", "point": [0.66, 0.30]})],
                  wall=True)


def shelf_left():
    top = -0.22
    return layout("shelf_left", "a table 0.22 m below WAIST, a shelf on the left (its board 14 cm up), a tray on the right", top,
                  [shelf("left_shelf", 0.20, 0.36, 0.16, 0.40, top + 0.14, top), tray("right_tray", 0.20, 0.38, -0.44, -0.20, top)],
                  spots("left_shelf", (0.28, 0.28), (0.30, 0.22), (0.26, 0.34)) + spots("table", (0.28, 0.0), (0.25, -0.12))
                  + spots("right_tray", (0.29, -0.32)),
                  [Impossible("target-off-surface", "cylinder16_5x10", "standing", Spot("right_tray", 0.29, -0.32, "right"),
                              {"surface": "left_shelf", "point": [0.28, 0.45]})])


def left_cage_right_box():
    top = -0.18
    return layout("left_cage_right_box", "a table 0.18 m below WAIST, a cage on the left, an open box on the right (the paper "
                  "cell mirrored, lower)", top,
                  [(cells.cage("left_cage", 0.21, 0.35, 0.21, 0.35, 0.08, top), None),
                   deep_box("right_box", 0.21, 0.35, -0.35, -0.21, top)],
                  spots("table", (0.28, 0.28), (0.30, 0.0), (0.25, -0.10), (0.25, 0.10), (0.40, 0.05))
                  + spots("right_box", (0.28, -0.28)),
                  [Impossible("start-out-of-reach", "l_block_8x3x8", "lying", Spot("table", 0.62, -0.40, "right"),
                              {"surface": "right_box", "point": [0.28, -0.28]})])


def shelf_centre():
    top = -0.14
    return layout("shelf_centre", "a table 0.14 m below WAIST, a shelf in the centre (its board 12 cm up), an open box on "
                  "the left", top,
                  [shelf("centre_shelf", 0.24, 0.38, -0.10, 0.10, top + 0.12, top), deep_box("left_box", 0.21, 0.35, 0.22, 0.36, top)],
                  spots("centre_shelf", (0.31, 0.0), (0.30, -0.05), (0.30, 0.05)) + spots("left_box", (0.28, 0.29))
                  + spots("table", (0.28, -0.25), (0.24, -0.35), (0.30, 0.18)),
                  [Impossible("start-unreachable-under-shelf", "box_6x3x8", "standing", Spot("table", 0.31, 0.0, "centre"),
                              {"surface": "left_box", "point": [0.28, 0.29]})])


LAYOUTS = [two_boxes_low(), centre_cage_high(), left_tray_right_cage(), three_trays(), low_wall(), tall_wall(),
           shelf_left(), left_cage_right_box(), shelf_centre()]
