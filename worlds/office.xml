<!-- office: an office floor, 14 m x 10 m (inner faces of the outer walls at x = -3 and x = 11,
     y = -5 and y = 5; all walls 0.1 m thick, 0.5 m tall). Geom group 1 is reserved for the car
     (the lidar ignores it); everything here is group 0.

     A central corridor runs the full length along x, 1.6 m wide: free between y = -0.8 and
     y = +0.8 (its walls are 0.1 m thick, faces at |y| = 0.8 and 0.9).
     The car starts at the origin (0, 0) on the corridor's centre line, facing +x; the corridor
     is free ahead up to x = 10.4 (a plant pot at the east end) and behind to x = -2.55
     (a water cooler at the west end).

     Six rooms open off the corridor through 0.9 m door gaps:
       north side (y 0.9 .. 5):  N1 office   x -3 .. 1     door x -1.5 .. -0.6
                                 N2 meeting  x 1 .. 5.5    door x 3.5 .. 4.4
                                 N3 lounge   x 5.5 .. 11   door x 6.2 .. 7.1
                                 (N2 and N3 are also joined by a door at x = 5.5, y 3.2 .. 4.1)
       south side (y -5 .. -0.9): S1 open office x -3 .. 3  door x 1.5 .. 2.4
                                 S2 storage  x 3 .. 7      door x 3.6 .. 4.5
                                 S3 kitchen  x 7 .. 11     door x 9.0 .. 9.9
     Furniture: desks, tables, cabinets, crates and a sofa are boxes, chairs, stools, bins and
     plant pots are cylinders. Doorways are kept clear. -->
<mujoco model="office">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.78 0.76 0.72" rgb2="0.7 0.68 0.64" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="15 11" reflectance="0.05"/>
    <material name="wall" rgba="0.9 0.88 0.84 1"/>
    <material name="partition" rgba="0.8 0.82 0.86 1"/>
    <material name="wood" rgba="0.6 0.43 0.28 1"/>
    <material name="metal" rgba="0.5 0.52 0.56 1"/>
    <material name="fabric" rgba="0.25 0.35 0.55 1"/>
    <material name="chair" rgba="0.15 0.15 0.17 1"/>
    <material name="plant" rgba="0.25 0.5 0.25 1"/>
    <material name="crate" rgba="0.72 0.6 0.4 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="4 0 10" dir="0 0 -1" directional="true"/>
    <!-- plane collisions are infinite; size only sets the drawn extent (15 m x 11 m) -->
    <geom name="floor" type="plane" pos="4 0 0" size="7.5 5.5 0.1" material="floor"/>

    <!-- outer walls: inner faces x = -3, x = 11, y = -5, y = 5 -->
    <geom name="wall_south" type="box" pos="4 -5.05 0.25" size="7.1 0.05 0.25" material="wall"/>
    <geom name="wall_north" type="box" pos="4 5.05 0.25" size="7.1 0.05 0.25" material="wall"/>
    <geom name="wall_west" type="box" pos="-3.05 0 0.25" size="0.05 5.1 0.25" material="wall"/>
    <geom name="wall_east" type="box" pos="11.05 0 0.25" size="0.05 5.1 0.25" material="wall"/>

    <!-- corridor wall, north side (faces y = 0.8 / 0.9), door gaps at x -1.5..-0.6, 3.5..4.4, 6.2..7.1 -->
    <geom name="corr_n_a" type="box" pos="-2.25 0.85 0.25" size="0.75 0.05 0.25" material="partition"/>
    <geom name="corr_n_b" type="box" pos="1.45 0.85 0.25" size="2.05 0.05 0.25" material="partition"/>
    <geom name="corr_n_c" type="box" pos="5.3 0.85 0.25" size="0.9 0.05 0.25" material="partition"/>
    <geom name="corr_n_d" type="box" pos="9.05 0.85 0.25" size="1.95 0.05 0.25" material="partition"/>
    <!-- corridor wall, south side (faces y = -0.8 / -0.9), door gaps at x 1.5..2.4, 3.6..4.5, 9.0..9.9 -->
    <geom name="corr_s_a" type="box" pos="-0.75 -0.85 0.25" size="2.25 0.05 0.25" material="partition"/>
    <geom name="corr_s_b" type="box" pos="3.0 -0.85 0.25" size="0.6 0.05 0.25" material="partition"/>
    <geom name="corr_s_c" type="box" pos="6.75 -0.85 0.25" size="2.25 0.05 0.25" material="partition"/>
    <geom name="corr_s_d" type="box" pos="10.45 -0.85 0.25" size="0.55 0.05 0.25" material="partition"/>

    <!-- walls between rooms -->
    <geom name="part_n1_n2" type="box" pos="1 2.95 0.25" size="0.05 2.05 0.25" material="partition"/>
    <geom name="part_n2_n3_a" type="box" pos="5.5 2.05 0.25" size="0.05 1.15 0.25" material="partition"/>
    <geom name="part_n2_n3_b" type="box" pos="5.5 4.55 0.25" size="0.05 0.45 0.25" material="partition"/>
    <geom name="part_s1_s2" type="box" pos="3 -2.95 0.25" size="0.05 2.05 0.25" material="partition"/>
    <geom name="part_s2_s3" type="box" pos="7 -2.95 0.25" size="0.05 2.05 0.25" material="partition"/>

    <!-- corridor: water cooler at the west end, plant pot at the east end -->
    <geom name="cooler" type="box" pos="-2.75 -0.5 0.5" size="0.2 0.2 0.5" material="metal"/>
    <geom name="corr_plant" type="cylinder" pos="10.6 0.4 0.4" size="0.2 0.4" material="plant"/>

    <!-- N1 office: desk against the north wall with its chair, a shelf on the west wall, a bin -->
    <geom name="n1_desk" type="box" pos="-1.9 4.6 0.375" size="0.7 0.35 0.375" material="wood"/>
    <geom name="n1_chair" type="cylinder" pos="-1.9 3.85 0.225" size="0.25 0.225" material="chair"/>
    <geom name="n1_shelf" type="box" pos="-2.8 2.4 0.5" size="0.175 0.6 0.5" material="wood"/>
    <geom name="n1_bin" type="cylinder" pos="0.65 4.7 0.175" size="0.15 0.175" material="metal"/>

    <!-- N2 meeting room: table with five chairs, a cabinet in the south-east corner -->
    <geom name="n2_table" type="box" pos="3.0 3.3 0.375" size="1.0 0.5 0.375" material="wood"/>
    <geom name="n2_chair_1" type="cylinder" pos="2.4 2.4 0.225" size="0.22 0.225" material="chair"/>
    <geom name="n2_chair_2" type="cylinder" pos="3.6 2.4 0.225" size="0.22 0.225" material="chair"/>
    <geom name="n2_chair_3" type="cylinder" pos="2.4 4.2 0.225" size="0.22 0.225" material="chair"/>
    <geom name="n2_chair_4" type="cylinder" pos="3.6 4.2 0.225" size="0.22 0.225" material="chair"/>
    <geom name="n2_chair_5" type="cylinder" pos="1.6 3.3 0.225" size="0.22 0.225" material="chair"/>
    <geom name="n2_cabinet" type="box" pos="5.1 1.4 0.45" size="0.3 0.25 0.45" material="metal"/>

    <!-- N3 lounge: sofa (seat, back, two arms) against the north wall, coffee table, plant, bin -->
    <geom name="n3_sofa_seat" type="box" pos="8.6 4.5 0.2" size="1.0 0.4 0.2" material="fabric"/>
    <geom name="n3_sofa_back" type="box" pos="8.6 4.83 0.4" size="1.0 0.12 0.4" material="fabric"/>
    <geom name="n3_sofa_arm_w" type="box" pos="7.48 4.5 0.3" size="0.12 0.42 0.3" material="fabric"/>
    <geom name="n3_sofa_arm_e" type="box" pos="9.72 4.5 0.3" size="0.12 0.42 0.3" material="fabric"/>
    <geom name="n3_coffee_table" type="box" pos="8.6 3.4 0.2" size="0.5 0.3 0.2" material="wood"/>
    <geom name="n3_plant" type="cylinder" pos="10.6 1.3 0.4" size="0.2 0.4" material="plant"/>
    <geom name="n3_bin" type="cylinder" pos="5.85 4.65 0.175" size="0.15 0.175" material="metal"/>

    <!-- S1 open office: two desks with chairs on the south wall, cabinet, round table, bin -->
    <geom name="s1_desk_a" type="box" pos="-1.8 -4.6 0.375" size="0.7 0.35 0.375" material="wood"/>
    <geom name="s1_desk_b" type="box" pos="0.6 -4.6 0.375" size="0.7 0.35 0.375" material="wood"/>
    <geom name="s1_chair_a" type="cylinder" pos="-1.8 -3.85 0.225" size="0.25 0.225" material="chair"/>
    <geom name="s1_chair_b" type="cylinder" pos="0.6 -3.85 0.225" size="0.25 0.225" material="chair"/>
    <geom name="s1_cabinet" type="box" pos="-2.75 -1.8 0.5" size="0.2 0.45 0.5" material="metal"/>
    <geom name="s1_round_table" type="cylinder" pos="-0.6 -2.3 0.375" size="0.4 0.375" material="wood"/>
    <geom name="s1_bin" type="cylinder" pos="2.6 -4.7 0.175" size="0.15 0.175" material="metal"/>

    <!-- S2 storage: crates and a rack -->
    <geom name="s2_crate_1" type="box" pos="6.4 -4.5 0.3" size="0.4 0.4 0.3" material="crate"/>
    <geom name="s2_crate_2" type="box" pos="5.6 -4.6 0.25" size="0.3 0.3 0.25" material="crate"/>
    <geom name="s2_crate_3" type="box" pos="3.6 -4.4 0.4" size="0.4 0.4 0.4" material="crate"/>
    <geom name="s2_crate_4" type="box" pos="5.0 -2.6 0.2" size="0.25 0.35 0.2" material="crate" euler="0 0 0.4"/>
    <geom name="s2_rack" type="box" pos="6.6 -2.0 0.6" size="0.3 0.7 0.6" material="metal"/>

    <!-- S3 kitchen: counter on the east wall, round table with three stools, bin -->
    <geom name="s3_counter" type="box" pos="10.7 -3.2 0.45" size="0.3 1.5 0.45" material="wood"/>
    <geom name="s3_table" type="cylinder" pos="8.6 -3.0 0.375" size="0.45 0.375" material="wood"/>
    <geom name="s3_stool_1" type="cylinder" pos="8.6 -2.15 0.3" size="0.18 0.3" material="chair"/>
    <geom name="s3_stool_2" type="cylinder" pos="8.6 -3.85 0.3" size="0.18 0.3" material="chair"/>
    <geom name="s3_stool_3" type="cylinder" pos="7.75 -3.0 0.3" size="0.18 0.3" material="chair"/>
    <geom name="s3_bin" type="cylinder" pos="7.35 -4.7 0.175" size="0.15 0.175" material="metal"/>
  </worldbody>
</mujoco>
