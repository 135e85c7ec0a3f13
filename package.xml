<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>swarm_topo_ros</name>
  <version>0.1.0</version>
  <description>
    Emulated biobot (cyborg cockroach) swarm that maps an unknown environment
    topologically from encounter events alone: biobot nodes, a base station
    publishing Betti barcodes, a tau_exit switching controller, rosbag2 recording.
  </description>
  <maintainer email="dev@swarm-topo.invalid">swarm_topo_ros developers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>rcl_interfaces</depend>
  <depend>rosgraph_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>swarm_topo_msgs</depend>
  <depend>python3-numpy</depend>
  <depend>python3-scipy</depend>
  <depend>python3-shapely</depend>
  <depend>python3-matplotlib</depend>
  <depend>python3-yaml</depend>
  <!-- gudhi and rosbags have no rosdep keys: `pip install gudhi rosbags` (README) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
