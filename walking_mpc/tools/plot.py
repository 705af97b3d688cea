# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc plot BAG``: figures of a walk from a rosbag2 bag (simulation or robot).

Topics used when present (relative names as recorded, leading ``/`` ignored):

* ``zmp`` (PointStamped, the ZMP of c_k; else ``zmp_measured``) and ``com`` (Odometry; else
  ``com_state``): positions in the world frame, timed by ``header.stamp``;
* ``footsteps/ref`` and ``footsteps/actual`` (MultiDOFJointTrajectory): ``joint_names[i]`` the
  side of step i, ``points[i].transforms[0]`` its sole pose, ``header.stamp +
  time_from_start`` its touch-down. Points 0 and 1 are the current stance feet (landed, so
  final), every later point a future step: the feet drawn are every stance foot seen plus the
  future steps of the last message;
* ``joint_targets`` (JointState): leg joint angles;
* ``/diagnostics`` (DiagnosticArray): ``solve_time``/``update_time`` [s] of the generator and
  ``solve_time`` [s] of the IK, per status name (one key style for every node:
  :mod:`walking_mpc.nodes.msgs.diagnostics`).

Foot rectangles are the ZMP rectangles d_z = (front, left, back, right) around the sole point,
rotated by the sole yaw (``--zmp-bounds``; default the configuration's ``mpc.zmp_bounds``).
The support bounds against time take foot i alone from t_i + ``ds`` to t_{i+1} (single
support) and feet i - 1 and i in the double support [t_i, t_i + ds) (axis-aligned extent).
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from walking_mpc.geometry import Rectangle, yaw_of_quaternion
from walking_mpc.params import GaitParams, MpcParams
from walking_mpc.tools.figures import draw_top_view, new_figure, save_figure

LEG_WORDS = ('Hip', 'Knee', 'Ankle')
REGION_MARGIN = 0.1     # [m] the figures show the walk's region widened by this


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``plot`` options to ``parser``."""
    parser.add_argument('bag', help='rosbag2 bag directory')
    parser.add_argument('-o', '--output', default=None,
                        help='folder for the PNG files (default: the bag folder)')
    parser.add_argument('--zmp-bounds', type=float, nargs=4, metavar=('FRONT', 'LEFT', 'BACK',
                                                                      'RIGHT'),
                        default=list(MpcParams().zmp_bounds), help='ZMP rectangle d_z [m]')
    parser.add_argument('--ds-duration', type=float,
                        default=GaitParams().double_support_duration,
                        help='double support after each touch-down [s]')


def topic_messages(data: dict, *names: str) -> list:
    """Messages ``[(t, msg)]`` of the first of ``names`` (with or without a leading /)."""
    for name in names:
        for key in (name, '/' + name):
            if data.get(key):
                return data[key]
    return []


def header_seconds(header) -> float:
    """Stamp [s] of a std_msgs/Header."""
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def _points(msg) -> list[dict]:
    t0 = header_seconds(msg.header)
    out = []
    for name, point in zip(msg.joint_names, msg.points):
        if not point.transforms:
            continue
        tr = point.transforms[0]
        out.append({'side': 'left' if 'left' in name else 'right', 'x': tr.translation.x,
                    'y': tr.translation.y,
                    'yaw': yaw_of_quaternion(tr.rotation.x, tr.rotation.y, tr.rotation.z,
                                             tr.rotation.w),
                    't': t0 + point.time_from_start.sec + 1e-9 * point.time_from_start.nanosec})
    return out


def extract_steps(messages: list) -> list[dict]:
    """
    Footsteps of a ``footsteps/*`` topic: landed steps, then the last message's future ones.

    A landed step is a stance entry (points 0 and 1) of some message; it is identified by side
    and position (1 mm), and its time ``t`` is the first message that had it in stance (about
    its touch-down; the two initial feet get the first message's entries).

    :param messages: ``[(t, MultiDOFJointTrajectory)]``.
    :return: ``[{'side', 'x', 'y', 'yaw', 't', 'landed'}]`` in walking order.
    """
    landed: dict = {}
    for k, (_, msg) in enumerate(messages):
        stamp = header_seconds(msg.header)
        for p in _points(msg)[:2]:
            key = (p['side'], round(p['x'], 3), round(p['y'], 3))
            if key not in landed:
                landed[key] = dict(p, t=p['t'] if k == 0 else stamp, landed=True)
    out = sorted(landed.values(), key=lambda s: s['t'])
    if messages:
        last = messages[-1][1]
        out += [dict(p, landed=False) for p in _points(last)[2:]]
    return out


def paired_steps(ref_messages: list, actual_messages: list) -> list[dict]:
    """
    Landed steps with their reference: ``[{'side', 't', 'actual': (x, y), 'ref': (x, y)}]``.

    ``footsteps/ref`` and ``footsteps/actual`` of one tick share the stamp and the step order.
    """
    refs = {header_seconds(m.header): m for _, m in ref_messages}
    seen: dict = {}
    for _, msg in actual_messages:
        stamp = header_seconds(msg.header)
        ref = refs.get(stamp)
        if ref is None:
            continue
        for a, r in zip(_points(msg)[:2], _points(ref)[:2]):
            key = (a['side'], round(a['x'], 3), round(a['y'], 3))
            if key not in seen:
                seen[key] = {'side': a['side'], 't': stamp, 'actual': (a['x'], a['y']),
                             'ref': (r['x'], r['y'])}
    return sorted(seen.values(), key=lambda s: s['t'])


def extract_points(messages: list, odometry: bool) -> tuple[np.ndarray, np.ndarray]:
    """Return times (K,) [s] and positions (K, 2) [m] of PointStamped or Odometry messages."""
    t, xy = [], []
    for _, msg in messages:
        p = msg.pose.pose.position if odometry else msg.point
        if math.isfinite(p.x) and math.isfinite(p.y):
            t.append(header_seconds(msg.header))
            xy.append((p.x, p.y))
    return np.asarray(t, dtype=float), np.asarray(xy, dtype=float).reshape(-1, 2)


def support_bounds(steps: list[dict], times: np.ndarray, bounds, ds: float) -> np.ndarray:
    """(K, 4) xmin, xmax, ymin, ymax of the support at each time (nan before any step)."""
    out = np.full((len(times), 4), np.nan)
    if not steps:
        return out
    tds = np.array([s['t'] for s in steps])
    rect = Rectangle.from_bounds(bounds)
    corners = [rect.corners((s['x'], s['y']), s['yaw']) for s in steps]
    for k, t in enumerate(times):
        i = int(np.searchsorted(tds, t + 1e-9, side='right')) - 1
        if i < 0:
            i = min(1, len(steps) - 1)
            feet = [0, i]
        elif i >= 1 and t < tds[i] + ds:
            feet = [i - 1, i]
        else:
            feet = [i]
        c = np.vstack([corners[j] for j in feet])
        out[k] = (c[:, 0].min(), c[:, 0].max(), c[:, 1].min(), c[:, 1].max())
    return out


def fall_time(data) -> float | None:
    """ROS time [s] of the first ERROR of a plant (``<simulator>: plant``), None if none."""
    for _, msg in topic_messages(data, 'diagnostics'):
        for status in msg.status:
            level = status.level
            level = ord(level) if isinstance(level, (bytes, str)) else int(level)
            if status.name.endswith(': plant') and level >= 2:
                return header_seconds(msg.header)
    return None


def walk_region(points: np.ndarray, margin: float = REGION_MARGIN) -> tuple | None:
    """
    (xmin, xmax, ymin, ymax) [m] of ``points`` (K, 2) widened by ``margin``, None if empty.

    The region of the figures: the feet and the CoM/ZMP until the fall, so that a plant
    running away after it (an old bag) does not squeeze the walk into a corner.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        return None
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    return (lo[0], hi[0], lo[1], hi[1])


def _until(t: np.ndarray, xy: np.ndarray, end: float | None) -> np.ndarray:
    return xy if end is None else xy[t <= end + 1e-9]


def plot_top_view(data, out: Path, bounds) -> Path | None:
    """
    Draw the paper's top view (:func:`walking_mpc.tools.figures.draw_top_view`).

    After a plant's fall (its first ERROR on ``/diagnostics``) the CoM there is marked with a
    red cross and the view is limited to the walk's region (feet, CoM and ZMP until the fall).
    """
    zmp_t, zmp = extract_points(topic_messages(data, 'zmp', 'zmp_measured'), False)
    com_t, com = extract_points(topic_messages(data, 'com', 'com_state'), True)
    ref = extract_steps(topic_messages(data, 'footsteps/ref'))
    act = extract_steps(topic_messages(data, 'footsteps/actual'))
    if not (len(zmp) or len(com) or ref or act):
        return None
    fall = fall_time(data)
    fall_at, label, plant_com = None, 'fall', None
    if fall is not None:
        pc_t, pc = extract_points(topic_messages(data, 'com_state'), True)     # the plant's CoM
        if not len(pc):
            pc_t, pc = com_t, com
        if len(pc):
            fall_at = pc[int(np.argmin(np.abs(pc_t - fall)))]
            label = f'fall (t={fall - start_time(data):.2f} s)'
            plant_com = _until(pc_t, pc, fall)
    feet = np.array([(s['x'], s['y']) for s in ref + act]).reshape(-1, 2)
    region = walk_region(np.vstack([feet, _until(com_t, com, fall), _until(zmp_t, zmp, fall)]
                                   + ([plant_com] if plant_com is not None else [])))
    fig, ax = new_figure()
    draw_top_view(ax, [(s['x'], s['y'], s['yaw']) for s in ref],
                  [(s['x'], s['y'], s['yaw']) for s in act], bounds, zmp, com,
                  'Top view (world frame)', fall_at=fall_at, fall_label=label, limits=region,
                  plant_com=plant_com)
    return save_figure(fig, out / 'top_view.png')


def plot_time(data, out: Path, bounds, ds: float, t0: float) -> Path | None:
    """ZMP and CoM x, y against time with the support bounds."""
    zmp_t, zmp = extract_points(topic_messages(data, 'zmp', 'zmp_measured'), False)
    com_t, com = extract_points(topic_messages(data, 'com', 'com_state'), True)
    if not (len(zmp) or len(com)):
        return None
    steps = extract_steps(topic_messages(data, 'footsteps/actual'))
    fig, axes = new_figure(2, None, (10, 6), sharex=True)
    grid = zmp_t if len(zmp_t) else com_t
    sb = support_bounds(steps, grid, bounds, ds)
    fall = fall_time(data)
    region = walk_region(np.vstack([sb[:, [0, 2]], sb[:, [1, 3]], _until(com_t, com, fall),
                                    _until(zmp_t, zmp, fall)]))
    for a, ax in enumerate(axes):
        name = 'xy'[a]
        if steps:
            ax.fill_between(grid - t0, sb[:, 2 * a], sb[:, 2 * a + 1], step='post',
                            color='0.85', label='support bounds')
            ax.step(grid - t0, sb[:, 2 * a], 'k-', lw=0.6, where='post')
            ax.step(grid - t0, sb[:, 2 * a + 1], 'k-', lw=0.6, where='post')
        if len(zmp):
            ax.plot(zmp_t - t0, zmp[:, a], 'b.-', ms=3, lw=0.8, label=f'ZMP {name}')
        if len(com):
            ax.plot(com_t - t0, com[:, a], 'g-', lw=1.2, label=f'CoM {name}')
        if fall is not None:
            ax.axvline(fall - t0, color='r', ls='--', lw=1.2,
                       label=f'fall (t={fall - t0:.2f} s)')
        if region is not None:      # the walk's range: a runaway after a fall is cut
            ax.set_ylim(region[2 * a], region[2 * a + 1])
        ax.set_ylabel(f'{name} [m]')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    axes[-1].set_xlabel('time [s]')
    axes[0].set_title('ZMP and CoM against time')
    return save_figure(fig, out / 'zmp_com_time.png')


def plot_joints(data, out: Path, t0: float) -> Path | None:
    """Leg joint angles of ``joint_targets``, left and right legs."""
    msgs = topic_messages(data, 'joint_targets', 'effectors/joint_positions')
    if not msgs:
        return None
    names = list(msgs[-1][1].name)
    legs = [n for n in names if any(w in n for w in LEG_WORDS)] or names
    series: dict[str, list] = {n: [] for n in legs}
    times = []
    for t, msg in msgs:
        pos = dict(zip(msg.name, msg.position))
        if not all(n in pos for n in legs):
            continue
        stamp = header_seconds(msg.header) or t
        times.append(stamp)
        for n in legs:
            series[n].append(pos[n])
    if not times:
        return None
    tt = np.asarray(times) - t0
    fig, axes = new_figure(2, None, (10, 6), sharex=True)
    for ax, prefix, title in ((axes[0], 'L', 'left leg'), (axes[1], 'R', 'right leg')):
        chosen = [n for n in legs if n.startswith(prefix)] or legs
        for n in chosen:
            ax.plot(tt, series[n], lw=1.0, label=n)
        ax.set_ylabel('angle [rad]')
        ax.set_title(f'Joint targets, {title}')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right', fontsize=7, ncol=3)
    axes[-1].set_xlabel('time [s]')
    return save_figure(fig, out / 'joint_angles.png')


def diagnostics_series(data) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{label: (t [s], value [s])}`` of the timing keys in ``/diagnostics``."""
    series: dict[str, tuple[list, list]] = {}
    for t, msg in topic_messages(data, 'diagnostics'):
        stamp = header_seconds(msg.header) or t
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            for key in ('solve_time', 'update_time'):
                if key in values:
                    try:
                        v = float(values[key])
                    except ValueError:
                        continue
                    label = f'{status.name} {key}'
                    series.setdefault(label, ([], []))
                    series[label][0].append(stamp)
                    series[label][1].append(v)
    return {k: (np.asarray(a), np.asarray(b)) for k, (a, b) in series.items()}


def plot_solve_time(data, out: Path, t0: float) -> Path | None:
    """Solve and update time per tick from ``/diagnostics`` [ms]."""
    series = diagnostics_series(data)
    if not series:
        return None
    fig, ax = new_figure(1, None, (10, 4))
    for label, (t, v) in sorted(series.items()):
        ax.plot(t - t0, 1e3 * v, '.-', ms=3, lw=0.7, label=label)
    ax.set_xlabel('time [s]')
    ax.set_ylabel('time per tick [ms]')
    ax.set_yscale('log')
    ax.set_title('Computation time per tick (from /diagnostics)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    return save_figure(fig, out / 'solve_time.png')


def start_time(data) -> float:
    """Earliest header stamp of the ZMP/CoM topics (else the first log time) [s]."""
    candidates = []
    for topic, odo in (('zmp', False), ('zmp_measured', False), ('com', True),
                       ('com_state', True)):
        t, _ = extract_points(topic_messages(data, topic), odo)
        if len(t):
            candidates.append(float(t.min()))
    if not candidates:
        candidates = [msgs[0][0] for msgs in data.values() if msgs]
    return min(candidates) if candidates else 0.0


def plot_data(data: dict[str, list[tuple[float, Any]]], output: str | os.PathLike,
              bounds=None, ds: float | None = None) -> list[Path]:
    """
    Draw every figure the topics allow.

    :param data: ``{topic: [(t, message)]}`` as returned by
        :func:`walking_mpc.tools.recorder.read_bag`.
    :param output: Folder for the PNG files (created).
    :param bounds: ZMP rectangle (front, left, back, right) [m].
    :param ds: Double support duration [s].
    :return: Paths of the written files.
    """
    bounds = tuple(bounds if bounds is not None else MpcParams().zmp_bounds)
    ds = GaitParams().double_support_duration if ds is None else ds
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    t0 = start_time(data)
    paths = [plot_top_view(data, out, bounds), plot_time(data, out, bounds, ds, t0),
             plot_joints(data, out, t0), plot_solve_time(data, out, t0)]
    return [p for p in paths if p is not None]


def plot_bag(bag: str | os.PathLike, output: str | os.PathLike | None = None, bounds=None,
             ds: float | None = None) -> list[Path]:
    """Read a bag and draw its figures into ``output`` (default: the bag folder)."""
    from walking_mpc.tools.recorder import read_bag
    return plot_data(read_bag(bag), output or bag, bounds, ds)


def run(args: argparse.Namespace) -> int:
    """Plot a bag from parsed arguments; print the written files."""
    if not os.path.isdir(args.bag):
        print(f'walking-mpc plot: {args.bag} is not a bag directory')
        return 2
    paths = plot_bag(args.bag, args.output, args.zmp_bounds, args.ds_duration)
    for p in paths:
        print(p)
    if not paths:
        print('walking-mpc plot: no plottable topic in the bag')
        return 1
    return 0
