<!-- box_room: a small closed room for lidar geometry tests. Geom group 1 is reserved for the car
     (the lidar ignores it).
     Exactly four walls (0.1 m thick, 0.5 m tall, standing outside the faces below) and a floor
     plane named floor; nothing else. Inner wall faces (tests rely on these exactly):
       x = -2.0 (west), x = +3.0 (east), y = -1.5 (south), y = +2.5 (north)
     i.e. a 5.0 m x 4.0 m rectangle. The west and east walls span y -1.6 .. 2.6 and close the
     corners; the south and north walls span x -2.0 .. 3.0.
     The car starts at the origin (0, 0) facing +x (base_link there; the lidar site is 0.03 m
     ahead of base_link, 0.12 m above the floor). -->
<mujoco model="box_room">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="6 5" reflectance="0.05"/>
    <material name="wall" rgba="0.86 0.84 0.8 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0.5 0.5 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0.5 0.5 0" size="3 2.5 0.1" material="floor"/>
    <geom name="wall_west" type="box" pos="-2.05 0.5 0.25" size="0.05 2.1 0.25" material="wall"/>
    <geom name="wall_east" type="box" pos="3.05 0.5 0.25" size="0.05 2.1 0.25" material="wall"/>
    <geom name="wall_south" type="box" pos="0.5 -1.55 0.25" size="2.5 0.05 0.25" material="wall"/>
    <geom name="wall_north" type="box" pos="0.5 2.55 0.25" size="2.5 0.05 0.25" material="wall"/>
  </worldbody>
</mujoco>
