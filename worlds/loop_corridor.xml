<!-- loop_corridor: a closed ring corridor for loop-closure tests. Geom group 1 is reserved for
     the car (the lidar ignores it); everything here is group 0. Walls 0.1 m thick, 0.5 m tall.

     Centre line: the rectangle x in [-2, 8], y in [0, 6] (10 m x 6 m, 32 m around).
     Corridor 1.5 m wide: outer walls' inner faces at x = -2.75, x = 8.75, y = -0.75, y = 6.75
     (outside 11.5 m x 7.5 m); the central block (island) has faces at x = -1.25, x = 7.25,
     y = 0.75, y = 5.25.
     The car starts at the origin (0, 0) on the centre line of the bottom leg, facing +x
     (driving the ring counter-clockwise); x in [-1.25, 1.9] around it is free of features.

     Features, all different so that places look different to a 2D lidar (free width stays
     >= 1.1 m everywhere, narrowest at the barrel; nothing is on the centre line):
       bottom leg (y = 0):  niche in the outer wall x 2.0..3.0 (0.5 m deep); box pillar on the
                            island face at x = 5.0 (0.25 m); crate on the outer wall at x = 6.6 (0.3 m)
       bottom-right corner: round column on the island corner (7.25, 0.75), r = 0.25
       right leg (x = 8):   half-embedded column in the outer wall at y = 1.6 (r = 0.15); box on the
                            island face at y = 2.8 (0.3 m); wide niche in the outer wall y 3.8..5.0
                            (0.6 m deep)
       top leg (y = 6):     two box pillars on the outer wall at x = 6.0 and 4.8 (0.3 m); a barrel
                            at (2.4, 6.5), r = 0.15; niche in the island face x 0.5..1.3 (0.4 m deep)
       top-left corner:     diagonal wall cutting off the outer corner
       left leg (x = -2):   wall stub from the outer wall at y = 4.0 (0.35 m); column on the island
                            face at y = 3.2 (r = 0.2); narrow niche in the outer wall y 1.5..2.1
                            (0.4 m deep) -->
<mujoco model="loop_corridor">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="13 9" reflectance="0.05"/>
    <material name="wall" rgba="0.86 0.84 0.8 1"/>
    <material name="island" rgba="0.78 0.8 0.84 1"/>
    <material name="feature" rgba="0.55 0.4 0.3 1"/>
    <material name="column" rgba="0.5 0.52 0.58 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="3 3 10" dir="0 0 -1" directional="true"/>
    <!-- plane collisions are infinite; size only sets the drawn extent (13 m x 9 m) -->
    <geom name="floor" type="plane" pos="3 3 0" size="6.5 4.5 0.1" material="floor"/>

    <!-- outer wall, bottom (inner face y = -0.75) with a niche x 2.0..3.0, 0.5 m deep -->
    <geom name="outer_s_a" type="box" pos="-0.425 -0.8 0.25" size="2.425 0.05 0.25" material="wall"/>
    <geom name="outer_s_b" type="box" pos="5.925 -0.8 0.25" size="2.925 0.05 0.25" material="wall"/>
    <geom name="niche_s_back" type="box" pos="2.5 -1.3 0.25" size="0.6 0.05 0.25" material="wall"/>
    <geom name="niche_s_w" type="box" pos="1.95 -1.05 0.25" size="0.05 0.3 0.25" material="wall"/>
    <geom name="niche_s_e" type="box" pos="3.05 -1.05 0.25" size="0.05 0.3 0.25" material="wall"/>
    <!-- outer wall, right (inner face x = 8.75) with a niche y 3.8..5.0, 0.6 m deep -->
    <geom name="outer_e_a" type="box" pos="8.8 1.475 0.25" size="0.05 2.325 0.25" material="wall"/>
    <geom name="outer_e_b" type="box" pos="8.8 5.925 0.25" size="0.05 0.925 0.25" material="wall"/>
    <geom name="niche_e_back" type="box" pos="9.4 4.4 0.25" size="0.05 0.7 0.25" material="wall"/>
    <geom name="niche_e_s" type="box" pos="9.1 3.75 0.25" size="0.35 0.05 0.25" material="wall"/>
    <geom name="niche_e_n" type="box" pos="9.1 5.05 0.25" size="0.35 0.05 0.25" material="wall"/>
    <!-- outer wall, top (inner face y = 6.75) -->
    <geom name="outer_n" type="box" pos="3.0 6.8 0.25" size="5.85 0.05 0.25" material="wall"/>
    <!-- outer wall, left (inner face x = -2.75) with a niche y 1.5..2.1, 0.4 m deep -->
    <geom name="outer_w_a" type="box" pos="-2.8 0.325 0.25" size="0.05 1.175 0.25" material="wall"/>
    <geom name="outer_w_b" type="box" pos="-2.8 4.475 0.25" size="0.05 2.375 0.25" material="wall"/>
    <geom name="niche_w_back" type="box" pos="-3.2 1.8 0.25" size="0.05 0.4 0.25" material="wall"/>
    <geom name="niche_w_s" type="box" pos="-3.0 1.45 0.25" size="0.25 0.05 0.25" material="wall"/>
    <geom name="niche_w_n" type="box" pos="-3.0 2.15 0.25" size="0.25 0.05 0.25" material="wall"/>

    <!-- island x -1.25..7.25, y 0.75..5.25, with a niche in its top face x 0.5..1.3, 0.4 m deep -->
    <geom name="island_w" type="box" pos="-0.375 3.0 0.25" size="0.875 2.25 0.25" material="island"/>
    <geom name="island_e" type="box" pos="4.275 3.0 0.25" size="2.975 2.25 0.25" material="island"/>
    <geom name="island_mid" type="box" pos="0.9 2.8 0.25" size="0.4 2.05 0.25" material="island"/>

    <!-- bottom leg features -->
    <geom name="pillar_b_island" type="box" pos="5.0 0.7 0.3" size="0.15 0.2 0.3" material="feature"/>
    <geom name="crate_b_outer" type="box" pos="6.6 -0.6 0.2" size="0.2 0.15 0.2" material="feature"/>
    <geom name="column_se_corner" type="cylinder" pos="7.25 0.75 0.4" size="0.25 0.4" material="column"/>
    <!-- right leg features -->
    <geom name="column_r_outer" type="cylinder" pos="8.75 1.6 0.4" size="0.15 0.4" material="column"/>
    <geom name="box_r_island" type="box" pos="7.3 2.8 0.3" size="0.25 0.2 0.3" material="feature"/>
    <!-- top leg features -->
    <geom name="pillar_t_outer_1" type="box" pos="6.0 6.65 0.35" size="0.15 0.2 0.35" material="feature"/>
    <geom name="pillar_t_outer_2" type="box" pos="4.8 6.65 0.35" size="0.15 0.2 0.35" material="feature"/>
    <geom name="barrel_t" type="cylinder" pos="2.4 6.5 0.35" size="0.15 0.35" material="column"/>
    <!-- top-left corner: diagonal wall across the outer corner -->
    <geom name="chamfer_nw" type="box" pos="-2.45 6.45 0.25" size="0.5 0.05 0.25" euler="0 0 0.785398" material="wall"/>
    <!-- left leg features -->
    <geom name="stub_l_outer" type="box" pos="-2.6 4.0 0.25" size="0.2 0.05 0.25" material="wall"/>
    <geom name="column_l_island" type="cylinder" pos="-1.25 3.2 0.4" size="0.2 0.4" material="column"/>
  </worldbody>
</mujoco>
