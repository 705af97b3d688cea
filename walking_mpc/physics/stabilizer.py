# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Feedback below the MPC: DCM tracking through a desired ZMP, realised by CoM admittance.

Between two MPC ticks the plan gives the CoM c_p, c'_p, c''_p (constant jerk, exact), hence
its ZMP z_p = c_p - c''_p / omega^2 (eq. (1)) and its divergent component of motion (DCM,
capture point) xi_p = c_p + c'_p / omega, omega = sqrt(g / c_z). With the estimated state
(c, c') and xi = c + c' / omega, the LIPM gives xi' = omega (xi - z); the desired ZMP

    z_d = z_p + (1 + k_xi / omega) (xi - xi_p)

makes the DCM error decay as (xi - xi_p)' = -k_xi (xi - xi_p) (lipm_walking_controller's DCM
feedback, without its integral term). A position-controlled robot cannot command a ZMP; it is
realised by CoM admittance (the same controller's "CoM admittance"): the CoM target of the IK
gets an offset dc whose velocity follows the ZMP error,

    dc' = A_c (p - z_d) - dc / tau_leak,    |dc| <= dc_max,

so a ZMP p behind z_d pulls the CoM back, whose backward acceleration moves the ZMP forward.
The leak returns dc to zero when the errors vanish. p is the LIPM part of the measured ZMP
(the estimator removes the CoP shift d / omega^2 of an external force d). The admittance
yields to a push; ``force_gate`` > 0 scales A_c by max(0, 1 - |d| / gate), so that the
robot stays stiff while a force acts (off by default: measured trade-off in docs/physics.md).

Foot damping (:class:`FootDamping`, ``cop_gain`` > 0, on with NAO's sensors): the sole
target of a single-support foot is rotated so that its measured CoP follows z_d (the CoP
control a torque-controlled ankle would do, as a rotation for a position-controlled one).

Servo sag. A stiff position servo under gravity load settles off its target, so the CoM the
encoders measure lags the IK's CoM by a slowly varying b. Uncorrected, replanning from the
measured state every tick re-anchors the plan on the sagged CoM and the command drifts by b
per tick. The estimate b_hat, a first-order filter (time constant ``sag_time_constant``) of
c_ik - c_kin, is added to the CoM target.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..params import ParamGroup, param


@dataclass(frozen=True)
class StabilizerParams(ParamGroup):
    """Gains of the DCM stabilizer and of the servo-sag compensation."""

    dcm_gain: float = param(8.0, 'DCM error decay rate k_xi (0 disables the DCM feedback)',
                            '1/s', 0.0, 100.0)
    com_admittance: float = param(3.0, 'CoM admittance A_c: CoM velocity offset per metre '
                                  'of ZMP error (0 disables)', '1/s', 0.0, 100.0)
    leak_time_constant: float = param(1.0, 'Time constant tau_leak returning the CoM offset '
                                      'to zero', 's', 0.01, 100.0, positive=True)
    max_offset: float = param(0.03, 'Largest CoM offset dc', 'm', 0.0, 0.2)
    max_zmp_offset: float = param(0.05, 'Largest |z_d - z_p|', 'm', 0.0, 0.2)
    force_gate: float = param(0.0, 'The admittance gain is scaled by max(0, 1 - |d| / gate) '
                              'with d the estimated external force per unit mass (0: off)',
                              'm/s^2', 0.0, 100.0)
    cop_gain: float = param(0.0, 'Foot damping (CoP) control: rotation rate of a single-'
                            'support foot\'s sole target per metre of error between its '
                            'measured CoP and the desired ZMP in its sole (0 disables)',
                            'rad/(s m)', 0.0, 1000.0)
    cop_leak_time_constant: float = param(0.5, 'Time constant returning the foot rotation '
                                          'to zero', 's', 0.01, 100.0, positive=True)
    cop_max_angle: float = param(0.1, 'Largest foot roll or pitch of the CoP control', 'rad',
                                 0.0, 0.5)
    sag_time_constant: float = param(0.3, 'Time constant of the servo-sag estimate b_hat (0 '
                                     'disables the compensation)', 's', 0.0, 100.0)

    @classmethod
    def from_sensors(cls, sensors, **changes) -> 'StabilizerParams':
        """
        Return the stabilizer for a sensor model (``physics.sensors.SensorParams``).

        With a sensing or actuation delay the CoM admittance is 0.5 / s instead of 3 / s: its
        loop relies on the ZMP's fast response to the CoM acceleration, and 10 + 10 ms of
        delay turn it into a 10-20 Hz oscillation (docs/physics.md, "NAO's sensors"). With
        NAO's sensors (not ideal) the foot damping is on, ``cop_gain`` 3 rad/(s m): on the
        campaign's 200 episodes 176 walk against 165 without (docs/physics.md, "The
        campaign").
        """
        base = cls()
        if sensors.sensing_delay > 0.0 or sensors.actuation_delay > 0.0:
            base = base.replace(com_admittance=0.5)
        if not sensors.is_ideal:
            base = base.replace(cop_gain=3.0)
        return base.replace(**changes) if changes else base


@dataclass
class StabilizerOutput:
    """CoM offset (2,) to add to the plan, desired ZMP (2,), DCM error (2,)."""

    offset: np.ndarray
    zmp_desired: np.ndarray
    dcm_error: np.ndarray


class DcmStabilizer:
    """
    DCM feedback + CoM admittance + servo-sag compensation (see the module docstring).

    :param params: :class:`StabilizerParams`.
    :param com_height: c_z [m].
    :param gravity: g [m/s^2].
    """

    def __init__(self, params: StabilizerParams, com_height: float, gravity: float):
        params.validate()
        self.params = params
        self.omega = math.sqrt(gravity / com_height)
        self.offset = np.zeros(2)
        self.sag = np.zeros(2)

    def update(self, dt: float, plan: tuple, state: np.ndarray,
               zmp: np.ndarray | None, force: np.ndarray | None = None) -> StabilizerOutput:
        """
        One control period.

        :param dt: Period [s].
        :param plan: (c_p, c'_p, c''_p), each (2,), the plan at this time.
        :param state: (3, 2) estimated CoM state.
        :param zmp: (2,) measured ZMP, or None.
        :param force: (2,) estimated external force per unit mass d (for ``force_gate``).
        :return: :class:`StabilizerOutput`.
        """
        p, w = self.params, self.omega
        # On Python floats per axis: the same IEEE operations in the same order as on the
        # (2,) arrays (test_fast_paths checks them against the array formulas)
        (c0, c1), (v0, v1), (a0, a1) = (_xy(plan[0]), _xy(plan[1]), _xy(plan[2]))
        (s0, s1), (d0, d1) = state[0].tolist(), state[1].tolist()
        w2 = w ** 2
        z_p = (c0 - a0 / w2, c1 - a1 / w2)
        xi_err = ((s0 + d0 / w) - (c0 + v0 / w), (s1 + d1 / w) - (c1 + v1 / w))
        if p.dcm_gain > 0.0:
            k = 1.0 + p.dcm_gain / w
            dz0, dz1 = k * xi_err[0], k * xi_err[1]
        else:
            dz0 = dz1 = 0.0
        norm = math.sqrt(dz0 * dz0 + dz1 * dz1)     # the 2-norm, as np.linalg.norm computes it
        if norm > p.max_zmp_offset:
            k = p.max_zmp_offset / norm
            dz0, dz1 = dz0 * k, dz1 * k
        z_d = (z_p[0] + dz0, z_p[1] + dz1)
        o0, o1 = self.offset.tolist()
        tau = p.leak_time_constant
        r0, r1 = -o0 / tau, -o1 / tau
        gain = p.com_admittance
        if p.force_gate > 0.0 and force is not None:
            gain *= max(0.0, 1.0 - float(np.linalg.norm(force)) / p.force_gate)
        if zmp is not None and gain > 0.0:
            m0, m1 = _xy(zmp)
            r0, r1 = r0 + gain * (m0 - z_d[0]), r1 + gain * (m1 - z_d[1])
        o0, o1 = o0 + dt * r0, o1 + dt * r1
        norm = math.sqrt(o0 * o0 + o1 * o1)
        if norm > p.max_offset:
            k = p.max_offset / norm
            o0, o1 = o0 * k, o1 * k
        self.offset = np.array([o0, o1])
        return StabilizerOutput(np.array([o0, o1]), np.array(z_d), np.array(xi_err))

    def update_sag(self, dt: float, com_commanded: np.ndarray, com_measured: np.ndarray):
        """Filter b_hat towards c_ik - c_kin (2,); return b_hat (zeros when disabled)."""
        tau = self.params.sag_time_constant
        if tau > 0.0:
            self.sag += min(dt / tau, 1.0) * ((com_commanded[:2] - com_measured[:2]) - self.sag)
        return self.sag.copy()


def _xy(v) -> list:
    """Return the first two entries of a vector as Python floats."""
    return (v.tolist() if isinstance(v, np.ndarray) else [float(x) for x in v])[:2]


#: the box around both feet's FSR cells in the sole frame [m], x rounded to the mm: x from the
#: heel cells to the toe cells, y between the outer cells (physics.sensors.FSR_POSITIONS)
SOLE_BOX = ((-0.03, 0.07), (-0.0299, 0.0299))


class FootDamping:
    """
    CoP control of a foot in single support (foot damping control, Kajita et al., IROS 2010).

    A position-controlled ankle cannot command a torque; the sole target is rotated instead,
    by a roll phi and a pitch theta per foot that integrate the error between the foot's
    measured CoP p (sole frame, from its cells) and the desired CoP p_d (the stabilizer's
    desired ZMP in the sole frame, clipped to the cells' box :data:`SOLE_BOX`):

        phi'   =  K (p_y - p_d,y) - phi / tau,      theta' = -K (p_x - p_d,x) - theta / tau,

    |phi|, |theta| <= ``cop_max_angle``. A CoP too far to +y (a foot on an edge along its
    outer side) rolls the sole so that its -y side goes down and takes the load; a CoP too far
    forward lifts the toe. Feet not in single support only leak; a foot not loaded restarts
    from zero.
    """

    def __init__(self, params: StabilizerParams):
        self.params = params
        self.angles = {'left': np.zeros(2), 'right': np.zeros(2)}     # (roll, pitch)

    def update(self, dt: float, zmp_desired: np.ndarray | None, soles: dict, cops: dict,
               loaded: dict) -> dict:
        """
        One period; return side -> (roll, pitch) [rad] to apply to the sole target.

        :param soles: side -> estimated sole pose (pin.SE3, world).
        :param cops: side -> measured CoP (2,) in the sole frame.
        :param loaded: side -> bool, the foot carries load.
        """
        p = self.params
        single = [s for s in ('left', 'right') if loaded[s]]
        tau, gain, amax = p.cop_leak_time_constant, p.cop_gain, p.cop_max_angle
        (x_lo, x_hi), (y_lo, y_hi) = SOLE_BOX
        out = {}
        for side in ('left', 'right'):
            a = self.angles[side]
            if not loaded[side]:
                a[:] = 0.0
                out[side] = a.copy()
                continue
            # on Python floats: the same IEEE operations as on the (2,) arrays
            a0, a1 = a.tolist()
            r0, r1 = -a0 / tau, -a1 / tau
            if len(single) == 1 and zmp_desired is not None and gain > 0.0:
                R, t = soles[side].rotation, soles[side].translation
                # '@', not '.dot': on this strided 2x2 block they differ in the last bits
                d0, d1 = (R[:2, :2].T @ (np.asarray(zmp_desired, dtype=float) - t[:2])).tolist()
                d0, d1 = min(max(d0, x_lo), x_hi), min(max(d1, y_lo), y_hi)
                p0, p1 = _xy(cops[side])
                e0, e1 = p0 - d0, p1 - d1
                r0, r1 = r0 + gain * e1, r1 + gain * -e0
            a0, a1 = a0 + dt * r0, a1 + dt * r1
            a[0], a[1] = min(max(a0, -amax), amax), min(max(a1, -amax), amax)   # np.clip
            out[side] = a.copy()
        return out


def rotate_sole(pose, roll: float, pitch: float):
    """Return the sole pose rotated about its own y (pitch) then x (roll) axes, same origin."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return pin.SE3(pose.rotation.dot(Ry).dot(Rx), pose.translation.copy())
