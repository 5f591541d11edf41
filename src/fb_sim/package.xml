<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fb_sim</name>
  <version>0.1.0</version>
  <description>fb simulator: the maze arena and tasks, the Khepera-like rover with IR and light sensors, the batched engine, and the simulator node.</description>
  <maintainer email="fb@example.org">fb developers</maintainer>
  <license>Apache-2.0</license>

  <!-- the workspace's own packages -->
  <depend>fb_msgs</depend>
  <depend>fb_common</depend>
  <depend>fb_controller</depend>

  <!-- ROS 2 packages -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <!-- Python packages (rosdep keys); numba brings llvmlite, which fb_sim.fast uses too -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
