<mujoco>
  <body name="mf_proximal" pos="0.011 0 0.099" childclass="finger">
    <joint name="MFJ3" axis="1 0 0" range="-15 90"/>
    <body name="mf_middle" pos="0 0 0.045">
      <joint name="MFJ2" axis="1 0 0" range="0 90"/>
      <body name="mf_distal" pos="0 0 0.025">
        <joint name="MFJ1" axis="1 0 0" range="0 90"/>
        <site name="mftip" pos="0 0 0.026"/>
      </body>
    </body>
  </body>
</mujoco>
