# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The managed (lifecycle) ``walking_pattern_generator`` (issue 24), in-process, closed loop.

``autostart:=false``: the node waits unconfigured; configure builds the core (nothing is
published, nothing ticks), activate walks, deactivate stops every output and the plant (the
LIPM simulator, a consumer with its safe stop) comes to a stand, activate again walks from the
robot at rest, cleanup drops the core. Transitions go through the node's lifecycle services
(``change_state``, ``get_state``) and through the rclpy API. Time is a :class:`SimClock`:
nothing depends on the CPU load.
"""
import numpy as np
import pytest

from helpers.ros import make_generator, SimClock, spin_until


def _call(executor, client, request):
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(request)
    assert spin_until(executor, future.done, 10.0)
    return future.result()


class Lifecycle:
    """The generator's lifecycle services, called from a probe node."""

    def __init__(self, probe, executor, name='walking_pattern_generator'):
        from lifecycle_msgs.srv import ChangeState, GetState
        self.executor = executor
        self._change = probe.create_client(ChangeState, f'/{name}/change_state')
        self._get = probe.create_client(GetState, f'/{name}/get_state')

    def change(self, label: str) -> bool:
        from lifecycle_msgs.srv import ChangeState
        request = ChangeState.Request()
        request.transition.label = label
        return _call(self.executor, self._change, request).success

    def state(self) -> str:
        from lifecycle_msgs.srv import GetState
        return _call(self.executor, self._get, GetState.Request()).current_state.label


@pytest.mark.slow
def test_transitions_start_and_stop_the_outputs_and_deactivate_brings_a_stand(
        ros_context, executor):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist
    from helpers.ros import twist
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.nodes.simulator import LipmSimulator

    sim_time = Parameter('use_sim_time', value=True)
    gen = make_generator(ros_context, [Parameter('autostart', value=False),
                                       Parameter('wait_for_estimate', value=True), sim_time],
                         plan='plans/forward.yaml')
    sim = LipmSimulator(context=ros_context, parameter_overrides=[
        Parameter('substeps', value=1), Parameter('plan_timeout', value=0.5), sim_time])
    probe = Node('probe', context=ros_context)
    plans, states = [], []
    probe.create_subscription(MultiDOFJointTrajectory, 'com_trajectory', plans.append, 50)
    probe.create_subscription(Odometry, 'com_state', states.append, 50)
    diags = []
    probe.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 50)
    for n in (gen, sim, probe):
        executor.add_node(n)
    life = Lifecycle(probe, executor)
    clock = SimClock(ros_context, executor, [gen, sim])
    try:
        assert life.state() == 'unconfigured' and gen.core is None
        assert life.change('configure') and life.state() == 'inactive'
        assert gen.core is not None and gen.mpc.tick == 0
        x0 = sim.state.copy()
        clock.advance(1.0)
        assert plans == [] and gen.mpc.tick == 0          # inactive: no tick, no output
        np.testing.assert_allclose(sim.state, x0, atol=1e-12)

        assert gen.trigger_activate() == TransitionCallbackReturn.SUCCESS
        assert life.state() == 'active'
        clock.advance(3.0)
        assert len(plans) >= 25 and gen.mpc.tick >= 25
        walked = sim.state.copy()
        assert walked[0, 0] - x0[0, 0] > 0.05 and np.hypot(*walked[1]) > 0.02

        assert life.change('deactivate') and life.state() == 'inactive'
        assert spin_until(executor, lambda: any(   # the last word: why nothing follows
            st.message == 'deactivated: no output until activated' and ord(st.level) == 1
            for d in diags for st in d.status), 5.0)
        n_plans, tick, n_diags = len(plans), gen.mpc.tick, len(diags)
        clock.advance(3.0)
        assert len(plans) == n_plans and gen.mpc.tick == tick     # no output, no tick
        assert not [d for d in diags[n_diags:] if d.status[0].name.startswith(
            'walking_pattern_generator')]
        # the plant's own safe stop (plan_timeout 0.5 s) stood it up: at rest, standing
        assert not sim.fallen and np.hypot(*sim.state[1]) < 0.01, sim.state
        rest = sim.state.copy()
        clock.advance(0.5)
        assert np.hypot(*(sim.state[0] - rest[0])) < 0.005

        # activate again: the generator restarts standing where the robot stands, and a
        # velocity goal walks it again
        assert life.change('activate')
        clock.advance(1.0)
        assert len(plans) > n_plans + 5 and not sim.fallen
        first = plans[n_plans].points[0].transforms[0].translation
        assert np.hypot(first.x - rest[0, 0], first.y - rest[0, 1]) < 0.01   # from the stand
        cmd_vel = probe.create_publisher(Twist, 'cmd_vel', 10)
        clock.advance(3.0, predicate=lambda: cmd_vel.publish(twist(0.1)))
        assert not sim.fallen and sim.state[0, 0] - rest[0, 0] > 0.05

        assert life.change('deactivate') and life.change('cleanup')
        assert life.state() == 'unconfigured' and gen.core is None
        assert life.change('configure') and gen.mpc.tick == 0      # built again, fresh
    finally:
        clock.close()
        for n in (gen, sim, probe):
            executor.remove_node(n)
            n.destroy_node()


def test_configure_refuses_bad_parameters_with_the_reason(ros_context):
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter
    from walking_mpc.exceptions import ConfigError

    bad = Parameter('plan_file', value='plans/no_such_plan.yaml')
    gen = make_generator(ros_context, [Parameter('autostart', value=False), bad])
    try:
        assert gen.trigger_configure() == TransitionCallbackReturn.FAILURE
        assert gen.core is None and isinstance(gen.failure, ConfigError)
        assert gen.lifecycle_state == 'unconfigured'
    finally:
        gen.destroy_node()
    with pytest.raises(ConfigError, match='no_such_plan'):     # autostart: as a plain node
        make_generator(ros_context, [bad])


def test_autostart_is_the_plain_node(ros_context):
    from helpers.ros import capture, tick
    gen = make_generator(ros_context, plan='plans/forward.yaml')
    try:
        assert gen.lifecycle_state == 'active' and gen.active
        caps = capture(gen)
        tick(gen, 3)
        assert caps['com_trajectory'].count == 1     # a direct tick publishes (the first)
        gen.trigger_deactivate()
        tick(gen, 3)
        assert caps['com_trajectory'].count == 1     # inactive: a tick does nothing
    finally:
        gen.destroy_node()
