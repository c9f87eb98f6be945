<mujoco model="small_hand">
  <!-- degrees, nested default classes, childclass, frames, every orientation form, a tendon
       coupling and an equality coupling -->
  <compiler angle="degree" eulerseq="xyz" autolimits="true"/>
  <default>
    <joint damping="0.05"/>
    <default class="finger">
      <joint type="hinge" range="-10 90"/>
      <site size="0.002"/>
      <default class="distal">
        <joint range="0 80"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="forearm" pos="0 0 0">
      <body name="palm" pos="0 -0.01 0.21" quat="1 0 0 0">
        <joint name="WRJ1" axis="1 0 0" range="-40 28"/>
        <site name="grasp_site" pos="0 -0.03 0.06"/>
        <frame pos="0.033 0 0" euler="0 0 5">
          <body name="ff_proximal" pos="0 0 0.095" childclass="finger">
            <joint name="FFJ3" axis="1 0 0"/>
            <body name="ff_middle" pos="0 0 0.045" axisangle="0 0 1 3">
              <joint name="FFJ2" axis="1 0 0" range="0 90"/>
              <body name="ff_distal" pos="0 0 0.025" xyaxes="1 0 0 0 1 0">
                <joint name="FFJ1" class="distal" axis="1 0 0"/>
                <site name="fftip" pos="0 0 0.026"/>
              </body>
            </body>
          </body>
        </frame>
        <body name="th_base" pos="0.034 -0.009 0.029" zaxis="0.7 0 0.7">
          <joint name="THJ5" axis="0 0 -1" range="-60 60"/>
          <body name="th_proximal" pos="0 0 0.038" euler="10 -5 70">
            <joint name="THJ4" axis="0.6 0 0.8" range="0 70"/>
            <joint name="THJ_slide" type="slide" axis="0 0 1" range="0 0.01" pos="0 0 0.01"/>
            <site name="thtip" pos="0 0 0.0275"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="FFT0"><joint joint="FFJ1" coef="1"/><joint joint="FFJ2" coef="1"/></fixed>
  </tendon>
  <equality>
    <joint joint1="THJ4" joint2="THJ5" polycoef="0 0.5 0 0 0"/>
  </equality>
</mujoco>
