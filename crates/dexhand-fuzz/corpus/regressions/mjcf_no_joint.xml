<mujoco><worldbody><body name="b"><site name="tip" pos="0 0 0.02"/></body></worldbody></mujoco>
