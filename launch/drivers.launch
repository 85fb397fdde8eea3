<!-- The robot's hardware drivers alone: STM32 chassis (cmd_vel -> wheels, odom + odom->base_link)
     and RPLIDAR A1 (scan), plus the static base_link -> laser transform of the laser mount. -->
<launch>
  <arg name="base_port" default="/dev/ttyACM0" doc="serial port of the STM32 chassis board"/>
  <arg name="base_baud" default="115200" doc="baud rate of the STM32 link"/>
  <arg name="lidar_port" default="/dev/ttyUSB0" doc="serial port of the RPLIDAR A1"/>
  <arg name="lidar_baud" default="115200" doc="baud rate of the RPLIDAR A1 (A1: 115200)"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="laser_frame" default="laser"/>
  <arg name="track_width" default="0.42" doc="[m] wheel separation B (eq. 1)"/>
  <arg name="max_wheel_speed" default="1.0" doc="[m/s] wheel speed limit"/>
  <arg name="cmd_timeout" default="0.5" doc="[s] stale cmd_vel stops the wheels"/>
  <arg name="publish_odom_tf" default="true" doc="false when another node publishes odom->base_link"/>
  <arg name="laser_inverted" default="false" doc="true when the A1 is mounted upside down"/>
  <!-- laser mount in base_link: x y z [m] yaw pitch roll [rad] -->
  <arg name="laser_x" default="0.0"/>
  <arg name="laser_y" default="0.0"/>
  <arg name="laser_z" default="0.25"/>
  <arg name="laser_yaw" default="0.0"/>

  <node clear_params="true" pkg="orchard_plugins" type="stm32_base_node" name="stm32_base" output="screen">
    <param name="port" value="$(arg base_port)"/>
    <param name="baud" value="$(arg base_baud)"/>
    <param name="track_width" value="$(arg track_width)"/>
    <param name="max_wheel_speed" value="$(arg max_wheel_speed)"/>
    <param name="cmd_timeout" value="$(arg cmd_timeout)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="publish_tf" value="$(arg publish_odom_tf)"/>
  </node>

  <node clear_params="true" pkg="orchard_plugins" type="rplidar_a1_node" name="rplidar" output="screen">
    <param name="serial_port" value="$(arg lidar_port)"/>
    <param name="serial_baudrate" value="$(arg lidar_baud)"/>
    <param name="frame_id" value="$(arg laser_frame)"/>
    <param name="inverted" value="$(arg laser_inverted)"/>
    <param name="angle_compensate" value="true"/>
  </node>

  <node pkg="tf2_ros" type="static_transform_publisher" name="base_to_laser"
        args="$(arg laser_x) $(arg laser_y) $(arg laser_z) $(arg laser_yaw) 0 0 $(arg base_frame) $(arg laser_frame)"/>
</launch>
