#!/usr/bin/env python3
"""Writes hironx.urdf: the project's own HiroNX description.

Kinematics (joint origins, axes, position limits) are those of the public HiroNX model
(../shared/reference/hironx/README.md); velocity limits are the real robot's. The hand is a
two-finger parallel gripper with a tool frame (TCP) between the fingertips. Collision geometry is
made of primitives sized to enclose each link of the real robot; the URDF has no meshes.

The arms are mirror images, so one description of the right arm serves both: y and roll flip.
Run: python3 generate_urdf.py > hironx.urdf, then `cellplan robot self-collision --write`.
"""
import math

# Real joint velocity limits (rad/s), from the reference README.
VELOCITY = {"CHEST": 1.9199, "HEAD0": 2.618, "HEAD1": 4.363,
            "J0": 3.002, "J1": 2.321, "J2R": 3.752, "J2L": 3.997, "J3": 4.608, "J4": 3.910, "J5": 5.236}
ARM_LIMITS = [(-1.53589, 1.53589), (-2.44346, 1.0472), (-2.75762, 0.0),
              (-2.87979, 1.8326), (-1.74533, 1.74533), (-2.84489, 2.84489)]
ARM_AXES = ["0 0 1", "0 1 0", "0 1 0", "0 0 1", "0 1 0", "1 0 0"]
HAND_STROKE = 0.05   # m per finger: opening 0-100 mm as commanded
HAND_SPEED = 0.1     # m/s per finger
FINGER_GAP = 0.001   # m: the fingers' collision boxes stop short of the pad, so a closed hand is not in self-collision
TCP_X = -0.07        # m along J5's axis: between the finger pads, the hand points along -x of J5's link


def fmt(v):
    return " ".join(f"{x:.12g}" for x in v)


def box(center, size):
    return ("box", center, (0, 0, 0), f'<box size="{fmt(size)}"/>')


def sphere(center, r):
    return ("sphere", center, (0, 0, 0), f'<sphere radius="{r:.12g}"/>')


def cylinder_y(center, r, length):
    return ("cyl", center, (math.pi / 2, 0, 0), f'<cylinder radius="{r:.12g}" length="{length:.12g}"/>')


def capsule(p, q, r):
    """A cylinder from p to q closed by two spheres (URDF has no capsule)."""
    d = [b - a for a, b in zip(p, q)]
    length = math.sqrt(sum(x * x for x in d))
    mid = [(a + b) / 2 for a, b in zip(p, q)]
    # rpy turning z onto d: pitch about y, then yaw about z.
    yaw = math.atan2(d[1], d[0])
    pitch = math.atan2(math.hypot(d[0], d[1]), d[2])
    return [("cyl", mid, (0, pitch, yaw), f'<cylinder radius="{r:.12g}" length="{length:.12g}"/>'),
            sphere(p, r), sphere(q, r)]


def mirror(shape):
    kind, c, rpy, geom = shape
    # Mirroring in y: y flips; a rotation's roll and yaw flip.
    return (kind, (c[0], -c[1], c[2]), (-rpy[0], rpy[1], -rpy[2]), geom)


def link(name, shapes):
    parts = []
    for _, c, rpy, geom in shapes:
        origin = f'<origin xyz="{fmt(c)}" rpy="{fmt(rpy)}"/>'
        for tag in ("visual", "collision"):
            parts.append(f"    <{tag}>{origin}<geometry>{geom}</geometry></{tag}>")
    body = "\n".join(parts)
    return f'  <link name="{name}">\n{body}\n  </link>' if parts else f'  <link name="{name}"/>'


def joint(name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, limits=None, mimic=None):
    lines = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
             f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>']
    if axis:
        lines.append(f'    <axis xyz="{axis}"/>')
    if limits:
        lo, hi, vel, effort = limits
        lines.append(f'    <limit lower="{lo}" upper="{hi}" velocity="{vel}" effort="{effort}"/>')
    if mimic:
        lines.append(f'    <mimic joint="{mimic[0]}" multiplier="{mimic[1]}" offset="0"/>')
    lines.append("  </joint>")
    return "\n".join(lines)


# Right-arm link shapes in each link's frame.
RIGHT_ARM_SHAPES = [
    [sphere((0, 0, 0), 0.06)],                                                  # J0: shoulder housing
    capsule((0, -0.01, -0.05), (0, -0.04, -0.17), 0.042),   # J1: upper arm, down to the elbow housing
    [cylinder_y((-0.015, 0, 0), 0.045, 0.07)],                                  # J2: elbow housing
    capsule((0, 0, -0.07), (0, 0, -0.20), 0.038),   # J3: forearm
    [sphere((0, 0, 0), 0.04)] + capsule((-0.01, 0, -0.03), (-0.035, 0, -0.08), 0.035),  # J4: wrist
    [box((-0.01, 0, 0), (0.05, 0.10, 0.07))],                                   # J5: palm and flange
]
FINGER = box((-0.06, 0.0055 + FINGER_GAP, 0), (0.05, 0.011, 0.02))  # finger A, inner face at y = opening/2 + gap


def arm(side):
    right = side == "R"
    sign = -1 if right else 1
    prefix = f"{side}ARM"
    out = []
    xyzs = [(0, sign * 0.145, 0.370296), (0, 0, 0), (0, sign * 0.095, -0.25), (-0.03, 0, 0), (0, 0, -0.235), (-0.04, 0, -0.09)]
    vel = [VELOCITY["J0"], VELOCITY["J1"], VELOCITY["J2R" if right else "J2L"], VELOCITY["J3"], VELOCITY["J4"], VELOCITY["J5"]]
    parent = "CHEST_JOINT0_Link"
    for i in range(6):
        child = f"{prefix}_JOINT{i}_Link"
        shapes = RIGHT_ARM_SHAPES[i] if right else [mirror(s) for s in RIGHT_ARM_SHAPES[i]]
        out.append(link(child, shapes))
        rpy = (-sign * 0.261799, 0, 0) if i == 0 else (0, 0, 0)
        lo, hi = ARM_LIMITS[i]
        out.append(joint(f"{prefix}_JOINT{i}", "revolute", parent, child, xyzs[i], rpy, ARM_AXES[i], (lo, hi, vel[i], 100)))
        parent = child
    wrist = parent
    hand = f"{side}HAND"
    for k, (mult, shape) in enumerate([(1, FINGER), (-1, mirror(FINGER))]):
        child = f"{hand}_FINGER{k}_Link"
        out.append(link(child, [shape]))
        out.append(joint(f"{hand}_FINGER_JOINT{k}", "prismatic", wrist, child, (0, 0, 0), (0, 0, 0), "0 1 0",
                         (0, HAND_STROKE, HAND_SPEED, 20), None if k == 0 else (f"{hand}_FINGER_JOINT0", -1)))
    # TCP: z along the approach (-x of J5's link), y along the fingers' closing axis.
    out.append(link(f"{prefix}_TCP", []))
    out.append(joint(f"{prefix}_TCP_JOINT", "fixed", wrist, f"{prefix}_TCP", (TCP_X, 0, 0), (0, -math.pi / 2, 0)))
    return out


def main():
    parts = ['<?xml version="1.0"?>',
             "<!-- Generated by generate_urdf.py: edit that, not this. GPL-3.0-or-later. -->",
             '<robot name="HiroNX">',
             link("WAIST", [box((-0.04, 0, -0.12), (0.26, 0.22, 0.24))]),
             link("CHEST_JOINT0_Link", [box((-0.03, 0, 0.20), (0.22, 0.16, 0.36)),
                                        ("cyl", (-0.02, 0, 0.46), (0, 0, 0), '<cylinder radius="0.05" length="0.16"/>')]),
             joint("CHEST_JOINT0", "revolute", "WAIST", "CHEST_JOINT0_Link", (0, 0, 0), axis="0 0 1",
                   limits=(-2.844, 2.844, VELOCITY["CHEST"], 100)),
             link("HEAD_JOINT0_Link", [("cyl", (0, 0, 0.0), (0, 0, 0), '<cylinder radius="0.04" length="0.04"/>')]),
             joint("HEAD_JOINT0", "revolute", "CHEST_JOINT0_Link", "HEAD_JOINT0_Link", (0, 0, 0.5695), axis="0 0 1",
                   limits=(-1.22173, 1.22173, VELOCITY["HEAD0"], 100)),
             link("HEAD_JOINT1_Link", [box((0.02, 0, 0.09), (0.17, 0.19, 0.16))]),
             joint("HEAD_JOINT1", "revolute", "HEAD_JOINT0_Link", "HEAD_JOINT1_Link", (0, 0, 0), axis="0 1 0",
                   limits=(-0.349066, 1.22173, VELOCITY["HEAD1"], 100))]
    parts += arm("R") + arm("L")
    parts.append("</robot>")
    print("\n".join(parts))


if __name__ == "__main__":
    main()
