<?xml version="1.0"?>
<!-- A TurtleBot3-Burger-like car written for carbench (dimensions of that class of robot; not
     copied from any robot's files). Frames as the field uses them: base_footprint on the floor,
     base_link above the drive axle centre, wheel joints wheel_left_joint / wheel_right_joint,
     lidar base_scan, IMU imu_link. The chassis collision is a COLLADA mesh in millimetres, Z up
     (meshes/burger_like_base.dae), which carbench converts with assimp. Gazebo tags as a Gazebo
     user writes them: mu1/mu2/kp/kd per wheel link and a diff-drive plugin. -->
<robot name="turtlebot3_burger_like">
  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.010" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.032 0 0.080" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.00273" ixy="0" ixz="0" iyy="0.00273" iyz="0" izz="0.00268"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://carbench_models/meshes/burger_like_base.dae" scale="1 1 1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://carbench_models/meshes/burger_like_base.dae" scale="1 1 1"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.080 0.023" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_left_link">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="8.98e-6" ixy="0" ixz="0" iyy="8.98e-6" iyz="0" izz="1.63e-5"/>
    </inertial>
    <collision>
      <geometry><cylinder radius="0.033" length="0.018"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.080 0.023" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="8.98e-6" ixy="0" ixz="0" iyy="8.98e-6" iyz="0" izz="1.63e-5"/>
    </inertial>
    <collision>
      <geometry><cylinder radius="0.033" length="0.018"/></geometry>
    </collision>
  </link>

  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.081 0 0" rpy="0 0 0"/>
  </joint>
  <link name="caster_back_link">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="2e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin xyz="-0.032 0 0.068" rpy="0 0 0"/>
  </joint>
  <link name="imu_link"/>

  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_scan"/>
    <origin xyz="-0.032 0 0.172" rpy="0 0 0"/>
  </joint>
  <link name="base_scan">
    <inertial>
      <mass value="0.114"/>
      <inertia ixx="4.5e-5" ixy="0" ixz="0" iyy="4.5e-5" iyz="0" izz="7e-5"/>
    </inertial>
    <collision>
      <origin xyz="0.015 0 -0.0065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0355" length="0.030"/></geometry>
    </collision>
  </link>

  <gazebo reference="wheel_left_link">
    <mu1>1.0</mu1>
    <mu2>0.9</mu2>
    <kp>5000.0</kp>
    <kd>60.0</kd>
    <minDepth>0.001</minDepth>
    <maxVel>0.1</maxVel>
  </gazebo>
  <gazebo reference="wheel_right_link">
    <mu1>1.0</mu1>
    <mu2>0.9</mu2>
    <kp>5000.0</kp>
    <kd>60.0</kd>
    <minDepth>0.001</minDepth>
    <maxVel>0.1</maxVel>
  </gazebo>
  <gazebo reference="caster_back_link">
    <mu1>0.0</mu1>
    <mu2>0.0</mu2>
  </gazebo>
  <gazebo>
    <plugin name="diff_drive" filename="libgazebo_ros_diff_drive.so">
      <leftJoint>wheel_left_joint</leftJoint>
      <rightJoint>wheel_right_joint</rightJoint>
      <wheelSeparation>0.160</wheelSeparation>
      <wheelDiameter>0.066</wheelDiameter>
      <wheelTorque>1.0</wheelTorque>
      <commandTopic>cmd_vel</commandTopic>
      <odometryFrame>odom</odometryFrame>
      <robotBaseFrame>base_footprint</robotBaseFrame>
    </plugin>
  </gazebo>
</robot>
