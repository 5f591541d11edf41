<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fb_system_tests</name>
  <version>0.1.0</version>
  <description>System tests of fb across packages and processes: real nodes over DDS, real MCAP files, real signals.</description>
  <maintainer email="fb@example.org">fb developers</maintainer>
  <license>Apache-2.0</license>

  <!-- the workspace's own packages -->
  <depend>fb_msgs</depend>
  <depend>fb_common</depend>
  <depend>fb_controller</depend>
  <depend>fb_sim</depend>
  <depend>fb_evolution</depend>

  <!-- ROS 2 packages -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>

  <!-- Python packages (rosdep keys) -->
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>ament_index_python</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <!-- on a full ROS 2 install only (not on PyPI): test_replay checks /tf plays where it is -->
  <test_depend>tf2_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>mcap-ros2-support</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
