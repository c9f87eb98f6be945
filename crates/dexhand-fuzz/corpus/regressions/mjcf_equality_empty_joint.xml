<mujoco><worldbody><body name="b"><joint name="j" axis="0 0 1" range="-1 1"/><site name="tip" pos="0 0 0.02"/></body></worldbody>
<equality><joint joint1="j" joint2=""/></equality></mujoco>
