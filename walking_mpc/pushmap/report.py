# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc pushmap``: the push map on the LIPM or in MuJoCo, heat maps, table and JSON.

Runs :func:`walking_mpc.pushmap.grid.run_pushmap` on the campaign's Dask engine (all cores by
default, ``--workers N``; 0 runs in this process), then writes the heat maps (phase x
direction, one panel per formulation, each cell annotated with its percentage of the LIPM
capturability bound, and panels of the bound itself), a markdown table and the JSON.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np

from ..campaign.engine import available_cores, Engine
from .grid import DIRECTIONS, FORMULATIONS, PLANTS, PushMap, run_pushmap

NAMES = dict(DIRECTIONS)


def add_arguments(p) -> None:
    """Arguments of ``walking-mpc pushmap``."""
    p.add_argument('--plant', choices=PLANTS, default='lipm',
                   help='lipm (default): the LIPM loop of simulate; mujoco: NAO in MuJoCo')
    p.add_argument('--formulations', nargs='+', default=list(FORMULATIONS),
                   help='push-map formulations (bounded, l1, linf, l1+timing, ...)')
    p.add_argument('--step-timing', action='store_true',
                   help='add l1+timing if not listed (the formulations with step timing)')
    p.add_argument('--phases', type=int, default=16, help='push start times over the cycle')
    p.add_argument('--directions', type=float, nargs='+',
                   default=[a for a, _ in DIRECTIONS], help='[deg] from +x (default 8)')
    p.add_argument('--duration', type=float, default=0.1, help='[s] push duration')
    p.add_argument('--high', type=float, help='[N] largest force tried (lipm 64, mujoco 64)')
    p.add_argument('--bisection-steps', type=int,
                   help='bisection rounds after the first (lipm 8, mujoco 5)')
    p.add_argument('--sensors', choices=('nao', 'ideal'), default='nao',
                   help='mujoco: nao (default, physics/sensors.py) or ideal')
    p.add_argument('--seed', type=int, default=0, help='mujoco: seed of the sensor noise')
    p.add_argument('--workers', type=int, default=None,
                   help=f'Dask worker processes (default: all cores, {available_cores()}); '
                   '0 = in this process')
    p.add_argument('--results', help='JSON-lines file of the walks (resumable)')
    p.add_argument('--json', help='write the push map as JSON')
    p.add_argument('--table', help='write the markdown table')
    p.add_argument('--plot', help='write the heat maps (PNG)')
    p.add_argument('--progress', action='store_true', help='progress bar on stderr')


def run(args) -> int:
    """Run ``walking-mpc pushmap``."""
    forms = list(args.formulations)
    if args.step_timing and 'l1+timing' not in forms:
        forms.append('l1+timing')
    high = args.high if args.high is not None else 64.0
    steps = args.bisection_steps if args.bisection_steps is not None else \
        (8 if args.plant == 'lipm' else 5)
    meta = {'command': 'walking-mpc ' + ' '.join(sys.argv[1:]) if sys.argv else '',
            'commit': _commit()}        # the tree the walks run on (before they run)
    try:
        with Engine(args.workers) as engine:
            pm = run_pushmap(engine, args.plant, tuple(forms), args.phases,
                             tuple(args.directions), args.duration, high, steps, args.sensors,
                             args.seed, args.results, args.progress)
    except ValueError as exc:
        print(f'walking-mpc pushmap: error: {exc}', file=sys.stderr)
        return 1
    pm.meta = meta
    text = table(pm)
    print(text)
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(pm.to_json(), fh, indent=1)
        print(f'wrote {args.json}')
    if args.table:
        with open(args.table, 'w', encoding='utf-8') as fh:
            fh.write(text + '\n')
        print(f'wrote {args.table}')
    if args.plot:
        save_heatmaps(pm, args.plot)
        print(f'wrote {args.plot}')
    return 0


def _commit() -> str:
    """Return the git commit of the source tree (empty when not a git checkout)."""
    try:
        return subprocess.run(['git', 'describe', '--always', '--dirty'], capture_output=True,
                              text=True, cwd=os.path.dirname(os.path.abspath(__file__)),
                              timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ''


def table(pm: PushMap) -> str:
    """
    Markdown: per direction, min / median / max over the phases of each formulation [N].

    Then the ratio to bounded (min over the phases) and the fraction of the capturability
    bound (min / median over the phases) of each formulation, and the bounds.
    """
    dirs = [NAMES.get(a, f'{a:g} deg') for a in pm.directions]
    head = '| formulation | ' + ' | '.join(dirs) + ' |'
    sep = '|---|' + '---|' * len(dirs)
    lines = [f'Largest force survived [N over {pm.duration:g} s] (min / median / max over '
             f'{len(pm.phases)} phases), plant {pm.plant}'
             + (f', sensors {pm.sensors}' if pm.plant == 'mujoco' else ''), '', head, sep]

    def mmm(a):
        return f'{a.min():.1f} / {np.median(a):.1f} / {a.max():.1f}'
    for f in pm.formulations:
        v = pm.survived[f]
        lines.append(f'| {f} | ' + ' | '.join(mmm(v[:, j]) for j in range(len(dirs))) + ' |')
    for name, bound in _bounds(pm):
        lines.append(f'| {name} | ' + ' | '.join(mmm(bound[:, j]) for j in range(len(dirs)))
                     + ' |')
    if 'bounded' in pm.formulations:
        b = pm.survived['bounded']
        lines += ['', 'Ratio to bounded, min / median over the phases (a cell of bounded at 0 '
                  'is left out)', '', head, sep]
        for f in pm.formulations:
            if f == 'bounded':
                continue
            cells = []
            for j in range(len(dirs)):
                ok = b[:, j] > 0
                r = pm.survived[f][ok, j] / b[ok, j]
                cells.append(f'{r.min():.2f} / {np.median(r):.2f}' if len(r) else '-')
            lines.append(f'| {f} | ' + ' | '.join(cells) + ' |')
    for sampled in (False, True):
        if sampled and pm.bound_sampled is None:
            continue
        lines += ['', 'Fraction of the ' + ('sampled ' if sampled else '') + 'capturability '
                  'bound (the bound of the formulation\'s timing), min / median over the '
                  'phases', '', head, sep]
        for f in pm.formulations:
            bound = _bound_of(pm, f, sampled)
            r = pm.survived[f] / np.maximum(bound, 1e-9)
            cells = [f'{r[:, j].min():.2f} / {np.median(r[:, j]):.2f}'
                     for j in range(len(dirs))]
            lines.append(f'| {f} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def _bounds(pm: PushMap) -> list:
    """[(name, (P, D) bound)] of the bounds the map holds."""
    out = [('bound (fixed timing)', pm.bound), ('bound (timing)', pm.bound_timing)]
    if pm.bound_sampled is not None:
        out += [('sampled bound (fixed timing)', pm.bound_sampled),
                ('sampled bound (timing)', pm.bound_timing_sampled)]
    return out


def _bound_of(pm: PushMap, formulation: str, sampled: bool) -> np.ndarray:
    """Return the bound a formulation is compared with: of its timing, sampled or free."""
    timing = formulation.endswith('+timing')
    if sampled and pm.bound_sampled is not None:
        return pm.bound_timing_sampled if timing else pm.bound_sampled
    return pm.bound_timing if timing else pm.bound


def save_heatmaps(pm: PushMap, path: str) -> None:
    """Heat maps: phase x direction per formulation (% of the bound written in), and bounds."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    sampled = pm.bound_sampled is not None
    panels = [(f, pm.survived[f], _bound_of(pm, f, sampled)) for f in pm.formulations]
    panels += [('capturability ' + name, b, None) for name, b in _bounds(pm)]
    n = len(panels)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    # one colour scale for the formulations, one for the bounds (they reach 3x higher)
    vmax_f = max(float(np.max(pm.survived[f])) for f in pm.formulations)
    vmax_b = max(float(np.max(b)) for _, b in _bounds(pm))
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.6 * rows), squeeze=False)
    dirs = [NAMES.get(a, f'{a:g}') for a in pm.directions]
    t0 = pm.phases[0]
    for ax, (name, v, bound) in zip(axes.ravel(), panels):
        vmax = vmax_b if bound is None else vmax_f
        im = ax.imshow(v, aspect='auto', origin='lower', vmin=0.0, vmax=max(vmax, 1e-9),
                       cmap='viridis')
        ax.set_title(name, fontsize=10)
        ax.set_xticks(range(len(dirs)))
        ax.set_xticklabels(dirs, rotation=45, ha='right', fontsize=7)
        ax.set_yticks(range(len(pm.phases)))
        ax.set_yticklabels([f'{t - t0:.3f}' for t in pm.phases], fontsize=6)
        ax.set_ylabel(f'push start - {t0:g} s [s]', fontsize=8)
        if bound is not None:       # the bound drawn over: % of it in each cell, and contours
            for i in range(v.shape[0]):
                for j in range(v.shape[1]):
                    ax.text(j, i, f'{100 * v[i, j] / max(bound[i, j], 1e-9):.0f}',
                            ha='center', va='center', fontsize=5, color='w')
            if min(bound.shape) > 1:
                ax.contour(bound, levels=6, colors='red', linewidths=0.6)
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04, label=f'N over {pm.duration:g} s')
    for ax in axes.ravel()[n:]:
        ax.axis('off')
    sensors = f', sensors {pm.sensors}' if pm.plant == 'mujoco' else ''
    which = ', sampled: the controller reacts at the first sample after the push' \
        if sampled else ''
    title = (f'Push map ({pm.plant}{sensors}): largest survived force; cell text = % of the '
             f'LIPM capturability bound (of its timing{which}), red contours = that bound')
    if pm.meta:
        title += '\n' + '\n'.join(textwrap.wrap(f'{pm.meta.get("command", "")} @ '
                                                f'{pm.meta.get("commit", "")}', 160))
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ['add_arguments', 'run', 'save_heatmaps', 'table']
