"""
Closed-loop simulation on the LIPM, without ROS.

The plant integrates the first jerk of each MPC
solution exactly over T; an optional external force F on the CoM, unknown to the MPC, adds
F / m to the CoM velocity and position only (so the plant's ZMP stays C_z of its state, eq.
(3)). This is the paper's Section VI experiment: ``walking-mpc simulate``.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .exceptions import StateError, WalkingMpcError
from .footsteps import FootstepPlan, load_plan, straight_plan
from .lipm import integrate, zmp_from_state
from .mpc import WalkingMpc
from .params import WalkingConfig, load_config


@dataclass(frozen=True)
class Push:
    """A constant force [N] on the CoM from ``start`` for ``duration`` [s]."""

    fx: float
    fy: float
    start: float
    duration: float

    def overlap(self, t0: float, t1: float) -> tuple[float, float] | None:
        """Sub-interval of [t0, t1] during which the push acts, or None."""
        a, b = max(t0, self.start), min(t1, self.start + self.duration)
        return (a, b) if b > a + 1e-12 else None


@dataclass
class SimulationLog:
    """Everything a simulation produced (the JSON file's content)."""

    config: WalkingConfig
    formulation: str
    samples: list = field(default_factory=list)
    ticks: list = field(default_factory=list)
    footsteps: list = field(default_factory=list)
    push: Push | None = None
    results: list = field(default_factory=list)   # MpcResult per tick (not serialised)
    fall_time: float | None = None                # [s] when the robot was taken as fallen
    fall_reason: str = ''

    def summary(self) -> dict:
        """Summarise: steps taken, foot displacement, divergence and solve-time figures."""
        disp = [float(np.hypot(*(np.array(f['actual'][:2]) - f['ref'][:2])))
                for f in self.footsteps]
        solve = np.array([t['solve_time'] for t in self.ticks]) * 1e3
        tick_ms = np.array([t['tick_time'] for t in self.ticks]) * 1e3
        # the feet are back on the references from the first step after which every step
        # lands exactly on its reference (|dF| < 1e-6 m), given that an earlier one moved
        back = None
        moved = [f['index'] for f, dd in zip(self.footsteps, disp) if dd > 1e-6]
        if moved and moved[-1] + 1 < len(self.footsteps):
            nxt = self.footsteps[moved[-1] + 1]
            if nxt['landed'] and nxt['touchdown_time'] is not None:
                back = nxt['touchdown_time']
        xi1 = [t['xi_bound_l1'] for t in self.ticks if t['xi_bound_l1'] is not None]
        xinf = [t['xi_bound_linf'] for t in self.ticks if t['xi_bound_linf'] is not None]
        diverged = [t['tick'] for t in self.ticks if t['diverging']]
        landed = sum(1 for f in self.footsteps if f['index'] >= 2 and f['landed'])
        return {
            'formulation': self.formulation,
            'fallen': self.fall_time is not None,
            'fall_time': self.fall_time,
            'fall_reason': self.fall_reason,
            'steps_taken': landed,
            'max_foot_displacement': max(disp) if disp else 0.0,
            'feet_back_on_reference_at': back,
            'diverged': bool(diverged),
            'first_divergence_at': None if not diverged else diverged[0] *
            self.config.mpc.sampling_period,
            'fallbacks': sum(1 for t in self.ticks if t['fallback']),
            'solve_ms_median': float(np.median(solve)) if len(solve) else 0.0,
            'solve_ms_max': float(np.max(solve)) if len(solve) else 0.0,
            'tick_ms_median': float(np.median(tick_ms)) if len(tick_ms) else 0.0,
            # None: not computed (the bounds exist for l1 and linf only)
            'max_xi_bound_l1': max(xi1, default=None),
            'max_xi_bound_linf': max(xinf, default=None),
            'median_xi_bound_l1': float(np.median(xi1)) if xi1 else None,
            'median_xi_bound_linf': float(np.median(xinf)) if xinf else None,
        }

    def to_json(self) -> dict:
        """Return the documented JSON structure (see README)."""
        params = self.config.flat()
        params = {k: (list(v) if isinstance(v, tuple) else v) for k, v in params.items()}
        params['mpc.zmp_bounds_convention'] = (
            'd_z = (front, left, back, right) [m] from the sole point (ankle projection) in '
            'the foot frame: -back <= q_x <= front, -right <= q_y <= left (paper Fig. 1, '
            'D_z = [[-1, 0], [0, -1], [1, 0], [0, 1]])')
        return {'params': params, 'formulation': self.formulation,
                'push': None if self.push is None else self.push.__dict__,
                'samples': self.samples, 'footsteps': self.footsteps, 'ticks': self.ticks,
                'summary': self.summary()}


def plant_step(state: np.ndarray, jerk: np.ndarray, t0: float, T: float, push: Push | None,
               mass: float) -> np.ndarray:
    """Integrate the plant over [t0, t0 + T], splitting exactly at the push boundaries."""
    cuts = [t0, t0 + T]
    if push is not None:
        cuts += [c for c in (push.start, push.start + push.duration) if t0 < c < t0 + T]
    cuts = sorted(cuts)
    for a, b in zip(cuts[:-1], cuts[1:]):
        extra = None
        if push is not None and push.overlap(a, b) is not None:
            extra = np.array([push.fx, push.fy]) / mass
        state = integrate(state, jerk, b - a, extra)
    return state


def simulate(config: WalkingConfig, plan: FootstepPlan | None = None,
             velocity_goal: tuple | None = None, duration: float | None = None,
             push: Push | None = None, initial_state: np.ndarray | None = None,
             velocity_schedule: list | None = None) -> SimulationLog:
    """
    Run the closed loop.

    :param config: configuration (its ``mpc.formulation`` is used).
    :param plan: footstep plan (footstep mode); default 10 steps of 4 cm forward.
    :param velocity_goal: (vx, vy, wz) for velocity mode instead of a plan.
    :param duration: simulated time [s]; default until the plan's walk ends + 1.5 s.
    :param push: optional external force.
    :param velocity_schedule: optional [(t, (vx, vy, wz))] goal changes in velocity mode.
    :return: the log.
    """
    T = config.mpc.sampling_period
    if plan is None and velocity_goal is None:
        plan = straight_plan(10, 0.04, config.gait)
    mpc = WalkingMpc(config, plan)
    if velocity_goal is not None:
        mpc.set_velocity_goal(*velocity_goal)
    if duration is None:
        duration = mpc.timeline.end_tick() * T + 1.5 if velocity_goal is None else 10.0
    n_ticks = int(round(duration / T))
    state = np.zeros((3, 2))
    st = mpc.timeline.steps
    state[0] = 0.5 * (st[0].actual + st[1].actual)
    if initial_state is not None:
        state = np.array(initial_state, dtype=float)
    log = SimulationLog(config, config.mpc.formulation, push=push)
    lp = config.lipm
    schedule = sorted(velocity_schedule or [], key=lambda e: e[0])
    for k in range(n_ticks):
        t = k * T
        while schedule and schedule[0][0] <= t + 1e-9:
            mpc.set_velocity_goal(*schedule.pop(0)[1])
        t0 = time.perf_counter()
        try:
            res = mpc.step(state, tick=k)
        except StateError as exc:   # the plant left the plausible range: it has fallen
            if log.ticks:
                log.ticks[-1]['diverging'] = True
            log.fall_time, log.fall_reason = t, str(exc)
            break
        tick_time = time.perf_counter() - t0
        kind, a, b, _, _ = mpc.timeline.phase_at(k)
        zmp = zmp_from_state(state, lp.com_height, lp.gravity)
        log.samples.append({
            't': t, 'com': state[0].tolist(), 'com_vel': state[1].tolist(),
            'com_acc': state[2].tolist(), 'zmp': zmp.tolist(), 'jerk': res.jerk[0].tolist(),
            'phase': kind, 'support': sorted({int(a), int(b)})})
        log.ticks.append({
            'tick': k, 't': t, 'status': res.status, 'ok': res.found, 'fallback': res.fallback,
            'iterations': res.iterations, 'solve_time': res.solve_time,
            'update_time': res.update_time, 'tick_time': tick_time,
            'diverging': res.diverging, 'capture_point_error': res.capture_point_error,
            'xi_bound_l1': _finite(res.xi_bound_l1), 'xi_bound_linf': _finite(res.xi_bound_linf),
            'foot_displacement': {str(s): v.tolist() for s, v in res.foot_displacement.items()}})
        log.results.append(res)
        if res.fallen:          # the MPC stopped the steps: the walk is over
            log.fall_time, log.fall_reason = t, res.message
            break
        state = plant_step(state, res.jerk[0], t, T, push, lp.mass)
        if not np.all(np.isfinite(state)) or np.max(np.abs(state)) > 1e3:
            break
    contacts: dict[int, list[int]] = {}
    for s in log.samples:
        k = int(round(s['t'] / T))
        for i in s['support']:
            contacts.setdefault(i, []).append(k)
    for rep in mpc.report_steps():
        ks = contacts.get(rep.index, [])
        log.footsteps.append({
            'index': rep.index, 'side': rep.side, 'ref': rep.ref.tolist(),
            'actual': rep.actual.tolist(), 'landed': rep.landed,
            'touchdown_time': rep.touchdown_time if math.isfinite(rep.touchdown_time) else None,
            'first_contact_sample': ks[0] if ks else None,
            'last_contact_sample': ks[-1] if ks else None})
    return log


def _finite(v: float):
    return float(v) if math.isfinite(v) else None


# ---------------------------------------------------------------------- plots (Fig. 3-5)
def plot_top_view(ax, log: SimulationLog, title: str = '') -> None:
    """Paper-style top view: ZMP squares, CoM line, reference (black) / actual (red) feet."""
    from matplotlib.patches import Polygon
    from .geometry import Rectangle
    d = log.config.mpc.zmp_bounds
    for f in log.footsteps:
        ref = np.array(f['ref'])
        act = np.array(f['actual'])
        ax.add_patch(Polygon(Rectangle.from_bounds(d).corners(ref[:2], ref[2]), closed=True,
                             fill=False,
                             ec='k', lw=1.0))
        if np.linalg.norm(act[:2] - ref[:2]) > 1e-6:
            ax.add_patch(Polygon(Rectangle.from_bounds(d).corners(act[:2], act[2]), closed=True,
                                 fill=False, ec='r', lw=1.2))
            ax.plot(*act[:2], 's', color='r', ms=4)
    zmp = np.array([s['zmp'] for s in log.samples])
    com = np.array([s['com'] for s in log.samples])
    ax.plot(zmp[:, 0], zmp[:, 1], 's', ms=3, mfc='none', color='b', label='ZMP')
    ax.plot(com[:, 0], com[:, 1], '-', color='b', lw=1.2, label='CoM')
    if log.push is not None:
        ks = [k for k, s in enumerate(log.samples) if log.push.overlap(s['t'], s['t'] + 1e-9)
              is not None or log.push.start <= s['t'] < log.push.start + log.push.duration]
        if ks:
            p = com[ks[0]]
            ax.annotate('push', xy=p, xytext=(p[0], p[1] + 0.04),
                        arrowprops={'arrowstyle': '<-', 'color': 'g'}, color='g', ha='center')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title or log.formulation)
    ax.grid(True, alpha=0.3)
    ax.legend(loc='upper left', fontsize=8)


def save_plot(log: SimulationLog, path: str) -> None:
    """Top view plus ZMP/CoM y against time, as a PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(9, 8), gridspec_kw={'height_ratios': [2, 1]})
    s = log.summary()
    plot_top_view(axes[0], log, f'{log.formulation}: max |dF| = '
                  f'{1000 * s["max_foot_displacement"]:.1f} mm'
                  + ('  (DIVERGED)' if s['diverged'] else ''))
    t = [x['t'] for x in log.samples]
    axes[1].plot(t, [x['zmp'][1] for x in log.samples], 'b.', ms=3, label='ZMP y')
    axes[1].plot(t, [x['com'][1] for x in log.samples], 'b-', lw=1, label='CoM y')
    axes[1].set_xlabel('t [s]')
    axes[1].set_ylabel('y [m]')
    axes[1].grid(True, alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def save_comparison(logs: list, path: str) -> None:
    """All formulations on the same push, side by side."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(logs), 1, figsize=(9, 3.2 * len(logs)))
    for ax, log in zip(np.atleast_1d(axes), logs):
        s = log.summary()
        plot_top_view(ax, log, f'{log.formulation}: max |dF| = '
                      f'{1000 * s["max_foot_displacement"]:.1f} mm'
                      + ('  (DIVERGED)' if s['diverged'] else ''))
        if s['diverged']:
            com = np.array([x['com'] for x in log.samples])
            ax.set_ylim(-0.15, 0.25)
            ax.set_xlim(com[0, 0] - 0.05, max(f['ref'][0] for f in log.footsteps) + 0.1)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------- CLI
def add_walk_arguments(p) -> None:
    """Add the walk options of ``simulate`` and ``physics``: configuration, formulation, plan."""
    p.add_argument('--config', help='YAML parameter file (default: installed walking_mpc.yaml)')
    p.add_argument('--formulation', choices=['bounded', 'jerk', 'l2', 'l1', 'linf'])
    p.add_argument('--steps', type=int, default=10, help='number of steps of the default plan')
    p.add_argument('--step-length', type=float, default=0.04, help='[m] default plan')
    p.add_argument('--yaw-rate', type=float, default=0.0, help='[rad/step] default plan')
    p.add_argument('--plan', help='footstep plan file (YAML or JSON)')
    p.add_argument('--vx', type=float, help='velocity goal [m/s] (velocity mode)')
    p.add_argument('--vy', type=float, default=0.0)
    p.add_argument('--wz', type=float, default=0.0)


def walk_from_args(args, **mpc_changes):
    """
    Build the configuration, plan and velocity goal from :func:`add_walk_arguments` options.

    :param mpc_changes: Further ``mpc`` fields to set (None values are ignored).
    :return: (config, plan or None, goal (vx, vy, wz) or None).
    :raises WalkingMpcError: For a bad configuration or plan file.
    """
    config = load_config(args.config)
    changes = {k: v for k, v in {'formulation': args.formulation, **mpc_changes}.items()
               if v}
    if changes:
        config = config.replace(mpc=changes)
    plan = None
    if args.plan:
        plan = load_plan(args.plan, config.gait)
    elif args.vx is None:
        plan = straight_plan(args.steps, args.step_length, config.gait, args.yaw_rate)
    goal = None if args.vx is None else (args.vx, args.vy, args.wz)
    return config, plan, goal


def add_arguments(p) -> None:
    """Arguments of ``walking-mpc simulate``."""
    add_walk_arguments(p)
    p.add_argument('--solver', choices=['daqp', 'proxsuite', 'quadprog'])
    p.add_argument('--duration', type=float, help='[s] simulated time')
    p.add_argument('--push', nargs=4, type=float, metavar=('FX', 'FY', 'START', 'DURATION'),
                   help='force [N] on the CoM from START for DURATION [s]')
    p.add_argument('--json', help='write the log as JSON')
    p.add_argument('--plot', help='write the paper-style figure (PNG)')
    p.add_argument('--compare', help='write a comparison PNG of all formulations on the push')


def run_cli(args) -> int:
    """Run ``walking-mpc simulate``; prints a summary, returns 0 (1 on a config error)."""
    try:
        config, plan, goal = walk_from_args(args, solver=args.solver)
        push = Push(*args.push) if args.push else None
        log = simulate(config, plan, goal, args.duration, push)
    except WalkingMpcError as exc:
        print(f'walking-mpc simulate: {exc}')
        return 1
    s = log.summary()
    print(f'formulation {s["formulation"]}: {s["steps_taken"]} steps, '
          f'{len(log.samples)} samples of {config.mpc.sampling_period} s')
    back = s['feet_back_on_reference_at']
    print(f'  largest foot displacement {1000 * s["max_foot_displacement"]:.2f} mm; '
          + ('feet never moved' if s['max_foot_displacement'] <= 1e-6 else
             'feet not back on the references' if back is None else
             f'every step from t = {back:.1f} s on lands on its reference'))
    print(f'  diverged: {s["diverged"]}'
          + (f' (from t = {s["first_divergence_at"]:.1f} s: the fixed feet cannot absorb the '
             'push)' if s['diverged'] else ''))
    if s['fallen']:
        print(f'  fallen at t = {s["fall_time"]:.1f} s: {s["fall_reason"]}')
    print(f'  fallbacks {s["fallbacks"]}; solve median {s["solve_ms_median"]:.3f} ms, max '
          f'{s["solve_ms_max"]:.3f} ms; tick median {s["tick_ms_median"]:.3f} ms')
    if s['max_xi_bound_l1'] is None:
        print('  exact-penalty bound on xi (Section V-E): not computed (l1 and linf only)')
    else:
        print(f'  exact-penalty bound on xi (Section V-E), median / max over ticks: l1 '
              f'{s["median_xi_bound_l1"]:.0f} / {s["max_xi_bound_l1"]:.3g}, linf '
              f'{s["median_xi_bound_linf"]:.0f} / {s["max_xi_bound_linf"]:.3g} (feet move only '
              'where the bound exceeds xi)')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(log.to_json(), fh, indent=1)
        print(f'  wrote {args.json}')
    if args.plot:
        save_plot(log, args.plot)
        print(f'  wrote {args.plot}')
    if args.compare:
        logs = []
        for f in ('bounded', 'l2', 'l1', 'linf'):
            logs.append(simulate(config.replace(mpc={'formulation': f}), plan, goal,
                                 args.duration, push))
        save_comparison(logs, args.compare)
        print(f'  wrote {args.compare}')
    return 0
