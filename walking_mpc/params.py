# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Parameters of walking_mpc: one frozen dataclass per component.

Each field carries its default (the paper's Section VI values for NAO), its unit, its closed
range and whether it changes QP sizes (``read_only`` for a ROS node). ``validate()`` raises
:class:`~walking_mpc.exceptions.ConfigError` naming the field, the value and the rule. The ROS
nodes declare one parameter per field from the same metadata, so the YAML files in ``config/``,
the nodes and the README table share a single source of truth.

Conventions
-----------
``zmp_bounds`` = (front, left, back, right) distances [m] from the foot's point of interest (the
ankle projection) to the edges of the ZMP rectangle, in the foot frame; i.e. the paper's
d_z = [d1, d2, d3, d4] with D_z = [[-1, 0], [0, -1], [1, 0], [0, 1]], so that
-d3 <= q_x <= d1 and -d4 <= q_y <= d2 (Section IV). Right and left feet use the same bounds.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml

from .exceptions import ConfigError
from .geometry import Rectangle, inside_by_angles

FORMULATIONS = ('bounded', 'jerk', 'l2', 'l1', 'linf')
SOLVERS = ('daqp', 'proxsuite', 'quadprog')
FF_MODES = ('theta', 'two_theta', 'hull')
MAX_CONDITION = 1e12    # largest condition number of (14) accepted
TICK_TOLERANCE = 1e-6   # [samples] a duration this close to k T is the multiple k T


def ticks_of(duration: float, T: float) -> int | None:
    """
    Return the number of samples of period ``T`` in ``duration``, None if it is no multiple of T.

    :param duration: A duration [s] (or a time, counted from sample 0).
    :param T: Sampling period [s], > 0.
    :return: k with |duration / T - k| <= ``TICK_TOLERANCE``, or None (also for non-finite
        values).
    """
    r = duration / T
    if not math.isfinite(r):
        return None
    k = round(r)
    return int(k) if abs(r - k) <= TICK_TOLERANCE else None


def param(default, description: str, unit: str = '', low=None, high=None,
          read_only: bool = False, choices: tuple | None = None, positive: bool = False):
    """Declare a dataclass field with the metadata the nodes and docs use."""
    meta = {'description': description, 'unit': unit, 'low': low, 'high': high,
            'read_only': read_only, 'choices': choices, 'positive': positive}
    if isinstance(default, (list, tuple)):
        return field(default_factory=lambda: tuple(default), metadata=meta)
    return field(default=default, metadata=meta)


class ParamGroup:
    """
    Base of every parameter dataclass: validation from field metadata, ``replace``, dicts.

    Public: node and plant parameter groups outside this module derive from it.
    """

    def validate(self) -> None:
        """
        Check every field against its metadata and the cross-field rules.

        :raises ConfigError: On the first rule broken.
        """
        for f in dataclasses.fields(self):
            _check_field(type(self).__name__, f, getattr(self, f.name))
        self._validate_cross()

    def _validate_cross(self) -> None:
        """Cross-field rules; overridden where a component has any."""

    def replace(self, **changes):
        """Return a validated copy with ``changes`` applied (unknown names refused)."""
        names = {f.name for f in dataclasses.fields(self)}
        for key in changes:
            if key not in names:
                raise ConfigError(f'{type(self).__name__}.{key}', changes[key],
                                  'unknown parameter')
        new = dataclasses.replace(self, **{k: _coerce(self, k, v) for k, v in changes.items()})
        new.validate()
        return new

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python dict of the fields (tuples as lists)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    @classmethod
    def from_dict(cls, values: dict[str, Any]):
        """Build and validate from a dict; unknown keys are refused."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(values) - names
        if unknown:
            key = sorted(unknown)[0]
            raise ConfigError(f'{cls.__name__}.{key}', values[key], 'unknown parameter')
        base = cls()
        obj = dataclasses.replace(base, **{k: _coerce(base, k, v) for k, v in values.items()})
        obj.validate()
        return obj


def _coerce(obj, name: str, value):
    """Convert YAML/ROS values to the field's Python type (int -> float, list -> tuple)."""
    current = getattr(obj, name)
    if isinstance(current, tuple):
        if not isinstance(value, (list, tuple, np.ndarray)):
            raise ConfigError(name, value, 'expected a list of numbers')
        try:
            return tuple(float(v) for v in value)
        except (TypeError, ValueError):
            raise ConfigError(name, value, 'expected a list of numbers') from None
    if isinstance(current, bool):
        if not isinstance(value, (bool, np.bool_)):
            raise ConfigError(name, value, 'expected a boolean')
        return bool(value)
    if isinstance(current, int):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise ConfigError(name, value, 'expected an integer')
        return int(value)
    if isinstance(current, float):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ConfigError(name, value, 'expected a number')
        return float(value)
    if isinstance(current, str):
        if not isinstance(value, str):
            raise ConfigError(name, value, 'expected a string')
        return value
    return value


def _check_field(owner: str, f, value) -> None:
    meta = f.metadata
    name = f.name
    values = value if isinstance(value, tuple) else (value,)
    if meta.get('choices') is not None and value not in meta['choices']:
        raise ConfigError(name, value, f'must be one of {", ".join(meta["choices"])}')
    for v in values:
        if isinstance(v, str):
            continue
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(name, value, 'must be finite')
        if meta.get('low') is not None and v < meta['low']:
            raise ConfigError(name, value, f'must be >= {meta["low"]}')
        if meta.get('high') is not None and v > meta['high']:
            raise ConfigError(name, value, f'must be <= {meta["high"]}')
        if meta.get('positive') and not v > 0:
            raise ConfigError(name, value, 'must be > 0')


@dataclass(frozen=True)
class LipmParams(ParamGroup):
    """Linear inverted pendulum: CoM at constant height above flat ground, eq. (1)."""

    gravity: float = param(9.8, 'Norm of the gravity acceleration g', 'm/s^2', 0.1, 100.0,
                           read_only=True, positive=True)
    com_height: float = param(0.26, 'Constant CoM height c_z above the ground', 'm', 0.01, 5.0,
                              read_only=True, positive=True)
    mass: float = param(5.305, 'Robot mass m (NAO H25 V5); converts pushes to accelerations',
                        'kg', 0.01, 1000.0, positive=True)


@dataclass(frozen=True)
class MpcParams(ParamGroup):
    """LMPC problem (14)-(21): horizon, gains, ZMP support geometry, solver settings."""

    sampling_period: float = param(0.1, 'Sampling period T of the MPC (tick period)', 's',
                                   0.001, 1.0, read_only=True, positive=True)
    horizon_steps: int = param(15, 'Number N of samples in the preview window', '', 2, 200,
                               read_only=True)
    formulation: str = param('bounded', 'QP formulation: bounded (16), jerk (Herdt 2010 '
                             'reference), l2 (18), l1 (20), linf (21)', choices=FORMULATIONS)
    alpha: float = param(150.0, 'Gain alpha on the CoM velocity term of (14)', '', 0.0, 1e9)
    beta: float = param(2000.0, 'Gain beta on the ZMP reference term of (14)', '', 0.0, 1e9)
    gamma: float = param(1.0, 'Gain gamma on the CoM jerk term of (14)', '', 1e-9, 1e9,
                         positive=True)
    zmp_bounds: tuple = param((0.04, 0.015, 0.02, 0.015),
                              'ZMP rectangle d_z = (front, left, back, right) around the '
                              'ankle projection, foot frame', 'm', 0.0, 0.5)
    ds_margin: float = param(0.002, 'Extra margin of the double-support rectangles (d_z^s = '
                             'd_z - margin), eq. (11)', 'm', 0.0, 0.1)
    ff_mode: str = param('theta', 'Double support at the start of the window (F-F): theta '
                         '(QP variable, 0 <= theta <= theta_max), two_theta (intersection of '
                         'both moved rectangles) or hull (exact convex hull)', choices=FF_MODES)
    theta_max: float = param(0.85, 'Upper bound of theta in the F-F double support', '',
                             0.0, 1.0)
    theta_profile: tuple = param((), 'Predefined theta per double-support sample, eq. (12); '
                                 'empty = linear (j+1)/(n+1)', '', 0.0, 1.0)
    lock_time: float = param(0.0, 'A step whose touch-down is closer than this is fixed', 's',
                             0.0, 10.0)
    solver: str = param('daqp', 'QP solver backend', choices=SOLVERS)
    warm_start: bool = param(True, 'Warm-start (16) from the previous active set shifted by one '
                             'sample (daqp)')
    solver_tolerance: float = param(1e-9, 'Primal/dual tolerance handed to the solver', '',
                                    1e-14, 1e-2, positive=True)
    # Low bound measured with `walking-mpc simulate` (daqp, 10-step plan, the 1 N push and
    # velocity mode, every formulation): 0 fallbacks need 30 iterations at N = 15 (linf,
    # velocity mode) and 100 at N = 22; below, the walk is lost. 200 keeps a margin.
    max_iterations: int = param(1000, 'Iteration cap of the solver (at least 200: fewer lose '
                                'the walk, 30 are needed at N = 15 and 100 at N = 22)', '', 200,
                                1000000)
    stop_after_failures: int = param(5, 'After this many consecutive failed solves the walk '
                                     'is stopped: one final step beside the stance foot', '',
                                     1, 1000)
    divergence_margin: float = param(0.01, 'Capture point this far outside the hull of the '
                                     "window's supports reports divergence", 'm', 0.0, 1.0)
    step_timing: bool = param(False, 'Step timing adaptation: when the plan of the paper\'s '
                              'timing diverges, the current swing may land sooner (candidate '
                              'durations down to min_swing_duration, the longest one whose plan '
                              'is viable is kept); off = the paper\'s fixed timing')
    min_swing_duration: float = param(0.2, 'Step timing: shortest swing (lift-off to touch-down) '
                                      'a shortened step may get', 's', 0.0, 10.0)
    # measured (walking-mpc simulate, 10-step walk, l1): the unpushed plans end at most
    # 0.025 m outside; a plan of a lost walk 1 m to 1e3 m (exp(omega N T) = 1e4)
    timing_margin: float = param(0.1, 'Step timing: a plan whose final capture point lies '
                                 'farther than this outside the feet of its window diverges '
                                 '(retiming is then tried)', 'm', 0.0, 10.0)
    # measured: capture-point innovations of the unpushed MuJoCo walk (NAO's sensors, seed 0)
    # reach 3.4 mm, 12 N pushes give 6.6-8.6 mm; on the LIPM they are 0 without a push.
    # capture_fraction on 12 LIPM push-map cells: 0.2 worse than without the LP, 0.5 as
    # without, 0.8-1.0 +20-25 %
    capture_innovation: float = param(0.005, 'Step timing: a measured capture point this far '
                                      "from the previous plan's prediction is a push: the "
                                      'next steps and the swing timing are placed by the '
                                      'capturability LP; 0 = never', 'm', 0.0, 1.0)
    capture_fraction: float = param(0.9, 'Step timing: the LP places the steps that capture this '
                                    'fraction of the largest impulse still capturable along the '
                                    'capture-point error, with the least l1 change of the steps',
                                    '', 0.0, 1.0, positive=True)
    fall_timeout: float = param(0.5, 'Diverging this long (capture point outside the supports) '
                                'means fallen: no more steps, a stand-still plan over the '
                                'current supports is held, ERROR; 0 = never', 's', 0.0, 60.0)

    @property
    def zmp_rectangle(self) -> Rectangle:
        """The ZMP rectangle d_z of ``zmp_bounds`` (the one place its tuple order is decoded)."""
        return Rectangle.from_bounds(self.zmp_bounds)

    def _validate_cross(self) -> None:
        if len(self.zmp_bounds) != 4:
            raise ConfigError('zmp_bounds', self.zmp_bounds,
                              'needs 4 values (front, left, back, right)')
        if self.zmp_bounds[0] + self.zmp_bounds[2] <= 0 or \
                self.zmp_bounds[1] + self.zmp_bounds[3] <= 0:
            raise ConfigError('zmp_bounds', self.zmp_bounds, 'the rectangle has no area')


@dataclass(frozen=True)
class PenaltyParams(ParamGroup):
    """Foot-repositioning penalties: (18) l2 gain mu; (20) l1 mu, xi; (21) linf mu, nu, xi."""

    l2_mu: float = param(2e6, 'l2 (18): gain mu on ||dF||^2', '', 1e-9, 1e15, positive=True)
    l1_mu: float = param(1000.0, 'l1 (20): gain mu on ||dV||^2', '', 0.0, 1e15)
    l1_xi: float = param(4000.0, 'l1 (20): gain xi on 1^T dV (dV >= 0)', '', 0.0, 1e15)
    l1_directions: tuple = param((1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0),
                                 'l1 (20): columns of S as x0, y0, x1, y1, ...; must '
                                 'positively span the plane (s >= 3)', '', -1e3, 1e3)
    linf_mu: float = param(1000.0, 'linf (21): gain mu on ||dV||^2', '', 0.0, 1e15)
    linf_nu: float = param(0.001, 'linf (21): gain nu on w^2', '', 0.0, 1e15)
    linf_xi: float = param(4000.0, 'linf (21): gain xi on w (|dV| <= w)', '', 0.0, 1e15)
    linf_directions: tuple = param((1.0, 0.0, 0.0, 1.0), 'linf (21): columns of S as x0, y0, '
                                   'x1, y1, ...; must span the plane (s >= 2)', '', -1e3, 1e3)

    def _validate_cross(self) -> None:
        rules = (('l1_directions', 3, True), ('linf_directions', 2, False))
        for name, minimum, positive in rules:
            value = getattr(self, name)
            if len(value) % 2 or len(value) < 4:
                raise ConfigError(name, value, 'needs pairs x, y of at least two directions')
            S = np.asarray(value).reshape(-1, 2).T
            check_directions(S, positive_span=positive, name=name)
            if S.shape[1] < minimum:
                raise ConfigError(name, value, f'needs s >= {minimum} directions')

    def directions(self, formulation: str) -> np.ndarray:
        """Direction matrix S (2 x s) of a formulation; identity for l2."""
        if formulation == 'l1':
            return np.asarray(self.l1_directions, dtype=float).reshape(-1, 2).T.copy()
        if formulation == 'linf':
            return np.asarray(self.linf_directions, dtype=float).reshape(-1, 2).T.copy()
        return np.eye(2)


def check_directions(S: np.ndarray, positive_span: bool, name: str = 'directions') -> None:
    """
    Check a direction matrix S (2 x s) of (8).

    With ``positive_span`` the columns must positively span the plane (needed by (20), where
    dV >= 0): s >= 3 and every direction of the plane is a non-negative combination. Checked
    by a strict separating test: the cone is the plane iff no unit vector u has u^T S_j <= 0
    for all j; equivalently the angular gaps between sorted column angles are all < pi.

    :raises ConfigError: If S is degenerate.
    """
    S = np.asarray(S, dtype=float)
    flat = tuple(S.T.ravel())
    if S.ndim != 2 or S.shape[0] != 2 or not np.all(np.isfinite(S)):
        raise ConfigError(name, flat, 'S must be a finite 2 x s matrix')
    norms = np.linalg.norm(S, axis=0)
    if np.any(norms < 1e-9):
        raise ConfigError(name, flat, 'directions must be non-zero')
    if np.linalg.matrix_rank(S, tol=1e-9) < 2:
        raise ConfigError(name, flat, 'directions must span the plane')
    if positive_span:
        if S.shape[1] < 3:
            raise ConfigError(name, flat, 'at least 3 directions are needed to positively '
                              'span the plane (Caratheodory), s >= 3')
        if not inside_by_angles(S.T):
            raise ConfigError(name, flat, 'directions do not positively span the plane '
                              '(some half-plane contains none of them)')


@dataclass(frozen=True)
class GaitParams(ParamGroup):
    """Step timing, foot safety zone (13) and velocity-mode step limits."""

    single_support_duration: float = param(0.4, 'Single support duration (4 samples)', 's',
                                           0.0, 10.0)
    double_support_duration: float = param(0.2, 'Double support duration (2 samples)', 's',
                                           0.0, 10.0)
    initial_double_support_duration: float = param(0.4, 'Double support before the first '
                                                   'step from standstill', 's', 0.0, 10.0)
    step_width: float = param(0.1, 'Nominal lateral distance between the feet (|O_L| y)', 'm',
                              0.0, 1.0, positive=True)
    safety_offset_x: float = param(0.0, 'O_L x: nominal forward offset of the next foot', 'm',
                                   -1.0, 1.0)
    safety_zone: tuple = param((0.08, 0.04, 0.06, 0.02), 'Foot safety zone d_f = (front, '
                               'outer, back, inner) around O_L in the previous foot frame, (13)',
                               'm', 0.0, 1.0)
    max_step_length: float = param(0.06, 'Velocity mode: largest forward step', 'm', 0.0, 1.0)
    max_step_back: float = param(0.03, 'Velocity mode: largest backward step', 'm', 0.0, 1.0)
    max_step_lateral: float = param(0.03, 'Velocity mode: largest lateral widening', 'm',
                                    0.0, 1.0)
    max_step_yaw: float = param(0.35, 'Velocity mode: largest yaw change per step', 'rad',
                                0.0, 1.0)
    step_height: float = param(0.02, 'Swing foot apex height above the ground', 'm', 0.0, 0.5)
    frame_id: str = param('world', 'World frame of CoM states, footsteps and outputs')

    def _validate_cross(self) -> None:
        if len(self.safety_zone) != 4:
            raise ConfigError('safety_zone', self.safety_zone,
                              'needs 4 values (front, outer, back, inner)')
        if self.single_support_duration + self.double_support_duration <= 0.0:
            raise ConfigError('single_support_duration', self.single_support_duration,
                              'a step needs a positive total duration')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')


@dataclass(frozen=True)
class WalkingConfig:
    """Every parameter of the walking pattern generator, grouped by component."""

    lipm: LipmParams = field(default_factory=LipmParams)
    mpc: MpcParams = field(default_factory=MpcParams)
    penalty: PenaltyParams = field(default_factory=PenaltyParams)
    gait: GaitParams = field(default_factory=GaitParams)

    GROUPS = ('lipm', 'mpc', 'penalty', 'gait')

    def validate(self) -> None:
        """Validate every group and the cross-group rules."""
        for g in self.GROUPS:
            getattr(self, g).validate()
        T = self.mpc.sampling_period
        for name in ('single_support_duration', 'double_support_duration',
                     'initial_double_support_duration'):
            value = getattr(self.gait, name)
            if ticks_of(value, T) is None:
                raise ConfigError(f'gait.{name}', value,
                                  f'must be a multiple of the sampling period {T}')
        # the ZMP-variable Hessian of (14) contains P_zu^-T P_zu^-1, whose condition number
        # grows as exp(2 omega N T) (measured: 1.3e8 at N T = 1.5 s, 1.9e16 at 3 s): beyond
        # 1e12 no double-precision solver is reliable; the jerk formulation stays fine
        w = math.sqrt(self.lipm.gravity / self.lipm.com_height)
        preview = self.mpc.horizon_steps * T
        if self.mpc.formulation != 'jerk' and 2.0 * w * preview > math.log(MAX_CONDITION):
            raise ConfigError('mpc.horizon_steps', self.mpc.horizon_steps,
                              f'a preview of N T = {preview:.2f} s makes the ZMP-variable '
                              f'Hessian condition number about {math.exp(2 * w * preview):.1e} '
                              f'(> {MAX_CONDITION:.0e}, exp(2 omega N T)): shorten the preview '
                              f'to N T <= {math.log(MAX_CONDITION) / (2 * w):.2f} s (e.g. a '
                              'smaller sampling_period) or use formulation jerk')
        if self.mpc.ds_margin >= min(self.mpc.zmp_bounds[0] + self.mpc.zmp_bounds[2],
                                     self.mpc.zmp_bounds[1] + self.mpc.zmp_bounds[3]) / 2:
            raise ConfigError('mpc.ds_margin', self.mpc.ds_margin,
                              'must be smaller than half the ZMP rectangle')

    def replace(self, **groups) -> 'WalkingConfig':
        """Return a validated copy; ``groups`` maps group names to dicts of field changes."""
        new = {g: getattr(self, g) for g in self.GROUPS}
        for g, changes in groups.items():
            if g not in self.GROUPS:
                raise ConfigError(g, changes, f'unknown group, expected one of {self.GROUPS}')
            new[g] = new[g].replace(**changes)
        cfg = WalkingConfig(**new)
        cfg.validate()
        return cfg

    def flat(self) -> dict[str, Any]:
        """``{'group.field': value}`` of every parameter (the ROS parameter names)."""
        return {f'{g}.{k}': v for g in self.GROUPS for k, v in getattr(self, g).to_dict().items()}

    @classmethod
    def from_flat(cls, values: dict[str, Any]) -> 'WalkingConfig':
        """Build from ``{'group.field': value}``, the inverse of :meth:`flat`."""
        groups: dict[str, dict] = {g: {} for g in cls.GROUPS}
        for key, v in values.items():
            if not isinstance(key, str):
                raise ConfigError(str(key), v, 'parameter names are strings')
            g, _, name = key.partition('.')
            if g not in groups or not name:
                raise ConfigError(key, v, 'unknown parameter')
            groups[g][name] = v
        cfg = cls(**{g: _group_class(g).from_dict(d) for g, d in groups.items()})
        cfg.validate()
        return cfg

    @classmethod
    def from_yaml(cls, path: str, node: str = 'walking_pattern_generator') -> 'WalkingConfig':
        """Load ``<node>: ros__parameters: {group: {field: value}}`` from a YAML file."""
        with open(path, encoding='utf-8') as fh:
            try:
                data = yaml.safe_load(fh) or {}
            except yaml.YAMLError as exc:
                mark = getattr(exc, 'problem_mark', None)
                where = f' at line {mark.line + 1}' if mark is not None else ''
                raise ConfigError('config', path, f'not valid YAML{where}: '
                                  f'{getattr(exc, "problem", None) or exc}') from None
        if not isinstance(data, dict) or not isinstance(data.get(node) or {}, dict):
            raise ConfigError('config', path, f'expected {node}: ros__parameters: {{...}}')
        params = (data.get(node) or {}).get('ros__parameters') or {}
        flat = {}
        for g, d in params.items():
            if isinstance(d, dict):
                flat.update({f'{g}.{k}': v for k, v in d.items()})
            else:
                flat[g] = d
        flat = {k: v for k, v in flat.items() if k.partition('.')[0] in cls.GROUPS}
        return cls.from_flat(flat)


def _group_class(group: str):
    return {'lipm': LipmParams, 'mpc': MpcParams, 'penalty': PenaltyParams,
            'gait': GaitParams}[group]


def field_metadata(group: str) -> list[tuple[str, Any, dict]]:
    """``[(field name, default, metadata)]`` of a group, for declaring ROS parameters."""
    obj = _group_class(group)()
    return [(f.name, getattr(obj, f.name), dict(f.metadata)) for f in dataclasses.fields(obj)]


def find_share_file(subdir: str, name: str, source_dir: str, parameter: str = 'config') -> str:
    """
    Locate an installed data file of the package.

    Search order: ``<prefix>/share/walking_mpc/<subdir>`` for each prefix of AMENT_PREFIX_PATH
    (colcon), then under ``sys.prefix`` (pip data files), then ``source_dir`` (source tree).

    :param subdir: ``config`` or ``robots``.
    :param name: File name.
    :param source_dir: Directory of the file in the source tree.
    :param parameter: The parameter the file was given by (named in the error).
    :return: Absolute path of the first match.
    :raises ConfigError: If no candidate holds the file.
    """
    share = os.path.join('share', 'walking_mpc', subdir)
    candidates = [os.path.join(prefix, share)
                  for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
                  if prefix]
    candidates += [os.path.join(sys.prefix, share), source_dir]
    for c in candidates:
        path = os.path.join(c, name)
        if os.path.isfile(path):
            return path
    raise ConfigError(parameter, name, f'not found in {candidates}')


def find_config(name: str = 'walking_mpc.yaml', parameter: str = 'config') -> str:
    """
    Locate a file of ``config/``: the ament share directory, the pip data dir, or the source tree.

    :param parameter: The parameter that names the file (``plan_file``, ...), for the error.
    :raises ConfigError: If it is nowhere.
    """
    return find_share_file('config', name, os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config'), parameter)


def load_config(path: str | None = None) -> WalkingConfig:
    """Load the generator configuration (default: the installed ``walking_mpc.yaml``)."""
    return WalkingConfig.from_yaml(path or find_config())
