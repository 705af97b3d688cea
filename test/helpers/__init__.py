# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Helpers shared by the tests (not collected: no ``test_`` modules here).

- :mod:`helpers.core`: constants read from the core's defaults (``G``, ``C_Z``); no ROS.
- :mod:`helpers.package`: the package's modules and import graph, from the sources.
- :mod:`helpers.process`: subprocess environments and starters for the executables.
- :mod:`helpers.ros`: bounded spinning, simulated time, publisher captures, the generator
  built as in production, and message builders. ROS is imported inside the functions, so core
  tests that import this package never import ``rclpy``.
"""
