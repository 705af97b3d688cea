#!/usr/bin/env python3
# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Write ``nao.urdf``: the NAO H25 V5 model used by the whole-body IK.

The numbers are physical facts of Aldebaran's NAO H25 V5 robot model (the same figures as the
BSD-licensed ros-naoqi ``naoV50`` description, cross-checked against the Aldebaran link table):
joint origins, axes and limits (position [rad], velocity [rad/s], effort [N m]); body masses
[kg], centres of mass [m] and inertia tensors about the CoM [kg m^2] in the link frames. All
joint frames have the torso orientation in the zero posture (every ``rpy`` is zero).

Differences from ros-naoqi, on purpose:

- the sole frames ``l_sole``/``r_sole`` are FootHeight = 45.19 mm below the ankle roll axis
  (Aldebaran V3.3+ table, V6 URDF), not 45.11 mm;
- the hands are fixed frames ``l_gripper``/``r_gripper`` (HandOffsetX 57.75 mm, HandOffsetZ
  12.31 mm below the wrist axis on both sides; the ros-naoqi right-hand 12.13 mm is a typo);
  finger placeholders and sensor frames are left out;
- the ankle pitch links are ``LAnklePitchLink``/``RAnklePitchLink`` so that no link shares the
  name of a joint (Pinocchio frame names stay unique);
- RHipYawPitch carries ``<mimic joint="LHipYawPitch"/>``: one motor drives both hips;
- visuals are boxes and cylinders, no meshes;
- each foot has one ``<collision>`` box: the sole rectangle (front +0.100, back -0.050, outer
  0.0517, inner 0.0388 m from the sole point, measured from the foot meshes), 12 mm thick,
  its bottom face on the sole plane (physics engines need it; Pinocchio ignores it).

Run ``python3 generate_nao_urdf.py [output]``; the default output is ``nao.urdf`` next to this
script.
"""
import math
import os
import sys

ROBOT_NAME = 'NaoH25V50'
FOOT_HEIGHT = 0.04519       # [m] ankle roll axis -> sole plane
HAND_OFFSET = (0.05775, 0.0, -0.01231)   # [m] wrist yaw axis -> gripper point
S2 = math.sqrt(0.5)

# name, parent link, child link, origin xyz [m], axis, (lower, upper [rad], velocity [rad/s],
# effort [N m]).
JOINTS = (
    ('HeadYaw', 'torso', 'Neck', (0.0, 0.0, 0.1265), (0, 0, 1),
     (-2.08567, 2.08567, 8.26797, 1.547)),
    ('HeadPitch', 'Neck', 'Head', (0.0, 0.0, 0.0), (0, 1, 0),
     (-0.671952, 0.514872, 7.19407, 1.532)),
    ('LShoulderPitch', 'torso', 'LShoulder', (0.0, 0.098, 0.1), (0, 1, 0),
     (-2.08567, 2.08567, 8.26797, 1.329)),
    ('LShoulderRoll', 'LShoulder', 'LBicep', (0.0, 0.0, 0.0), (0, 0, 1),
     (-0.314159, 1.32645, 7.19407, 1.7835)),
    ('LElbowYaw', 'LBicep', 'LElbow', (0.105, 0.015, 0.0), (1, 0, 0),
     (-2.08567, 2.08567, 8.26797, 1.547)),
    ('LElbowRoll', 'LElbow', 'LForeArm', (0.0, 0.0, 0.0), (0, 0, 1),
     (-1.54462, -0.0349066, 7.19407, 1.532)),
    ('LWristYaw', 'LForeArm', 'l_wrist', (0.05595, 0.0, 0.0), (1, 0, 0),
     (-1.82387, 1.82387, 24.6229, 0.4075)),
    ('LHipYawPitch', 'torso', 'LPelvis', (0.0, 0.05, -0.085), (0, S2, -S2),
     (-1.14529, 0.740718, 4.16174, 3.348)),
    ('LHipRoll', 'LPelvis', 'LHip', (0.0, 0.0, 0.0), (1, 0, 0),
     (-0.379435, 0.79046, 4.16174, 3.348)),
    ('LHipPitch', 'LHip', 'LThigh', (0.0, 0.0, 0.0), (0, 1, 0),
     (-1.53589, 0.48398, 6.40239, 3.023)),
    ('LKneePitch', 'LThigh', 'LTibia', (0.0, 0.0, -0.1), (0, 1, 0),
     (-0.0923279, 2.11255, 6.40239, 3.023)),
    ('LAnklePitch', 'LTibia', 'LAnklePitchLink', (0.0, 0.0, -0.1029), (0, 1, 0),
     (-1.18944, 0.922581, 6.40239, 3.023)),
    ('LAnkleRoll', 'LAnklePitchLink', 'l_ankle', (0.0, 0.0, 0.0), (1, 0, 0),
     (-0.397761, 0.768992, 4.16174, 3.348)),
    ('RHipYawPitch', 'torso', 'RPelvis', (0.0, -0.05, -0.085), (0, S2, S2),
     (-1.14529, 0.740718, 4.16174, 3.348)),
    ('RHipRoll', 'RPelvis', 'RHip', (0.0, 0.0, 0.0), (1, 0, 0),
     (-0.79046, 0.379435, 4.16174, 3.348)),
    ('RHipPitch', 'RHip', 'RThigh', (0.0, 0.0, 0.0), (0, 1, 0),
     (-1.53589, 0.48398, 6.40239, 3.0226)),
    ('RKneePitch', 'RThigh', 'RTibia', (0.0, 0.0, -0.1), (0, 1, 0),
     (-0.0923279, 2.11255, 6.40239, 3.0226)),
    ('RAnklePitch', 'RTibia', 'RAnklePitchLink', (0.0, 0.0, -0.1029), (0, 1, 0),
     (-1.1863, 0.932006, 6.40239, 3.0226)),
    ('RAnkleRoll', 'RAnklePitchLink', 'r_ankle', (0.0, 0.0, 0.0), (1, 0, 0),
     (-0.768992, 0.397761, 4.16174, 3.348)),
    ('RShoulderPitch', 'torso', 'RShoulder', (0.0, -0.098, 0.1), (0, 1, 0),
     (-2.08567, 2.08567, 8.26797, 1.329)),
    ('RShoulderRoll', 'RShoulder', 'RBicep', (0.0, 0.0, 0.0), (0, 0, 1),
     (-1.32645, 0.314159, 7.19407, 1.783)),
    ('RElbowYaw', 'RBicep', 'RElbow', (0.105, -0.015, 0.0), (1, 0, 0),
     (-2.08567, 2.08567, 8.26797, 1.547)),
    ('RElbowRoll', 'RElbow', 'RForeArm', (0.0, 0.0, 0.0), (0, 0, 1),
     (0.0349066, 1.54462, 7.19407, 1.532)),
    ('RWristYaw', 'RForeArm', 'r_wrist', (0.05595, 0.0, 0.0), (1, 0, 0),
     (-1.82387, 1.82387, 24.6229, 0.4075)),
)

MIMIC = {'RHipYawPitch': ('LHipYawPitch', 1.0, 0.0)}

# link: mass [kg], CoM [m], inertia about the CoM (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2].
LINKS = {
    'torso': (1.04956, (-0.00413, 0.0, 0.04342),
              (0.00308361, 1.43116e-05, -3.30211e-05, 0.0028835, -2.70793e-05, 0.0015924)),
    'Neck': (0.07842, (-1e-05, 0.0, -0.02742),
             (1.60324e-05, 1.57e-09, 3.16276e-09, 1.70394e-05, -5.295e-08, 5.53372e-06)),
    'Head': (0.60533, (-0.00112, 0.0, 0.05258),
             (0.000957766, 8.78814e-06, 5.33702e-06, 0.000816836, -2.99579e-05, 0.000984976)),
    'LShoulder': (0.09304, (-0.00165, -0.02663, 0.00014),
                  (1.83025e-05, 2.06011e-06, 1.88776e-09, 1.39005e-05, -3.66592e-07,
                   2.01862e-05)),
    'LBicep': (0.15777, (0.02455, 0.00563, 0.0033),
               (8.7181e-05, -2.53381e-05, -1.4213e-05, 0.000274712, 4.71439e-07, 0.000241812)),
    'LElbow': (0.06483, (-0.02744, 0.0, -0.00014),
               (5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09, 2.76294e-05)),
    'LForeArm': (0.07761, (0.02556, 0.00281, 0.00076),
                 (2.46746e-05, 3.23152e-06, 1.58221e-06, 3.83837e-05, 1.39194e-07,
                  3.59708e-05)),
    'l_wrist': (0.18533, (0.03434, -0.00088, 0.00308),
                (6.86477e-05, 1.15465e-07, -2.87254e-06, 0.000135756, 2.67539e-06,
                 0.000133228)),
    'RShoulder': (0.09304, (-0.00165, 0.02663, 0.00014),
                  (1.83025e-05, -2.06011e-06, 1.88776e-09, 1.39005e-05, 3.66592e-07,
                   2.01862e-05)),
    'RBicep': (0.15777, (0.02455, -0.00563, 0.0033),
               (0.000103401, 5.48849e-05, -1.32643e-05, 0.00027077, 9.16707e-06, 0.000254529)),
    'RElbow': (0.06483, (-0.02744, 0.0, -0.00014),
               (5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09, 2.76294e-05)),
    'RForeArm': (0.07761, (0.02556, -0.00281, 0.00076),
                 (2.47331e-05, -3.2418e-06, 9.06451e-07, 3.84719e-05, -1.38804e-07,
                  3.59319e-05)),
    'r_wrist': (0.18533, (0.03434, 0.00088, 0.00308),
                (6.86477e-05, 1.13165e-05, -2.87254e-06, 0.000135756, 3.68003e-06,
                 0.000133228)),
    'LPelvis': (0.06981, (-0.00781, -0.01114, 0.02661),
                (2.3407e-05, 1.07922e-06, -1.76003e-06, 4.76355e-05, 2.76058e-06, 4.97021e-05)),
    'LHip': (0.14053, (-0.01549, 0.00029, -0.00515),
             (2.38445e-05, -6.53605e-07, 7.12893e-06, 6.08246e-05, -2.14072e-07, 5.43691e-05)),
    'LThigh': (0.38968, (0.00138, 0.00221, -0.05373),
               (0.000509844, 2.11296e-06, 5.64129e-05, 0.000465358, -7.91029e-06, 0.000301098)),
    'LTibia': (0.30142, (0.00453, 0.00225, -0.04936),
               (0.000446171, 3.70584e-06, -3.09008e-05, 0.000388084, 6.01953e-06, 0.000185516)),
    'LAnklePitchLink': (0.13416, (0.00045, 0.00029, 0.00685),
                        (3.22034e-05, -8.83212e-09, 4.27549e-06, 6.7943e-05, 2.84849e-07,
                         5.48269e-05)),
    'l_ankle': (0.17184, (0.02542, 0.0033, -0.03239),
                (8.72911e-05, 8.71925e-06, -2.10563e-06, 0.000353024, 3.73459e-07,
                 0.000412846)),
    'RPelvis': (0.06981, (-0.00781, 0.01114, 0.02661),
                (3.18766e-05, -1.07152e-06, -1.77295e-06, 5.18361e-05, -7.00664e-06,
                 5.39657e-05)),
    'RHip': (0.14053, (-0.01549, -0.00029, -0.00515),
             (2.38475e-05, 6.12085e-07, 7.10235e-06, 6.0824e-05, 2.12392e-07, 5.43727e-05)),
    'RThigh': (0.38968, (0.00138, -0.00221, -0.05373),
               (0.000510607, -2.02799e-06, 5.69893e-05, 0.0004665, 7.09563e-06, 0.000301333)),
    'RTibia': (0.30142, (0.00453, -0.00225, -0.04936),
               (0.000446921, -3.96872e-06, -3.94009e-05, 0.000387711, -5.00034e-06,
                0.000183741)),
    'RAnklePitchLink': (0.13416, (0.00045, -0.00029, 0.00685),
                        (3.22017e-05, 4.68321e-08, 4.28821e-06, 6.79885e-05, -2.71089e-07,
                         5.48747e-05)),
    'r_ankle': (0.17184, (0.02542, -0.0033, -0.03239),
                (8.71513e-05, -8.53992e-06, -2.35184e-06, 0.000352156, -4.81708e-07,
                 0.000412125)),
}

# Fixed, massless frames: name, parent, xyz [m].
FIXED = (
    ('base_link', 'torso', (0.0, 0.0, 0.0)),
    ('l_sole', 'l_ankle', (0.0, 0.0, -FOOT_HEIGHT)),
    ('r_sole', 'r_ankle', (0.0, 0.0, -FOOT_HEIGHT)),
    ('l_gripper', 'l_wrist', HAND_OFFSET),
    ('r_gripper', 'r_wrist', HAND_OFFSET),
)

# Simple visuals: link -> (kind, size, xyz, rpy). kind 'box' size (x, y, z); 'cylinder'
# size (radius, length).
HALF_PI = math.pi / 2
FOOT_BOX = ((0.150, 0.0905, 0.012), (0.025, 0.0, -FOOT_HEIGHT + 0.006))
VISUALS = {
    'torso': ('box', (0.08, 0.12, 0.15), (-0.005, 0.0, 0.045), (0, 0, 0)),
    'Head': ('cylinder', (0.055, 0.12), (0.0, 0.0, 0.06), (0, 0, 0)),
    'Neck': ('cylinder', (0.015, 0.03), (0.0, 0.0, -0.015), (0, 0, 0)),
    'LBicep': ('cylinder', (0.02, 0.105), (0.0525, 0.0075, 0.0), (0, HALF_PI, 0)),
    'RBicep': ('cylinder', (0.02, 0.105), (0.0525, -0.0075, 0.0), (0, HALF_PI, 0)),
    'LForeArm': ('cylinder', (0.018, 0.056), (0.028, 0.0, 0.0), (0, HALF_PI, 0)),
    'RForeArm': ('cylinder', (0.018, 0.056), (0.028, 0.0, 0.0), (0, HALF_PI, 0)),
    'l_wrist': ('box', (0.06, 0.03, 0.03), (0.035, 0.0, -0.005), (0, 0, 0)),
    'r_wrist': ('box', (0.06, 0.03, 0.03), (0.035, 0.0, -0.005), (0, 0, 0)),
    'LThigh': ('cylinder', (0.025, 0.1), (0.0, 0.0, -0.05), (0, 0, 0)),
    'RThigh': ('cylinder', (0.025, 0.1), (0.0, 0.0, -0.05), (0, 0, 0)),
    'LTibia': ('cylinder', (0.022, 0.1029), (0.0, 0.0, -0.05145), (0, 0, 0)),
    'RTibia': ('cylinder', (0.022, 0.1029), (0.0, 0.0, -0.05145), (0, 0, 0)),
    'l_ankle': ('box', FOOT_BOX[0], (0.025, 0.0065, FOOT_BOX[1][2]), (0, 0, 0)),
    'r_ankle': ('box', FOOT_BOX[0], (0.025, -0.0065, FOOT_BOX[1][2]), (0, 0, 0)),
}


# Sole rectangle of the left foot in the l_sole frame [m]: front, back, outer (+y), inner.
SOLE_RECTANGLE = (0.100, -0.050, 0.0517, -0.0388)
SOLE_THICKNESS = 0.012      # [m] collision box height above the sole plane


def _sole_box(side: int) -> tuple:
    """Collision box (size, xyz) of a foot in its ankle frame; ``side`` +1 left, -1 right."""
    front, back, outer, inner = SOLE_RECTANGLE
    size = (front - back, outer - inner, SOLE_THICKNESS)
    xyz = (0.5 * (front + back), side * 0.5 * (outer + inner),
           -FOOT_HEIGHT + 0.5 * SOLE_THICKNESS)
    return tuple(round(v, 6) for v in size), tuple(round(v, 6) for v in xyz)


COLLISIONS = {'l_ankle': _sole_box(1), 'r_ankle': _sole_box(-1)}


def _fmt(values) -> str:
    return ' '.join(repr(float(v)) for v in values)


def _link(name: str) -> list[str]:
    out = [f'  <link name="{name}">']
    if name in LINKS:
        mass, com, (ixx, ixy, ixz, iyy, iyz, izz) = LINKS[name]
        out += ['    <inertial>',
                f'      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>',
                f'      <mass value="{mass!r}"/>',
                f'      <inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" '
                f'iyz="{iyz!r}" izz="{izz!r}"/>',
                '    </inertial>']
    if name in VISUALS:
        kind, size, xyz, rpy = VISUALS[name]
        if kind == 'box':
            geometry = f'<box size="{_fmt(size)}"/>'
        else:
            geometry = f'<cylinder radius="{size[0]!r}" length="{size[1]!r}"/>'
        out += ['    <visual>',
                f'      <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>',
                f'      <geometry>{geometry}</geometry>',
                '    </visual>']
    if name in COLLISIONS:
        size, xyz = COLLISIONS[name]
        out += ['    <collision>',
                f'      <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>',
                f'      <geometry><box size="{_fmt(size)}"/></geometry>',
                '    </collision>']
    out.append('  </link>')
    return out


def build_urdf() -> str:
    """
    Build the URDF text.

    :return: The whole document, ending in a newline.
    """
    lines = ['<?xml version="1.0"?>',
             '<!-- Generated by walking_mpc/robots/generate_nao_urdf.py; do not edit. -->',
             '<!-- NAO H25 V5 kinematics and inertias (Aldebaran model figures). -->',
             f'<robot name="{ROBOT_NAME}">']
    lines += _link('torso')
    for name, parent, child, xyz, axis, (lower, upper, velocity, effort) in JOINTS:
        lines += _link(child)
        lines += [f'  <joint name="{name}" type="revolute">',
                  f'    <parent link="{parent}"/>',
                  f'    <child link="{child}"/>',
                  f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>',
                  f'    <axis xyz="{_fmt(axis)}"/>',
                  f'    <limit lower="{lower!r}" upper="{upper!r}" velocity="{velocity!r}" '
                  f'effort="{effort!r}"/>']
        if name in MIMIC:
            joint, multiplier, offset = MIMIC[name]
            lines.append(f'    <mimic joint="{joint}" multiplier="{multiplier!r}" '
                         f'offset="{offset!r}"/>')
        lines.append('  </joint>')
    for name, parent, xyz in FIXED:
        lines += _link(name)
        lines += [f'  <joint name="{name}_fixed" type="fixed">',
                  f'    <parent link="{parent}"/>',
                  f'    <child link="{name}"/>',
                  f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>',
                  '  </joint>']
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def main(argv=None) -> int:
    """
    Write the URDF to ``argv[0]`` or to ``nao.urdf`` next to this script.

    :param argv: Command-line arguments without the program name.
    :return: Process exit code.
    """
    argv = sys.argv[1:] if argv is None else argv
    path = argv[0] if argv else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                             'nao.urdf')
    with open(path, 'w', encoding='utf-8') as fh:
        fh.write(build_urdf())
    return 0


if __name__ == '__main__':
    sys.exit(main())
