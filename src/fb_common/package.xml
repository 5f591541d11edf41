<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fb_common</name>
  <version>0.1.0</version>
  <description>fb common: what every fb package shares: validated configuration, atomic files, a private ROS domain per run, units, differential-drive and ROS message conversions, and node parameters.</description>
  <maintainer email="fb@example.org">fb developers</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS 2 packages (message conversions and the node-parameter helpers) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>

  <!-- Python packages (rosdep keys) -->
  <exec_depend>python3-numpy</exec_depend>
  <!-- detmath: the elementary functions, compiled -->
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
