<!--
  The Sawyer on a table, to look at in MuJoCo's viewer (python -m mujoco.viewer with its mjcf
  option set to this file: the command is in README.md; the keyframes "home" and "park" are in
  the viewer's Simulation panel). The table top is 0.3 m below the arm base, where the pedestal
  stands, as sim_robot.robot.Mount mounts the arm in the cloth scene; paintlabel's own worlds
  are built in Python (sim_robot/robot.py), not from this file.
-->
<mujoco model="sawyer scene">
  <include file="sawyer.xml"/>

  <statistic center="0.2 0 0.1" extent="1.2"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="150" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512"
             height="3072"/>
    <texture type="2d" name="tabletop" builtin="checker" mark="edge" rgb1="0.25 0.25 0.27"
             rgb2="0.3 0.3 0.32" markrgb="0.6 0.6 0.6" width="300" height="300"/>
    <material name="tabletop" texture="tabletop" texuniform="true" texrepeat="5 5"
              reflectance="0.1"/>
  </asset>

  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <!-- the table top, 0.3 m below the base: the pedestal's column stands on it -->
    <geom name="table" type="plane" size="0 0 0.05" pos="0 0 -0.3" material="tabletop"/>
  </worldbody>
</mujoco>
