<mujoco><worldbody><body name="b" pos="inf 0 0"><joint name="j" axis="0 0 1" range="-1 1"/><site name="tip" pos="0 0 0.02"/></body></worldbody></mujoco>
