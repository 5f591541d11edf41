<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fb_controller</name>
  <version>0.1.0</version>
  <description>fb controller: the genome codec, the batched neural network of the paper, wheel-speed/Twist conversion, and the controller and monitor nodes.</description>
  <maintainer email="fb@example.org">fb developers</maintainer>
  <license>Apache-2.0</license>

  <!-- the workspace's own packages -->
  <depend>fb_msgs</depend>
  <depend>fb_common</depend>

  <!-- ROS 2 packages -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>

  <!-- Python packages (rosdep keys) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
