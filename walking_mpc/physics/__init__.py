"""
NAO in physics: a MuJoCo plant, state estimation from its sensors, a stabilizer, closed loop.

``mujoco`` is imported only in this subpackage (``model`` and ``plant``). No ROS here.
"""
