<?xml version="1.0"?>
<!-- two fingers on a palm with a wrist: revolute, continuous, prismatic and fixed joints, a mimic -->
<robot name="two_fingers">
  <link name="forearm"/>
  <link name="palm">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.3"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><geometry><box size="0.08 0.02 0.09"/></geometry></visual>
  </link>
  <link name="imu"/>
  <link name="ff_proximal"/>
  <link name="ff_middle"/>
  <link name="ff_distal"/>
  <link name="fftip"/>
  <link name="th_base"/>
  <link name="th_proximal"/>
  <link name="th_slider"/>
  <link name="thtip"/>
  <joint name="WRJ1" type="revolute">
    <parent link="forearm"/><child link="palm"/>
    <origin xyz="0 -0.01 0.21" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.69" upper="0.49" effort="10" velocity="2"/>
  </joint>
  <joint name="palm_to_imu" type="fixed">
    <parent link="palm"/><child link="imu"/><origin xyz="0.01 0 0.02"/>
  </joint>
  <joint name="FFJ3" type="revolute">
    <parent link="palm"/><child link="ff_proximal"/>
    <origin xyz="0.033 0 0.095" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="1.57" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ2" type="revolute">
    <parent link="ff_proximal"/><child link="ff_middle"/>
    <origin xyz="0 0 0.045"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ1" type="revolute">
    <parent link="ff_middle"/><child link="ff_distal"/>
    <origin xyz="0 0 0.025"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="2" velocity="2"/>
    <mimic joint="FFJ2" multiplier="0.8" offset="0.0"/>
  </joint>
  <joint name="ff_tip" type="fixed">
    <parent link="ff_distal"/><child link="fftip"/><origin xyz="0 0 0.026"/>
  </joint>
  <joint name="THJ5" type="continuous">
    <parent link="palm"/><child link="th_base"/>
    <origin xyz="0.034 -0.009 0.029" rpy="0 0.785398 0"/><axis xyz="0 0 -1"/>
  </joint>
  <joint name="THJ4" type="revolute">
    <parent link="th_base"/><child link="th_proximal"/>
    <origin xyz="0 0 0.038" rpy="0.2 -0.1 1.2"/><axis xyz="0.6 0 0.8"/>
    <limit lower="0" upper="1.22" effort="2" velocity="2"/>
  </joint>
  <joint name="THJ_slide" type="prismatic">
    <parent link="th_proximal"/><child link="th_slider"/>
    <origin xyz="0 0 0.032"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.01" effort="2" velocity="0.1"/>
  </joint>
  <joint name="th_tip" type="fixed">
    <parent link="th_slider"/><child link="thtip"/><origin xyz="0 0 0.0275"/>
  </joint>
</robot>
