<?xml version="1.0"?>
<!-- no_collision.urdf: config/rig/x500.urdf with nothing but massless frames (not x500: no part at all) (tests/test_vehicle_urdf.c) -->
<robot name="ghost">
  <link name="base_link"/>
  <link name="arm_0"/>
  <joint name="j" type="fixed"><parent link="base_link"/><child link="arm_0"/></joint>
</robot>
