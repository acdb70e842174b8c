<!-- track_hall: a walled rectangular hall, 12 m x 10 m (inner wall faces at x = -3 and x = 9,
     y = -5 and y = 5; walls 0.1 m thick, 0.5 m tall). Geom group 1 is reserved for the car
     (the lidar ignores it); everything here is group 0.

     The car starts at the origin (0, 0) facing +x.
     Room for the standard track: 3 m straight to (3, 0), a 90-degree left arc of radius 2 m
     about (3, 2) ending at (5, 2) heading +y, then a 1 m sine section up to y = 3 (x stays
     within about 5 +- 0.3). Track extents x in [0, 5.3], y in [0, 3]: >= 3.7 m from the walls.
     Room for a figure eight of two 1.5 m radius loops about (0, 1.5) and (0, -1.5):
     x in [-1.5, 1.5], y in [-3, 3]: >= 1.5 m from the walls.
     Eight pillars stand along the walls (none within 0.8 m of either course) so that a 2D
     lidar sees features other than four straight walls; the hall interior is otherwise empty. -->
<mujoco model="track_hall">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="13 11" reflectance="0.05"/>
    <material name="wall" rgba="0.85 0.83 0.78 1"/>
    <material name="pillar" rgba="0.55 0.57 0.62 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="3 0 10" dir="0 0 -1" directional="true"/>
    <!-- plane collisions are infinite; size only sets the drawn extent (13 m x 11 m) -->
    <geom name="floor" type="plane" pos="3 0 0" size="6.5 5.5 0.1" material="floor"/>

    <!-- outer walls: inner faces x = -3, x = 9, y = -5, y = 5 -->
    <geom name="wall_south" type="box" pos="3 -5.05 0.25" size="6.1 0.05 0.25" material="wall"/>
    <geom name="wall_north" type="box" pos="3 5.05 0.25" size="6.1 0.05 0.25" material="wall"/>
    <geom name="wall_west" type="box" pos="-3.05 0 0.25" size="0.05 5.1 0.25" material="wall"/>
    <geom name="wall_east" type="box" pos="9.05 0 0.25" size="0.05 5.1 0.25" material="wall"/>

    <!-- pillars near the walls (asymmetric on purpose) -->
    <geom name="pillar_nw" type="box" pos="-2.7 4.2 0.4" size="0.15 0.15 0.4" material="pillar"/>
    <geom name="pillar_n1" type="cylinder" pos="1.5 4.6 0.4" size="0.15 0.4" material="pillar"/>
    <geom name="pillar_n2" type="box" pos="4.0 4.75 0.4" size="0.3 0.15 0.4" material="pillar"/>
    <geom name="pillar_ne" type="cylinder" pos="8.55 3.5 0.4" size="0.2 0.4" material="pillar"/>
    <geom name="pillar_e" type="box" pos="8.75 -1.0 0.4" size="0.15 0.25 0.4" material="pillar"/>
    <geom name="pillar_se" type="cylinder" pos="6.0 -4.6 0.4" size="0.15 0.4" material="pillar"/>
    <geom name="pillar_s" type="box" pos="2.5 -4.75 0.4" size="0.4 0.15 0.4" material="pillar"/>
    <geom name="pillar_sw" type="cylinder" pos="-2.65 -3.2 0.4" size="0.2 0.4" material="pillar"/>
  </worldbody>
</mujoco>
