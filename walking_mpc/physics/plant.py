# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The MuJoCo plant: servo targets in, simulated sensors and ground truth out.

Configurations are exchanged in Pinocchio's convention (:mod:`walking_mpc.ik.model`): q (nq,)
= (torso position (3,), quaternion x y z w, joint angles in the Pinocchio model's order).
MuJoCo's quaternion is w x y z and its joint order is the URDF's; :class:`JointMap` converts.

Sensors (:class:`Sensors`), what a NAO has:

- joint encoders: every joint angle [rad] (Pinocchio order);
- inertial unit in the torso: orientation quaternion (x y z w) of the torso in the world,
  angular velocity [rad/s] and specific force [m/s^2] in the IMU frame;
- foot pressure (FSR): per foot the total normal force f_n [N] and the centre of pressure
  (2,) [m] in the sole frame, p = sum_i f_i r_i / sum_i f_i over the contact points i of that
  foot with the floor (ideal FSRs: the force-weighted mean of the contact points; NAO
  computes the same from its four cells).

Ground truth (for the evaluation only, never for the controller): CoM, torso tilt, sole
poses, total contact CoP, joint torques. A fall is a torso tilt above ``fall_tilt`` or a
torso origin below ``fall_height``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .model import FOOT_BODIES, MIMIC_SLAVE, PlantParams, ROOT_JOINT, build_model
from .model_error import ModelError


_XYZ = np.arange(3)      # the contact-frame force components read from efc_force
_NO_SENSORS = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


@dataclass
class FootPressure:
    """FSR reading of one foot: normal force [N], CoP (2,) [m] in the sole frame."""

    force: float
    cop: np.ndarray


@dataclass
class Sensors:
    """One sample of the simulated sensors (see the module docstring)."""

    time: float
    encoders: np.ndarray        # (n_joints,) [rad], Pinocchio order
    imu_quat: np.ndarray        # (4,) x y z w, torso in world
    gyro: np.ndarray            # (3,) [rad/s], IMU frame
    accelerometer: np.ndarray   # (3,) [m/s^2], IMU frame
    feet: dict                  # side -> FootPressure
    cells: dict | None = None   # side -> (4,) FSR cell forces [N] (sensors.SensorModel)


class JointMap:
    """Index maps between Pinocchio joint order (``names``) and the MuJoCo model."""

    def __init__(self, model: mujoco.MjModel, names: list[str]):
        """:param names: Joint names in Pinocchio order (actuated, 1 DoF each)."""
        self.names = list(names)
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        if min(jid) < 0:
            raise KeyError(f'joints missing in MuJoCo: {[n for n, j in zip(names, jid) if j < 0]}')
        self.qpos = np.array([model.jnt_qposadr[j] for j in jid])
        self.dof = np.array([model.jnt_dofadr[j] for j in jid])
        self.sensor = np.array([model.sensor_adr[mujoco.mj_name2id(
            model, mujoco.mjtObj.mjOBJ_SENSOR, 'enc_' + n)] for n in names])
        act = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
        self.actuated = np.array([a >= 0 for a in act])
        self.actuator = np.array([a for a in act if a >= 0])

    def to_mujoco(self, q: np.ndarray, qpos: np.ndarray) -> None:
        """Write a Pinocchio configuration ``q`` into ``qpos`` (in place)."""
        qpos[:3] = q[:3]
        qpos[3:7] = (q[6], q[3], q[4], q[5])
        qpos[self.qpos] = q[7:]

    def to_pinocchio(self, qpos: np.ndarray) -> np.ndarray:
        """Return the Pinocchio configuration of ``qpos``."""
        q = np.empty(7 + len(self.names))
        q[:3] = qpos[:3]
        q[3:7] = (qpos[4], qpos[5], qpos[6], qpos[3])
        q[7:] = qpos[self.qpos]
        return q


class MujocoPlant:
    """
    NAO in MuJoCo with position servos.

    :param joint_names: Joint names in the controller's (Pinocchio) order.
    :param params: :class:`PlantParams`.
    :param model_error: Model error of this episode (MuJoCo only); default none.
    """

    def __init__(self, joint_names: list[str], params: PlantParams | None = None,
                 model_error: ModelError | None = None):
        self.params = params or PlantParams()
        self.model_error = model_error or ModelError.none()
        self.model = build_model(self.params, model_error=self.model_error)
        self.data = mujoco.MjData(self.model)
        self.map = JointMap(self.model, joint_names)
        m = self.model
        self._floor = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)
                       for n in ('floor', 'floor_step')} - {-1}
        self._torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, 'torso')
        self._foot_body = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)
                           for s, b in FOOT_BODIES.items()}
        self._sole_site = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s[0] + '_sole')
                           for s in FOOT_BODIES}
        adr = {n: m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)]
               for n in ('imu_quat', 'imu_gyro', 'imu_acc')}
        self._imu = adr
        self._imu_index = (adr['imu_quat'] + np.array([1, 2, 3, 0]),
                           slice(adr['imu_gyro'], adr['imu_gyro'] + 3),
                           slice(adr['imu_acc'], adr['imu_acc'] + 3))
        self.effort = np.array(m.actuator_forcerange[:, 1])
        self.mass = float(np.sum(m.body_mass))
        self._force6 = np.zeros(6)
        self.fallen = False
        self.fall_time = None
        self.max_applied_ratio = 0.0     # largest |tau| / effort applied so far (clamped)
        # Views into MjData (its buffers live as long as it), read on every substep.
        self._ctrl = self.data.ctrl
        self._act_force = self.data.actuator_force
        self._torso_R = self.data.xmat[self._torso]
        self._torso_p = self.data.xpos[self._torso]
        self._push = self.data.xfrc_applied[self._torso, :3]
        self._contacts = None            # floor contacts of the current state (cached)
        self._step_buffers = {}          # substeps per step() -> ramp fractions, buffers
        self._servo_views = (m.actuator_gainprm[:, 0], m.actuator_biasprm[:, 1],
                             m.actuator_biasprm[:, 2], self.data.ctrl,
                             self.data.actuator_length, self.data.actuator_velocity)
        self._side_index = {s: i for i, s in enumerate(FOOT_BODIES)}
        geom_side = np.full(m.ngeom, -1)        # geom -> index of its foot, or -1
        for s, body in self._foot_body.items():
            geom_side[m.geom_bodyid == body] = self._side_index[s]
        self._geom_side = geom_side.tolist()
        self._sole_frames = {s: (self.data.site_xmat[i].reshape(3, 3), self.data.site_xpos[i])
                             for s, i in self._sole_site.items()}     # views
        self._no_contact = np.zeros((0, 3))
        self._elliptic = m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC     # as built
        self._no_contact.flags.writeable = False
        self._no_contacts = {s: (self._no_contact, self._no_contact) for s in (*FOOT_BODIES, None)}

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def reset(self, q: np.ndarray) -> None:
        """Place the robot at the Pinocchio configuration ``q``, at rest, servos holding it."""
        mujoco.mj_resetData(self.model, self.data)
        self.map.to_mujoco(np.asarray(q, dtype=float), self.data.qpos)
        self.set_targets(q[7:])
        mujoco.mj_forward(self.model, self.data)
        self._contacts = None
        self.fallen = False
        self.fall_time = None
        self.max_applied_ratio = 0.0

    def set_targets(self, joints: np.ndarray) -> None:
        """Servo targets (n_joints,) [rad] in Pinocchio order (the mimic slave is ignored)."""
        self.data.ctrl[self.map.actuator] = np.asarray(joints, dtype=float)[self.map.actuated]

    def set_push(self, force: np.ndarray) -> None:
        """External force (3,) [N] on the torso at its centre of mass, world frame."""
        self._push[:] = force

    def step(self, duration: float, targets_end: np.ndarray | None = None) -> None:
        """
        Integrate ``duration`` [s]; the servo targets ramp linearly to ``targets_end``.

        The ramp (ctrl of substep i = start + (end - start) i / n) is one (n, nu) array; per
        MuJoCo substep only the ctrl row is written and the applied torques, the torso's
        vertical axis, height and the time are copied into buffers; the largest applied
        ratio and the fall check (the first substep with a tilt above ``fall_tilt`` or the
        torso below ``fall_height``, as :meth:`check_fall`) are evaluated on the buffers
        afterwards. MuJoCo evaluates the sensors (``sensordata``, what :meth:`sensors` reads)
        on the last substep only: they do not act on the dynamics, and their values after
        the call are the same as with sensors on every substep.

        :param targets_end: Joint targets (Pinocchio order) at the end; None holds them.
        """
        m, d = self.model, self.data
        opt = m.opt
        h = opt.timestep
        n = max(1, int(round(duration / h)))
        bufs = self._step_buffers.get(n)
        if bufs is None:        # per substep count: the ramp fractions i / n and buffers
            bufs = ((np.arange(1, n + 1) / n)[:, None], np.empty((n, m.nu)), np.empty(n),
                    np.empty(n))
            self._step_buffers[n] = bufs
        frac, forces, zz, height = bufs
        ramp = None
        if targets_end is not None:
            start = d.ctrl.copy()
            end = start.copy()
            end[self.map.actuator] = np.asarray(targets_end, dtype=float)[self.map.actuated]
            ramp = start + (end - start) * frac
        ctrl, force, R, p = self._ctrl, self._act_force, self._torso_R, self._torso_p
        step = mujoco.mj_step
        flags = opt.disableflags
        t0 = d.time
        try:
            if n > 1:       # the sensors are read after the last substep only
                opt.disableflags = flags | _NO_SENSORS
            for i in range(n):
                if i == n - 1:
                    opt.disableflags = flags
                if ramp is not None:
                    ctrl[:] = ramp[i]
                step(m, d)
                forces[i] = force
                zz[i] = R[8]
                height[i] = p[2]
        finally:
            opt.disableflags = flags
        self._contacts = None
        np.abs(forces, out=forces)
        forces /= self.effort
        self.max_applied_ratio = max(self.max_applied_ratio, float(forces.max()))
        fp = self.params
        # Exact check only when a substep may have fallen (1e-9 covers the rounding of cos).
        if not self.fallen and (zz.min() <= math.cos(fp.fall_tilt) + 1e-9
                                or height.min() < fp.fall_height):
            tilt = np.arccos(np.clip(zz, -1.0, 1.0))
            down = (tilt > fp.fall_tilt) | (height < fp.fall_height)
            if down.any():
                self.fallen = True
                t = t0
                for _ in range(int(np.argmax(down)) + 1):
                    t += h              # MuJoCo's time after that substep (time += h)
                self.fall_time = float(t)

    # ------------------------------------------------------------ sensors
    def sensors(self) -> Sensors:
        """Return one sample of every simulated sensor (module docstring: what is read)."""
        sd, (quat, gyro, acc) = self.data.sensordata, self._imu_index
        # copies (the quaternion reordered w x y z -> x y z w by a fancy index)
        return Sensors(float(self.data.time), sd[self.map.sensor], sd[quat], sd[gyro].copy(),
                       sd[acc].copy(), {s: self._foot_pressure(s) for s in FOOT_BODIES})

    def contact_points(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """
        Floor contacts of a foot: positions (k, 3) and forces on the foot (k, 3), world.

        Read from MuJoCo once per state (after each :meth:`step` or :meth:`reset`) for both
        feet and kept: the arrays are read-only.
        """
        if self._contacts is None:
            self._contacts = self._floor_contacts()
        return self._contacts[side]

    def _floor_contacts(self) -> dict:
        """
        Every foot-floor contact of the current state, both feet in one vectorised pass.

        The contact force in the contact frame is what ``mj_contactForce`` returns; for an
        elliptic cone (the model's) that is efc_force[efc_address:efc_address + 3], read
        here for all contacts at once (any other case, e.g. a contact without constraint
        rows, goes through ``mj_contactForce``). Its world value is frame^T f. Contacts keep
        MuJoCo's order per foot; key None holds both feet (left, then right).
        """
        d = self.data
        if d.ncon == 0:
            return self._no_contacts
        con = d.contact
        floor, geom_side = self._floor, self._geom_side
        rows = ([], [])                 # contact indices per foot (side index)
        sign = ([], [])                 # +1: the floor is geom1 (force on geom2 = the foot)
        for i, (a, b) in enumerate(con.geom.tolist()):
            if a in floor:              # the floor and its step (model error) geoms
                k, sg = geom_side[b], 1.0
            elif b in floor:
                k, sg = geom_side[a], -1.0
            else:
                continue
            if k >= 0:
                rows[k].append(i)
                sign[k].append(sg)
        n0 = len(rows[0])
        index = rows[0] + rows[1]
        if not index:
            return self._no_contacts
        adr_all, dim_all = con.efc_address.tolist(), con.dim.tolist()
        adr = [adr_all[i] for i in index]
        if self._elliptic and min(adr) >= 0 and min(dim_all[i] for i in index) >= 3:
            local = d.efc_force[[a + k for a in adr for k in (0, 1, 2)]].reshape(-1, 3)
        else:
            local = np.zeros((len(index), 3))
            for j, i in enumerate(index):
                mujoco.mj_contactForce(self.model, d, i, self._force6)
                local[j] = self._force6[:3]
        local *= np.array(sign[0] + sign[1])[:, None]
        # frame^T f per contact (a (1, 3) x (3, 3) product each: the same bits as .T @ f)
        force = np.matmul(local[:, None, :], con.frame[index].reshape(-1, 3, 3))[:, 0]
        pos = con.pos[index]
        pos.flags.writeable = False
        force.flags.writeable = False
        first, second = FOOT_BODIES         # side index 0, then 1
        return {first: (pos[:n0], force[:n0]), second: (pos[n0:], force[n0:]),
                None: (pos, force)}

    def _foot_pressure(self, side: str) -> FootPressure:
        pos, force = self.contact_points(side)
        fn = force[:, 2]
        total = float(fn.sum())
        if total <= 1e-9:
            return FootPressure(0.0, np.zeros(2))
        p = fn.dot(pos) / total
        R, origin = self._sole_frames[side]
        local = R.T.dot(p - origin)
        return FootPressure(total, local[:2])

    # ------------------------------------------------------------ ground truth
    def com(self) -> np.ndarray:
        """Ground-truth centre of mass (3,) [m]."""
        return self.data.subtree_com[0].copy()

    def cop(self) -> np.ndarray | None:
        """Ground-truth centre of pressure (2,) of all foot contacts, or None in the air."""
        if self._contacts is None:
            self._contacts = self._floor_contacts()
        pos, force = self._contacts[None]       # both feet, left then right
        total = float(force[:, 2].sum())
        if total <= 1e-9:
            return None
        return force[:, 2].dot(pos[:, :2]) / total

    def sole_position(self, side: str) -> np.ndarray:
        """Ground-truth sole position (3,) (a copy)."""
        return self.data.site_xpos[self._sole_site[side]].copy()

    def sole_pose(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Ground-truth sole position (3,) and rotation (3, 3)."""
        s = self._sole_site[side]
        return self.data.site_xpos[s].copy(), self.data.site_xmat[s].reshape(3, 3).copy()

    def tilt(self) -> float:
        """Angle [rad] between the torso z axis and the vertical."""
        return float(np.arccos(min(max(float(self._torso_R[8]), -1.0), 1.0)))

    def check_fall(self) -> bool:
        """Tell whether the torso tilts beyond ``fall_tilt`` or is below ``fall_height``."""
        return (self.tilt() > self.params.fall_tilt
                or self.data.xpos[self._torso][2] < self.params.fall_height)

    def torque_ratio(self) -> float:
        """
        Largest |tau*| / effort over the servos, tau* = kp (q* - q) - kv q' before the clamp.

        Above 1 the servo saturates (MuJoCo applies the clamped torque).
        """
        gain, b1, b2, ctrl, q, qd = self._servo_views
        demand = gain * ctrl + b1 * q + b2 * qd
        return float((np.abs(demand) / self.effort).max())

    def configuration(self) -> np.ndarray:
        """Ground-truth Pinocchio configuration."""
        return self.map.to_pinocchio(self.data.qpos)


__all__ = ['MujocoPlant', 'Sensors', 'FootPressure', 'JointMap', 'MIMIC_SLAVE', 'ROOT_JOINT']
