<!-- flat_slippery: like flat, an open floor 40 m x 40 m, but the floor is a low-friction surface
     (mu = 0.3, like polished tiles or ice). The floor geom has priority 3, above the tyres'
     priority 1, so MuJoCo takes this geom's contact parameters (friction, condim and also
     solref/solimp) for the tyre contacts instead of the tyre's. The car's casters have
     priority 4 and stay frictionless.
     Geom group 1 is reserved for the car (the lidar ignores it).
     The car starts at the origin (0, 0) facing +x. -->
<mujoco model="flat_slippery">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.88 0.92" rgb2="0.74 0.78 0.84" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="40 40" reflectance="0.3"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="floor"
          priority="3" condim="3" friction="0.3 0.005 0.0001"/>
  </worldbody>
</mujoco>
