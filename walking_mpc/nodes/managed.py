# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
A managed (lifecycle) node that is built by its configure transition and ticks while active.

The ROS 2 managed-node state machine (``rclpy.lifecycle``, the services
``<node>/change_state``, ``<node>/get_state`` ...) around one tick timer:

* configure: :meth:`ManagedNode.configure` reads and validates the parameters and builds the
  core, its inputs and the tick timer (created stopped); an error refuses the transition
  (FAILURE, the node stays unconfigured) and is logged with its reason;
* activate: the lifecycle publishers are enabled and the timer started;
* deactivate: the timer is stopped, the publishers disabled (no output), then
  :meth:`ManagedNode.deactivated` (the generator restarts from the robot at rest);
* cleanup: the timer is destroyed, then :meth:`ManagedNode.unconfigure` drops what configure
  built; shutdown does deactivate and cleanup from any state.

:meth:`ManagedNode.autostart` (the ``autostart`` parameter) configures and activates at
construction, raising the configure error, so that a plain ``ros2 run`` behaves as before.
"""
from __future__ import annotations

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.timer import Timer

SUCCESS = TransitionCallbackReturn.SUCCESS


class ManagedNode(LifecycleNode):
    """Lifecycle node: configure builds, activate ticks, deactivate stops (module docstring)."""

    def __init__(self, node_name: str, **kwargs):
        """Create the node, unconfigured; ``kwargs`` go to ``rclpy.node.Node``."""
        super().__init__(node_name, **kwargs)
        #: Why the last configure failed (None: it did not).
        self.failure: Exception | None = None
        self.tick_timer: Timer | None = None
        #: Whether the node is active (its tick runs and publishes).
        self.active = False

    @property
    def lifecycle_state(self) -> str:
        """The label of the current state (``unconfigured``, ``inactive``, ``active`` ...)."""
        return self._state_machine.current_state[1]

    def autostart(self, parameter: str = 'autostart') -> None:
        """
        Configure and activate now if the (declared) bool ``parameter`` is true.

        :raises Exception: The error that made the configure transition fail.
        """
        if not self.get_parameter(parameter).value:
            return
        if self.trigger_configure() != SUCCESS:
            raise self.failure
        self.trigger_activate()

    # ------------------------------------------------------------------ hooks
    def configure(self) -> Timer:
        """Build the core from the parameters; return the tick timer, created stopped."""
        raise NotImplementedError

    def deactivated(self, reason: str) -> None:
        """Run once the node stopped ticking (deactivate or shutdown), its publishers enabled."""

    def unconfigure(self) -> None:
        """Drop what :meth:`configure` built (its timer is already destroyed)."""

    # ------------------------------------------------------------------ transitions
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build (:meth:`configure`); an error refuses the transition with its reason."""
        try:
            self.tick_timer = self.configure()
        except Exception as exc:    # noqa: B902 -- refused with the reason, nothing kept
            self.failure = exc
            self.get_logger().error(f'configure failed: {type(exc).__name__}: {exc}')
            return TransitionCallbackReturn.FAILURE
        return super().on_configure(state)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Enable the lifecycle publishers and start ticking."""
        result = super().on_activate(state)
        self.active = True
        self.tick_timer.reset()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop ticking and disable the lifecycle publishers."""
        self._halt('deactivated')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the timer and what configure built."""
        self._release()
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop and release, from whatever state."""
        if self.tick_timer is not None:
            self._halt('shut down')
            self._release()
        return super().on_shutdown(state)

    def _halt(self, reason: str) -> None:
        was_active, self.active = self.active, False
        self.tick_timer.cancel()
        if was_active:
            self.deactivated(reason)

    def _release(self) -> None:
        self.destroy_timer(self.tick_timer)
        self.tick_timer = None
        self.unconfigure()
