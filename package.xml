<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>walking_mpc</name>
  <version>0.1.0</version>
  <description>
    Walking pattern generator for humanoids (NAO first): linear MPC with the ZMP as decision
    variable, simply bounded QP for fixed feet, and online foot repositioning with l2, l2+l1 and
    l2+l-inf penalties (Dimitrov, Paolillo, Wieber, ICRA 2011), plus a Pinocchio whole-body IK.
  </description>
  <maintainer email="walking-mpc@example.com">walking_mpc developers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- the NAO's interfaces (ros-sports); without them `walking-mpc interfaces build` builds
       the same types from interfaces/ into the user cache -->
  <exec_depend>nao_lola_sensor_msgs</exec_depend>
  <exec_depend>nao_lola_command_msgs</exec_depend>
  <exec_depend>biped_interfaces</exec_depend>
  <!-- /tf of nao_estimator's walking odometry (optional: without it only the odom topic) -->
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>proxsuite</exec_depend>
  <exec_depend>example-robot-data</exec_depend>
  <!-- daqp (the default QP solver), rosbags (bag_recorder, plot) and mujoco (mujoco_simulator,
       walking-mpc physics) have no rosdep key: install them from PyPI before rosdep,
       `python3 -m pip install -c constraints.txt daqp rosbags mujoco` (README, colcon). -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
