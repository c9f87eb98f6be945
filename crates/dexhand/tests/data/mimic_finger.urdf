<?xml version="1.0"?>
<!-- A finger on a continuous base whose two last joints mimic its first in a chain
     (j2 = 0.5 j1 + 0.1, j3 = 2 j2 - 0.05); links 50, 40 and 30 mm along z, joints about y.
     Shared by the CLI and Python tests of mimic and continuous joints. -->
<robot name="finger">
  <link name="base"/><link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="tip"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="l0"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.6" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.04"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="2" offset="-0.05"/></joint>
  <joint name="end" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.03"/></joint>
</robot>
