# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The generator's policies without ROS (:mod:`walking_mpc.generator`).

Each expectation is computed here, apart from the code under test: the capture point
c + c' / omega written out, the timeout from the times fed, the level from the rule of the
module docstring, the feet from the rest state of the timeline.
"""
import math

import numpy as np
import pytest

from walking_mpc.footsteps import load_plan
from walking_mpc.generator import Generator
from walking_mpc.generator_params import GeneratorParams, SAFETY_PARAMETERS, split_values
from walking_mpc.params import find_config, WalkingConfig
from walking_mpc.plausibility import PlanLimits
from walking_mpc.verdicts import CommandStatus, Level, Source, TickKind

NS = 1_000_000_000
T_NS = 100_000_000
T0 = 5 * NS


def _generator(wait=False, plan=None, limits=None, **params):
    config = WalkingConfig()
    values = dict(GeneratorParams().to_dict(), wait_for_estimate=wait, **params)
    return Generator(config, GeneratorParams.from_dict(values), limits=limits, plan=plan,
                     safety_values={k: v for k, v in split_values(values)[0].items()
                                    if k in SAFETY_PARAMETERS})


def _ticks(gen, n, start=T0):
    """Run n ticks on the grid from ``start``, each with the estimate predicted; the last Tick."""
    for i in range(n):
        t = start + i * T_NS
        c = (gen.mpc.rest_state() if gen.clock.epoch_ns is None else
             gen.mpc.state_at((t - gen.clock.epoch_ns) * 1e-9))
        gen.add_com(t, c[:2])
        out = gen.tick(t)
        assert gen.state.kind is Source.ESTIMATE, gen.state
    return out


def _com(position, velocity=(0.0, 0.0)):
    return np.array([position, velocity], dtype=float)


def test_waits_for_an_estimate_and_a_follower_then_runs_open_loop():
    gen = _generator(wait=True)
    assert gen.tick(T0).kind is TickKind.WAITING
    assert gen.diagnosis(T0, gen.tick(T0)).level is Level.WARN
    gen.add_com(T0, _com(gen.mpc.rest_state()[0]))
    assert gen.tick(T0, followed=False).kind is TickKind.WAITING    # nobody follows yet
    out = gen.tick(T0 + T_NS)
    assert out.kind is TickKind.PLAN and out.t_ns == T0 + T_NS and gen.clock.epoch_ns == out.t_ns
    assert gen.state.kind is Source.ESTIMATE
    out = gen.tick(T0 + 2 * T_NS)                   # no new estimate: open loop, noticed
    assert gen.state.kind is Source.NO_NEW_ESTIMATE and gen.open_loop_ticks == 1
    d = gen.diagnosis(T0 + 2 * T_NS, out)
    assert d.level is Level.WARN and 'open_loop' in d.message
    assert d.values['state'] == gen.state.reason and d.values['open_loop_ticks'] == 1


def test_an_estimate_at_the_sample_is_the_plans_first_state():
    gen = _generator()
    _ticks(gen, 3)
    t = T0 + 3 * T_NS
    c = gen.mpc.state_at((t - gen.clock.epoch_ns) * 1e-9)
    gen.add_com(t, c[:2] + np.array([[0.002, -0.001], [0.0, 0.0]]))    # within the gate
    out = gen.tick(t)
    assert gen.state.kind is Source.ESTIMATE
    np.testing.assert_allclose(out.result.plan.com[0][0], c[0] + (0.002, -0.001), atol=1e-12)
    assert gen.diagnosis(t, out).level is Level.OK


def test_the_first_estimate_far_from_the_feet_puts_them_under_its_capture_point():
    gen = _generator()
    cfg = gen.config
    c, v = np.array([0.4, 0.1]), np.array([0.05, -0.02])
    gen.add_com(T0, _com(c, v))
    out = gen.tick(T0)
    assert gen.state.kind is Source.REINITIALISED and gen.reinitialisations == 1
    xi = c + v / math.sqrt(cfg.lipm.gravity / cfg.lipm.com_height)      # capture point
    np.testing.assert_allclose(gen.mpc.rest_state()[0], xi, atol=1e-12)
    feet = [s.actual[:2] for s in gen.mpc.timeline.steps[-2:]]
    assert abs(np.hypot(*(feet[0] - feet[1])) - cfg.gait.step_width) < 1e-12
    assert gen.diagnosis(T0, out).level is Level.OK       # not after a restart: no WARN


def test_a_rejected_estimate_runs_open_loop_and_warns():
    gen = _generator()
    _ticks(gen, 3)
    t = T0 + 3 * T_NS
    predicted = gen.mpc.state_at((t - gen.clock.epoch_ns) * 1e-9)
    p = gen.estimator.params
    off = 2.0 * p.innovation_reject_ratio * p.innovation_position     # beyond the gate
    gen.add_com(t, predicted[:2] + np.array([[off, 0.0], [0.0, 0.0]]))
    out = gen.tick(t)
    assert gen.state.kind is Source.REJECTED and gen.estimator.rejected == 1
    np.testing.assert_allclose(out.result.plan.com[0], predicted, atol=1e-12)
    d = gen.diagnosis(t, out)
    assert d.level is Level.WARN and gen.state.reason in d.message
    assert any(e.key == 'rejected' and e.level is Level.WARN for e in gen.take_events())


def test_a_velocity_goal_older_than_the_timeout_stops_the_walk():
    gen = _generator(cmd_vel_timeout=0.5)
    gen.command_velocity((0.1, 0.0, 0.0), T0)
    assert gen.command.kind is CommandStatus.FRESH
    assert gen.plan_refusal(T0 + 4 * T_NS) is not None      # the live stream wins
    out = _ticks(gen, 6)                     # last tick 0.5 s after the goal: not older
    assert gen.command.kind is CommandStatus.FRESH and np.any(gen.mpc.velocity_goal)
    assert gen.diagnosis(T0 + 5 * T_NS, out).level is Level.OK
    out = gen.tick(T0 + 6 * T_NS)            # 0.6 s > 0.5 s
    assert gen.command.kind is CommandStatus.TIMEOUT
    assert not np.any(gen.mpc.velocity_goal)
    d = gen.diagnosis(T0 + 6 * T_NS, out)
    assert d.level is Level.WARN and 'cmd_vel timeout' in d.message
    assert gen.plan_refusal(T0 + 6 * T_NS) is None


def test_a_restart_waits_for_an_estimate_at_rest_and_reinitialises_there():
    gen = _generator()
    _ticks(gen, 3)
    gen.restart('the plant reported a safe stop')
    t = T0 + 3 * T_NS
    out = gen.tick(t)
    assert out.kind is TickKind.RESTARTING and out.result is None
    d = gen.diagnosis(t, out)
    assert d.level is Level.WARN and 'the plant reported a safe stop' in d.message
    gen.add_com(t + T_NS, _com((0.2, 0.01), (0.3, 0.0)))      # still moving: wait
    assert gen.tick(t + T_NS).kind is TickKind.RESTARTING
    assert gen.state.kind is Source.WAITING_AT_REST
    gen.add_com(t + 2 * T_NS, _com((0.2, 0.01)))              # at rest
    out = gen.tick(t + 2 * T_NS)
    assert out.kind is TickKind.PLAN and gen.state.kind is Source.RESTARTED
    assert gen.reinitialisations == 1
    np.testing.assert_allclose(gen.mpc.rest_state()[0], (0.2, 0.01), atol=1e-12)
    np.testing.assert_allclose(out.result.plan.com[0][0], (0.2, 0.01), atol=1e-12)
    d = gen.diagnosis(t + 2 * T_NS, out)
    assert d.level is Level.WARN and 're-initialised: the plant reported' in d.message


def test_a_time_jump_restarts_and_asks_the_caller_to_forget_its_stamps():
    gen = _generator()
    _ticks(gen, 3)
    out = gen.tick(T0 + 3 * T_NS + 2 * NS)      # 2 s later > time_jump 1 s
    assert out.time_jump and out.kind is TickKind.RESTARTING and gen.time_jumps == 1
    assert not gen.tick(T0 + 3 * T_NS + 2 * NS + T_NS).time_jump


def test_an_implausible_plan_is_replaced_and_held_until_a_new_plan():
    config = WalkingConfig()
    plan = load_plan(find_config('plans/forward.yaml', 'plan_file'), config.gait)
    gen = _generator(plan=plan, limits=PlanLimits(max_com_velocity=0.01))
    outs = [gen.tick(T0 + i * T_NS) for i in range(12)]
    # the walk's own CoM speed, checked here: the first plan faster than 0.01 m/s is refused
    assert gen.implausible_plans >= 1 and gen.holding
    out = outs[-1]
    assert out.publish_plan                 # the stand-still plan itself is plausible
    np.testing.assert_allclose(out.result.plan.com[:, 1], 0.0, atol=1e-12)    # at rest
    d = gen.diagnosis(T0 + 11 * T_NS, out)
    assert d.level is Level.ERROR and 'implausible plan' in d.message
    gen.set_plan(plan)
    assert gen.holding == ''


def test_a_safety_parameter_changed_at_runtime_keeps_a_warning_until_restored():
    gen = _generator()
    out = _ticks(gen, 1)
    assert gen.diagnosis(T0, out).level is Level.OK
    gen.check({'cmd_vel_timeout': 0.2}, {}, {})
    gen.update({'cmd_vel_timeout': 0.2})
    assert gen.commands.timeout == 0.2 and gen.params.cmd_vel_timeout == 0.2
    d = gen.diagnosis(T0, out)
    assert d.level is Level.WARN and 'cmd_vel_timeout 0.5 -> 0.2' in d.message
    assert d.values['safety.cmd_vel_timeout'] == 0.2
    assert [e.level for e in gen.take_events()] == [Level.WARN]
    gen.update({'cmd_vel_timeout': 0.5})
    assert gen.diagnosis(T0, out).level is Level.OK


def test_a_refused_parameter_changes_nothing():
    from walking_mpc.exceptions import ConfigError
    gen = _generator()
    with pytest.raises(ConfigError):
        gen.check({'notice_hold': -1.0}, {}, {})
    with pytest.raises(ConfigError):
        gen.check({}, {'innovation_position': -1.0}, {})
    assert gen.params == GeneratorParams.from_dict(
        dict(GeneratorParams().to_dict(), wait_for_estimate=False))


def test_split_values_routes_each_parameter_to_its_owner():
    own, gate, limits, flat = split_values({'state_timeout': 0.2, 'estimator.reinit_distance': 1.0,
                                            'plausibility.horizon': 0.2, 'mpc.horizon_steps': 16})
    assert (own, gate, limits, flat) == ({'state_timeout': 0.2}, {'reinit_distance': 1.0},
                                         {'horizon': 0.2}, {'mpc.horizon_steps': 16})
