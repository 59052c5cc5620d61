<!--
  Rethink Robotics Sawyer (7-DOF) with a WSG-32-like parallel-jaw gripper, for paintlabel's
  grasp evaluation. Written for this project from the published kinematics (see README.md next
  to this file for every number's source): joint origins and limits from Rethink's
  sawyer_description URDF v5.3.0 (Apache-2.0), simple capsule/cylinder/box geometry instead of
  meshes, no self-collision.

  Frames: the "base" body is the arm base (right_arm_base_link); j0..j6 turn about their local
  z. Site "right_hand" is the URDF flange frame. Site "grasp" is the tool centre point (TCP):
  midway between the fingertips, z along the fingers (out of the palm), x from the -x jaw to
  the +x jaw (the closing line), y = z x x.

  The pedestal (geoms "pedestal" and "pedestal_plate", static, in the world body) is given in
  the arm base's frame for a table top 0.3 m below the base; sim_robot/robot.py places it under
  the mount it attaches the arm at, its column reaching down to that table top. Keyframes
  "home" and "park" are the arm's two named poses (README.md). scene.xml shows it all on a
  table, in MuJoCo's viewer (README.md has the command).

  Meant to be attached into another world (sim_robot/robot.py uses MjSpec.attach); the option
  below only applies when this file is loaded on its own.
-->
<mujoco model="sawyer">
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast" timestep="0.002"/>

  <default>
    <!-- contype 1: the arm and the cloth hit it; static, so it never touches the table -->
    <default class="pedestal">
      <geom rgba="0.2 0.2 0.2 1" contype="1" conaffinity="1" group="2"/>
    </default>
    <default class="sawyer">
      <joint type="hinge" axis="0 0 1" armature="1" damping="0.1" frictionloss="0.3"/>
      <!-- contype 2 / conaffinity 1: the robot touches the table and the cloth but not itself -->
      <geom contype="2" conaffinity="1" group="2" rgba="0.78 0.12 0.12 1" density="0"/>
      <site group="3" rgba="0 1 0 1" size="0.004"/>
      <default class="wrist">
        <joint frictionloss="0.1"/>
      </default>
      <default class="dark">
        <geom rgba="0.15 0.15 0.15 1"/>
      </default>
      <default class="jaw">
        <!-- a stiff limit at closed: squeezing on nothing must not push the pads through -->
        <joint type="slide" axis="1 0 0" range="0 0.034" armature="0.2" damping="5"
               frictionloss="0.1" solreflimit="0.004 1"/>
        <geom type="box" rgba="0.6 0.6 0.62 1"/>
        <!-- the pads: high friction, torsional friction (condim 4), stiff soft contacts.
             contype 2 / conaffinity 0: they touch the cloth (whose conaffinity has bit 2,
             sim_robot/cloth.py) but not the table: the lower fingertip skims the table
             0.3 mm up, and a rigid tip there turned the arm's sub-millimetre sag and the
             IK's 2-degree tolerance into tens of newtons of table friction that stopped the
             slide; the real printed fingertip is compliant -->
        <default class="pad">
          <geom friction="1.5 0.005 0.0001" condim="4" solref="0.005 1"
                solimp="0.95 0.99 0.001" rgba="0.2 0.2 0.22 1" contype="2" conaffinity="0"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <!-- the lower fingertip's nose, a triangular prism 20 mm wide in finger_neg's frame: with
         the gripper tilted 45 degrees (the sliding grasp) its bottom face is horizontal and
         continues the pad's outer tip corner 8 mm forward along the table to a sharp leading
         edge, and its top face rises at 20 degrees from that edge back to the pad's inner tip
         corner. A plain box tip meets the cloth's edge with its end face, which faces down
         and forward at 45 degrees and ploughs the edge into the table (whether the edge then
         rides up the inner face hung on the last bits of the arithmetic); the nose runs under
         the edge and lifts it onto the inner face, as a thin printed fingertip does -->
    <mesh name="nose" vertex="-0.003000 -0.01 0.070000  -0.003000 0.01 0.070000  0.002657 -0.01 0.075657  0.002657 0.01 0.075657  0.000000 -0.01 0.070000  0.000000 0.01 0.070000"/>
  </asset>

  <worldbody>
    <!-- the pedestal, for a table top at z = -0.3 (the base 0.3 m above it): a column (r 9 cm)
         standing 12 cm behind the base's axis, up to the middle of a 2 cm plate that lies 1 cm
         under the base (clear of l0's rounded bottom) and bridges over to it. A column right
         under the base would stand in the depth camera's view (its 65 degrees reach 0.45 m
         from the centre at the table top; the plate, 28 cm up, is outside the 0.27 m the view
         spans at that height), and the wrist would meet it on grasps at the near edge -->
    <geom name="pedestal" class="pedestal" type="cylinder" size="0.09"
          fromto="-0.12 0 -0.3 -0.12 0 -0.02"/>
    <geom name="pedestal_plate" class="pedestal" type="box" size="0.15 0.09 0.01"
          pos="-0.06 0 -0.02"/>
    <body name="base" childclass="sawyer" gravcomp="1">
      <inertial pos="0 0 0.04" mass="2.0687" diaginertia="0.0053 0.0053 0.0084"/>
      <geom name="base" class="dark" type="cylinder" size="0.09 0.04" pos="0 0 0.04"/>
      <body name="l0" pos="0 0 0.08" gravcomp="1">
        <joint name="j0" range="-3.0503 3.0503"/>
        <inertial pos="0.0116 0.0072 0.1525" mass="5.3213" diaginertia="0.05745 0.05745 0.01703"/>
        <geom name="l0_column" type="capsule" size="0.08" fromto="0 0 0 0 0 0.237"/>
        <geom name="l0_shoulder" type="capsule" size="0.07" fromto="0 0 0.237 0.081 0.05 0.237"/>
        <body name="l1" pos="0.081 0.05 0.237" quat="0.5 -0.5 0.5 0.5" gravcomp="1">
          <joint name="j1" range="-3.8095 2.2736"/>
          <inertial pos="0 -0.0347 0.1066" mass="4.505" diaginertia="0.03548 0.03548 0.01104"/>
          <geom name="l1_shoulder" type="capsule" size="0.07" fromto="0 0 0 0 0 0.1425"/>
          <geom name="l1_upper" type="capsule" size="0.065" fromto="0 0 0.1425 0 -0.14 0.1425"/>
          <body name="l2" pos="0 -0.14 0.1425" quat="0.707106781187 0.707106781187 0 0"
                gravcomp="1">
            <joint name="j2" range="-3.0426 3.0426"/>
            <inertial pos="0 -0.0029 0.1481" mass="1.745" diaginertia="0.01483 0.01483 0.003141"/>
            <geom name="l2_upper" type="capsule" size="0.06" fromto="0 0 0 0 0 0.26"/>
            <geom name="l2_elbow" type="capsule" size="0.06" fromto="0 0 0.26 0 -0.042 0.26"/>
            <body name="l3" pos="0 -0.042 0.26" quat="0.707106781187 -0.707106781187 0 0"
                  gravcomp="1">
              <joint name="j3" range="-3.0439 3.0439"/>
              <inertial pos="0 -0.0311 -0.0947" mass="2.5097"
                        diaginertia="0.01549 0.01549 0.004517"/>
              <geom name="l3_elbow" type="capsule" size="0.06" fromto="0 0 0 0 0 -0.1265"/>
              <geom name="l3_forearm" type="capsule" size="0.055"
                    fromto="0 0 -0.1265 0 -0.125 -0.1265"/>
              <body name="l4" pos="0 -0.125 -0.1265" quat="0.707106781187 0.707106781187 0 0"
                    gravcomp="1">
                <joint name="j4" class="wrist" range="-2.9761 2.9761"/>
                <inertial pos="0 0.0016 0.1514" mass="1.1136"
                          diaginertia="0.009385 0.009385 0.001392"/>
                <geom name="l4_forearm" type="capsule" size="0.05" fromto="0 0 0 0 0 0.275"/>
                <geom name="l4_wrist" type="capsule" size="0.05" fromto="0 0 0.275 0 0.031 0.275"/>
                <body name="l5" pos="0 0.031 0.275" quat="0.707106781187 -0.707106781187 0 0"
                      gravcomp="1">
                  <joint name="j5" class="wrist" range="-2.9761 2.9761"/>
                  <inertial pos="0 -0.0281 0.0795" mass="1.5625"
                            diaginertia="0.006827 0.006827 0.001582"/>
                  <geom name="l5_wrist" type="capsule" size="0.045" fromto="0 0 0 0 0 0.1053"/>
                  <geom name="l5_hand" type="capsule" size="0.045"
                        fromto="0 0 0.1053 0 -0.11 0.1053"/>
                  <!-- URDF rpy (-pi/2, -0.17453, pi): the 10 degree pitch of the last joint -->
                  <body name="l6" pos="0 -0.11 0.1053"
                        quat="0.061627386437 0.061627386437 -0.704416116540 0.704416116540"
                        gravcomp="1">
                    <joint name="j6" class="wrist" range="-4.7124 4.7124"/>
                    <inertial pos="0 0 0.01225" mass="0.3292"
                              diaginertia="0.000148 0.000148 0.000263"/>
                    <geom name="l6_flange" class="dark" type="cylinder" size="0.04 0.01225"
                          pos="0 0 0.01225"/>
                    <!-- right_hand: URDF xyz (0, 0, 0.0245), rpy (0, 0, pi/2) -->
                    <site name="right_hand" pos="0 0 0.0245"
                          quat="0.707106781187 0 0 0.707106781187"/>
                    <!-- the gripper on the flange, turned a further 90 degrees about z so that
                         its closing line (x) is the flange's y: at the home pose the jaws then
                         close along the arm base's x (away from / toward the robot) -->
                    <body name="gripper" pos="0 0 0.0245" quat="0 0 0 1" gravcomp="1">
                      <inertial pos="0 0 0.0345" mass="0.49"
                                diaginertia="0.000297 0.000688 0.000596"/>
                      <geom name="gripper_housing" class="dark" type="box"
                            size="0.055 0.025 0.0345" pos="0 0 0.0345"/>
                      <site name="grasp" pos="0 0 0.139"/>
                      <!-- finger base 0.069 m from the mounting face; 0.07 m fingers, a 3 mm
                           pad along the inner face, stiffened to 8 mm for the first 45 mm: the
                           last 25 mm are 3 mm thin, to slide under a cloth -->
                      <body name="finger_pos" pos="0 0 0.069" gravcomp="1">
                        <joint name="jaw_pos" class="jaw"/>
                        <inertial pos="0.004 0 0.035" mass="0.03" diaginertia="1.2e-5 1.2e-5 2e-6"/>
                        <geom name="finger_pos" class="jaw" size="0.0025 0.01 0.0225"
                              pos="0.0055 0 0.0225"/>
                        <geom name="pad_pos" class="pad" type="box" size="0.0015 0.01 0.035"
                              pos="0.0015 0 0.035"/>
                      </body>
                      <body name="finger_neg" pos="0 0 0.069" gravcomp="1">
                        <joint name="jaw_neg" class="jaw" axis="-1 0 0"/>
                        <inertial pos="-0.004 0 0.035" mass="0.03"
                                  diaginertia="1.2e-5 1.2e-5 2e-6"/>
                        <geom name="finger_neg" class="jaw" size="0.0025 0.01 0.0225"
                              pos="-0.0055 0 0.0225"/>
                        <geom name="pad_neg" class="pad" type="box" size="0.0015 0.01 0.035"
                              pos="-0.0015 0 0.035"/>
                        <geom name="nose_neg" class="jaw" type="mesh" mesh="nose" contype="2"
                              conaffinity="0"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- the distance between the pads: 0 closed, 0.068 m fully open -->
    <fixed name="opening">
      <joint joint="jaw_pos" coef="1"/>
      <joint joint="jaw_neg" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- both jaws move together, as on the real gripper's single drive -->
    <joint name="jaws_coupled" joint1="jaw_pos" joint2="jaw_neg" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- position servos: force = kp (ctrl - q) - kv qdot, clipped to the URDF effort -->
    <general name="a0" joint="j0" ctrlrange="-3.0503 3.0503" forcerange="-80 80"
             gainprm="800" biastype="affine" biasprm="0 -800 -80"/>
    <general name="a1" joint="j1" ctrlrange="-3.8095 2.2736" forcerange="-80 80"
             gainprm="800" biastype="affine" biasprm="0 -800 -80"/>
    <general name="a2" joint="j2" ctrlrange="-3.0426 3.0426" forcerange="-40 40"
             gainprm="800" biastype="affine" biasprm="0 -800 -80"/>
    <general name="a3" joint="j3" ctrlrange="-3.0439 3.0439" forcerange="-40 40"
             gainprm="800" biastype="affine" biasprm="0 -800 -80"/>
    <general name="a4" joint="j4" ctrlrange="-2.9761 2.9761" forcerange="-9 9"
             gainprm="500" biastype="affine" biasprm="0 -500 -50"/>
    <general name="a5" joint="j5" ctrlrange="-2.9761 2.9761" forcerange="-9 9"
             gainprm="500" biastype="affine" biasprm="0 -500 -50"/>
    <general name="a6" joint="j6" ctrlrange="-4.7124 4.7124" forcerange="-9 9"
             gainprm="500" biastype="affine" biasprm="0 -500 -50"/>
    <!-- ctrl: the pad distance to servo to (m). Closing commands -0.005 so that, on a cloth
         or on nothing, the servo saturates and squeezes with the force limit: the grip force.
         The WSG-32's grip force is 5..50 N; 20 N here, robot.py sets another. -->
    <general name="gripper" tendon="opening" ctrlrange="-0.005 0.068" forcerange="-20 20"
             gainprm="10000" biastype="affine" biasprm="0 -10000 -100"/>
  </actuator>

  <!-- qpos: j0..j6, jaw_pos, jaw_neg; ctrl: a0..a6, gripper. The gripper closed, its servo
       holding it there; sim_robot/robot.py reads the arm's q by name (Sawyer.keyframe_q) -->
  <keyframe>
    <!-- the usual home pose (robosuite's Sawyer init_qpos, MuJoCo Menagerie's "home"): the
         flange 0.45 m ahead, 0.16 m aside and 0.216 m up in the arm-base frame, pointing down -->
    <key name="home" qpos="0 -1.18 0 2.18 0 0.57 3.3161 0 0"
         ctrl="0 -1.18 0 2.18 0 0.57 3.3161 0"/>
    <!-- folded up and back over the base: out of the depth camera's view even with its field
         of view widened by 30 degrees, and of the color camera's
         (tests/sim_robot/test_sawyer.py renders both); no link touching another -->
    <key name="park" qpos="0 -2.7 0 2.2 0 2.0 3.3161 0 0"
         ctrl="0 -2.7 0 2.2 0 2.0 3.3161 0"/>
  </keyframe>
</mujoco>
