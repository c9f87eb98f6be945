<robot name="r"><link name="base"/><link name="tip"/>
<joint name="j" type="fixed"><parent link="base"/><child link="tip"/><origin xyz="0 0 0.05"/></joint>
</robot>
