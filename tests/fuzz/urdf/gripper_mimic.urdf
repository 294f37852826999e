<?xml version="1.0"?>
<robot name="g"><link name="a"/><link name="b"/><link name="f"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="finger" type="revolute"><parent link="a"/><child link="f"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="0" effort="1"/><mimic joint="j"/></joint>
  <joint name="float" type="floating"><parent link="b"/><child link="c"/></joint><link name="c"/>
</robot>
