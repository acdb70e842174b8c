<!-- flat: an open floor, 40 m x 40 m. Geom group 1 is reserved for the car (the lidar ignores it). -->
<mujoco model="flat">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="40 40" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="floor"/>
  </worldbody>
</mujoco>
