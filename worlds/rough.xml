<!-- rough: cobblestone terrain for vibration tests. Geom group 1 is reserved for the car (the
     lidar ignores it); everything here is group 0.

     A 10 m x 10 m height field (x, y in [-5, 5]) centred on the origin. Its zero-elevation
     surface is at z = 0; carbench fills the hfield named "cobblestone" with generated stones
     (world.terrain_seed, terrain_stone_size_m) and sets its height (terrain_amplitude_m, default
     0.005 m), so the stones rise from z = 0 up to the amplitude. Loaded on its own the hfield
     is all zeros, i.e. flat at z = 0. Grid: 501 x 501 samples = 0.02 m spacing, so a 6 cm
     stone is a dome of about 3 x 3 samples.
     The geom is named floor_cobblestone so that world.floor_mu applies to it, too.
     A plane "floor" 2 mm below z = 0 lies under it (so wheels on the stones never touch both)
     and continues outside; low border walls (0.3 m tall,
     0.1 m thick) have inner faces at x = +-6 and y = +-6, so a 1 m flat margin surrounds the stones.
     The car starts at the origin (0, 0) facing +x, on the cobblestones. -->
<mujoco model="rough">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="13 13" reflectance="0.05"/>
    <material name="stone" rgba="0.55 0.52 0.48 1"/>
    <material name="wall" rgba="0.86 0.84 0.8 1"/>
    <hfield name="cobblestone" nrow="501" ncol="501" size="5 5 0.005 0.02"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <!-- plane collisions are infinite; size only sets the drawn extent (13 m x 13 m) -->
    <geom name="floor" type="plane" size="6.5 6.5 0.1" pos="0 0 -0.002" material="floor"/>
    <geom name="floor_cobblestone" type="hfield" hfield="cobblestone" pos="0 0 0" material="stone"/>

    <!-- border walls: inner faces x = -6, x = 6, y = -6, y = 6 -->
    <geom name="wall_south" type="box" pos="0 -6.05 0.15" size="6.1 0.05 0.15" material="wall"/>
    <geom name="wall_north" type="box" pos="0 6.05 0.15" size="6.1 0.05 0.15" material="wall"/>
    <geom name="wall_west" type="box" pos="-6.05 0 0.15" size="0.05 6.1 0.15" material="wall"/>
    <geom name="wall_east" type="box" pos="6.05 0 0.15" size="0.05 6.1 0.15" material="wall"/>
  </worldbody>
</mujoco>
