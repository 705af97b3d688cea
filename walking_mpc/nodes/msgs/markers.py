# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
RViz markers of a tick: every support region and the previews as LINE_STRIPs.

Namespaces: ``footsteps/ref`` (reference ZMP rectangles d_z of the steps from the stance feet
on), ``footsteps/actual`` (adapted rectangles, blue left, red right), ``double_support`` (the
rectangle (11) of each double-support sample of the window at p(theta) (10), shrunk by
``ds_margin``), ``ff_polygon`` (the F-F double-support region the QP uses, per ``ff_mode``:
:func:`walking_mpc.supports.ff_polygons`, two polygons with ids j and N + j for ``two_theta``),
``safety_zones`` (box (13) of each step that is not landed, in its predecessor's frame),
``zmp_preview`` (z_k .. z_{k+N} on the ground) and ``com_preview`` (CoM at height c_z). The
regions come from :func:`support_outlines`, the one place that computes them for RViz.
:func:`markers_cdr` writes the same array straight to CDR bytes (rclpy's conversion of the
message objects, about 50 LINE_STRIPs, costs milliseconds); a test reads them back as
:func:`markers_msg`.
"""
from __future__ import annotations

import struct

from geometry_msgs.msg import Point
import numpy as np
from visualization_msgs.msg import Marker, MarkerArray

from walking_mpc import supports
from walking_mpc.geometry import Rectangle, rotation, SafetyZone
from walking_mpc.params import WalkingConfig
from walking_mpc.window import DOUBLE

from .time import fill_stamp

#: RGBA colours of the marker namespaces.
MARKER_COLOURS = {
    'footsteps/ref': (0.6, 0.6, 0.6, 0.8),
    'footsteps/actual/left': (0.1, 0.4, 1.0, 1.0),
    'footsteps/actual/right': (1.0, 0.3, 0.1, 1.0),
    'double_support': (0.8, 0.2, 0.8, 0.6),
    'ff_polygon': (1.0, 0.8, 0.0, 0.9),
    'safety_zones': (0.2, 0.8, 0.2, 0.5),
    'zmp_preview': (1.0, 0.0, 0.0, 1.0),
    'com_preview': (0.0, 0.0, 1.0, 1.0),
}
THIN, THICK = 0.003, 0.005     # [m] line widths (thick: a foot the QP may move)


def points_msg(points: np.ndarray, z: float = 0.0) -> list[Point]:
    """
    Convert (k, 2) planar points to ``geometry_msgs/Point`` at height ``z``.

    :return: The points.
    """
    z = float(z)
    return [Point(x=x, y=y, z=z) for x, y in np.asarray(points, dtype=float).tolist()]


def support_outlines(result, config: WalkingConfig) -> list[tuple]:
    """
    Compute the support regions drawn for a tick (ccw polygons, world frame).

    :param result: The tick's plan (``footsteps`` reports, ``window``).
    :param config: The configuration in force.
    :return: ``[(namespace, id, (k, 2) polygon, z [m], width [m])]``; ``footsteps/actual``
        carries its side as ``footsteps/actual/<side>``.
    """
    foot = Rectangle.from_bounds(config.mpc.zmp_bounds)
    zone = SafetyZone.from_bounds(config.gait.safety_zone)
    out = []
    reports = result.plan.footsteps
    by = {r.index: r for r in reports}
    landed = [r.index for r in reports if r.landed]
    first = max((landed[-1] if landed else 1) - 1, 0)
    shown = [r for r in reports if r.index >= first]
    if shown:                               # every foot rectangle in one vectorised call
        poses = np.array([np.concatenate([r.ref, r.actual]) for r in shown])
        refs = foot.corners_many(poses[:, :2], poses[:, 2]).reshape(-1, 4, 2)
        actuals = foot.corners_many(poses[:, 3:5], poses[:, 5]).reshape(-1, 4, 2)
    for j, r in enumerate(shown):
        out.append(('footsteps/ref', r.index, refs[j], 0.0, THIN))
        out.append((f'footsteps/actual/{r.side}', r.index, actuals[j], 0.001,
                    THICK if r.variable else THIN))
        if r.index - 1 in by and not r.landed:
            prev = by[r.index - 1]
            lo, hi = zone.box(config.gait.safety_offset_x, config.gait.step_width, prev.side)
            box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
            corners = prev.actual[:2] + box @ rotation(float(prev.actual[2])).T
            out.append(('safety_zones', r.index, corners, 0.0, THIN))
    win = result.plan.window
    if win is not None:                     # the regions the QP uses (walking_mpc.supports)
        _, shrunk = supports.rectangles(config)
        for j in range(win.N):
            if win.kind[j] != DOUBLE:
                continue
            if win.ff[j]:
                for i, polygon in enumerate(supports.ff_polygons(win, j, config)):
                    out.append(('ff_polygon', j + i * win.N, polygon, 0.002, THIN))
            else:
                out.append(('double_support', j, shrunk.corners(win.centres[j],
                                                                float(win.yaw[j])), 0.002, THIN))
    return out


def _strip(ns: str, marker_id: int, stamp_ns: int, frame_id: str, points: np.ndarray,
           z: float, closed: bool, width: float = THIN) -> Marker:
    m = Marker()
    fill_stamp(m.header.stamp, stamp_ns)
    m.header.frame_id = frame_id
    colour = MARKER_COLOURS[ns if ns in MARKER_COLOURS else ns.rsplit('/', 1)[0]]
    m.ns = ns.rsplit('/', 1)[0] if ns.startswith('footsteps/actual') else ns
    m.id = marker_id
    m.type = Marker.LINE_STRIP
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = width
    m.color.r, m.color.g, m.color.b, m.color.a = colour
    pts = np.asarray(points, dtype=float)
    if closed and len(pts):
        pts = np.vstack([pts, pts[:1]])
    m.points = points_msg(pts, z)
    return m


def markers_msg(result, config: WalkingConfig, stamp_ns: int) -> MarkerArray:
    """
    Build the RViz markers of a tick, all LINE_STRIPs in ``gait.frame_id`` after one DELETEALL.

    :param result: The tick's plan (``footsteps``, ``window``, ``zmp_now``, ``zmp``, ``com``).
    :param config: The configuration in force.
    :param stamp_ns: Stamp [ns].
    :return: The marker array (namespaces in the module docstring).
    """
    frame = config.gait.frame_id
    out = MarkerArray()
    clear = Marker()
    clear.header.frame_id = frame
    fill_stamp(clear.header.stamp, stamp_ns)
    clear.action = Marker.DELETEALL
    out.markers.append(clear)
    for ns, marker_id, polygon, z, width in support_outlines(result, config):
        out.markers.append(_strip(ns, marker_id, stamp_ns, frame, polygon, z, True, width))
    zmp = np.vstack([result.plan.zmp_now[None, :], result.plan.zmp])
    out.markers.append(_strip('zmp_preview', 0, stamp_ns, frame, zmp, 0.003, False))
    out.markers.append(_strip('com_preview', 0, stamp_ns, frame, result.plan.com[:, 0],
                              config.lipm.com_height, False))
    return out


class _Cdr:
    """Little-endian CDR writer (alignment counted from the end of the encapsulation)."""

    def __init__(self):
        self.buf = bytearray(b'\x00\x01\x00\x00')

    def align(self, n: int) -> None:
        self.buf += b'\0' * (-(len(self.buf) - 4) % n)

    def pack(self, fmt: str, *values, align: int = 4) -> None:
        self.align(align)
        self.buf += struct.pack('<' + fmt, *values)

    def string(self, text: str) -> None:
        data = text.encode()
        self.pack('I', len(data) + 1)
        self.buf += data
        self.buf += b'\0'

    def empty_strings(self, n: int) -> None:
        for _ in range(n):
            self.pack('I', 1)
            self.buf += b'\0'


def _put_tail(w: _Cdr) -> None:
    """Write the fields after ``points``, all empty."""
    w.pack('I', 0)                                      # colors
    w.empty_strings(1)                                  # texture_resource
    w.pack('iI', 0, 0)                                  # texture: header, format, data
    w.empty_strings(2)
    w.pack('I', 0)
    w.pack('I', 0)                                      # uv_coordinates
    w.empty_strings(3)                                  # text, mesh_resource, mesh filename
    w.pack('I', 0)                                      # mesh data
    w.buf += b'\0'                                      # mesh_use_embedded_materials


def _tail_after_points() -> bytes:
    """Precompute the empty fields after a non-empty ``points`` (which ends 8-aligned)."""
    w = _Cdr()
    start = len(w.buf)
    _put_tail(w)
    return bytes(w.buf[start:])


_TAIL = _tail_after_points()


def _put_marker(w: _Cdr, head: bytes, ns: str, marker_id: int, kind: int, action: int,
                width: float, colour: tuple, points) -> None:
    w.align(4)
    w.buf += head                                       # header: stamp, frame_id
    w.string(ns)
    w.pack('iii', marker_id, kind, action)
    w.align(8)                                          # pose (identity), scale, colour,
    w.buf += struct.pack('<7d3d4fiI?', 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, width, 0.0, 0.0,
                         *colour, 0, 0, False)          # lifetime, frame_locked
    w.pack('I', len(points))
    if len(points):
        w.align(8)
        w.buf += np.ascontiguousarray(points, dtype='<f8').tobytes()
        w.buf += _TAIL
    else:
        _put_tail(w)


def _ring(points: np.ndarray, z: float, closed: bool) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if closed and len(pts):
        pts = np.vstack([pts, pts[:1]])
    return np.column_stack([pts, np.full(len(pts), float(z))]) if len(pts) else pts


def markers_cdr(result, config: WalkingConfig, stamp_ns: int) -> bytes:
    """
    Serialize the markers of :func:`markers_msg` straight to CDR (publish without conversion).

    :param result: The tick's plan (as for :func:`markers_msg`).
    :param config: The configuration in force.
    :param stamp_ns: Stamp [ns].
    :return: Bytes that deserialize to ``markers_msg(result, config, stamp_ns)``.
    """
    frame = config.gait.frame_id
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    strips = []
    for ns, marker_id, polygon, z, width in support_outlines(result, config):
        strips.append((ns, marker_id, _ring(polygon, z, True), width))
    zmp = np.vstack([result.plan.zmp_now[None, :], result.plan.zmp])
    strips.append(('zmp_preview', 0, _ring(zmp, 0.003, False), THIN))
    strips.append(('com_preview', 0, _ring(result.plan.com[:, 0], config.lipm.com_height, False),
                   THIN))
    head = _Cdr()
    head.pack('iI', sec, nanosec)
    head.string(frame)
    head = bytes(head.buf[4:])          # 4-aligned on its own: the same at any 4-aligned start
    w = _Cdr()
    w.pack('I', len(strips) + 1)
    _put_marker(w, head, '', 0, Marker.ARROW, Marker.DELETEALL, 0.0, (0.0, 0.0, 0.0, 0.0), ())
    for ns, marker_id, points, width in strips:
        colour = MARKER_COLOURS[ns if ns in MARKER_COLOURS else ns.rsplit('/', 1)[0]]
        name = ns.rsplit('/', 1)[0] if ns.startswith('footsteps/actual') else ns
        _put_marker(w, head, name, marker_id, Marker.LINE_STRIP, Marker.ADD, width, colour,
                    points)
    return bytes(w.buf)
