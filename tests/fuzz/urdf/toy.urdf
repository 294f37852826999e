<robot name="toy">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="l1"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="j1" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 2 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="2" velocity="3" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0 0 1"/>
    <axis xyz="0 0 2"/><limit lower="0" upper="0.5" velocity="0.1" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l3"/><child link="tip"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/></joint>
</robot>
