<mujoco><worldbody><body name="b"><joint name="j" axis="0 0 1" range="-1 1"/><body name="c"><joint name="k" axis="0 0 1" range="-1 1"/><site name="tip" pos="0 0 0.02"/></body></body></worldbody>
<tendon><fixed name="t"><joint joint="" coef="1"/><joint joint="k" coef="1"/></fixed></tendon></mujoco>
