<mujoco model="hand_with_include">
  <compiler angle="degree"/>
  <default>
    <default class="finger"><joint range="-10 90"/></default>
  </default>
  <worldbody>
    <body name="palm" pos="0 0 0.2">
      <joint name="WRJ1" axis="1 0 0" range="-40 28"/>
      <include file="include/finger.xml"/>
    </body>
  </worldbody>
</mujoco>
