<mujoco><default><joint damping="0.1"/></default><default/><worldbody><body name="b"><joint name="j" axis="0 0 1" range="-1 1"/><site name="tip" pos="0 0 0.02"/></body></worldbody></mujoco>
