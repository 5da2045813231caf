<!--
  The table scene of the P-SDAPF experiments (paper Sec. V): TIAGo at the world
  origin facing +x, a table in front of it with a box to pick, a stapler and a
  cup, and a person standing across the table, facing the robot (along -x).

  World frame: x forward from the robot, y to the robot's left, z up [m].
  The person's left is therefore world -y, their right world +y.

  The robot is not in this file: qp_psdapf.load_scene() builds TIAGo from the
  URDF installed by example-robot-data and attaches it at the frame
  "robot_mount" (the URDF's licence forbids shipping a converted copy).

  Contact bits: robot geoms contype=1 conaffinity=6; environment contype=2
  conaffinity=1; human geoms contype=4 conaffinity=1 (they touch the robot only,
  so a controller that lets the hand through shows up as contact too). The
  objects on the table are mocap bodies with contact disabled: scenarios move
  them (a grasped stapler follows the gripper, the cup follows the hand).
-->
<mujoco model="table">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast"/>
  <!-- The scene's size for viewers: the bodies parked 100 m below the floor would
       make MuJoCo's computed extent ~200 m and its near clipping plane 2 m away. -->
  <statistic extent="3" center="0.8 0 0.8"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
             rgb1="0.82 0.82 0.80" rgb2="0.72 0.72 0.70"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.05"/>
    <material name="wood" rgba="0.62 0.45 0.30 1"/>
    <material name="skin" rgba="0.90 0.72 0.60 1"/>
    <material name="cloth" rgba="0.25 0.35 0.55 1"/>
  </asset>

  <default>
    <default class="env">
      <geom contype="2" conaffinity="1" group="0"/>
    </default>
    <default class="object">
      <geom contype="0" conaffinity="0" group="0"/>
    </default>
    <default class="human">
      <geom contype="4" conaffinity="1" group="0" material="skin"/>
    </default>
  </default>

  <worldbody>
    <light name="key" pos="0.6 -1.0 2.5" dir="0 0.3 -1" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" class="env" type="plane" size="4 4 0.05" material="floor"/>
    <camera name="overview" pos="0.75 -2.1 1.75" xyaxes="1 0 0 0 0.55 0.84"/>
    <camera name="side" pos="0.8 -2.4 1.0" xyaxes="1 0 0 0 0.1 1"/>

    <frame name="robot_mount" pos="0 0 0"/>

    <!-- Table: top surface at z = 0.72 m, spanning x 0.40..1.20, y -0.60..0.60. -->
    <body name="table" pos="0.80 0 0">
      <geom name="table_top" class="env" type="box" size="0.40 0.60 0.02" pos="0 0 0.70"
            material="wood"/>
      <geom name="table_leg_1" class="env" type="box" size="0.025 0.025 0.34" pos="0.36 0.56 0.34"
            material="wood"/>
      <geom name="table_leg_2" class="env" type="box" size="0.025 0.025 0.34" pos="0.36 -0.56 0.34"
            material="wood"/>
      <geom name="table_leg_3" class="env" type="box" size="0.025 0.025 0.34" pos="-0.36 0.56 0.34"
            material="wood"/>
      <geom name="table_leg_4" class="env" type="box" size="0.025 0.025 0.34" pos="-0.36 -0.56 0.34"
            material="wood"/>
      <site name="table_center" pos="0 0 0.72" size="0.005"/>
    </body>

    <!-- Objects (mocap, no contact). -->
    <body name="box" mocap="true" pos="0.62 -0.15 0.76">
      <geom name="box_geom" class="object" type="box" size="0.03 0.03 0.04" rgba="0.85 0.55 0.15 1"/>
      <site name="box_grasp" pos="0 0 0.10" size="0.008" rgba="0.85 0.55 0.15 0.5"/>
    </body>
    <body name="stapler" mocap="true" pos="0.60 -0.22 0.745">
      <geom name="stapler_geom" class="object" type="box" size="0.075 0.02 0.025"
            rgba="0.15 0.15 0.18 1"/>
      <site name="stapler_grasp" pos="0 0 0.10" size="0.008" rgba="0.3 0.3 0.3 0.5"/>
    </body>
    <body name="cup" mocap="true" pos="0.95 0.18 0.77">
      <geom name="cup_geom" class="object" type="cylinder" size="0.04 0.05" rgba="0.9 0.9 0.95 1"/>
    </body>

    <!-- The person, standing across the table and facing the robot (-x). -->
    <body name="human_torso" pos="1.48 0 0">
      <geom name="human_torso_geom" class="human" type="capsule" fromto="0 0 0.95 0 0 1.35"
            size="0.17" material="cloth"/>
      <geom name="human_legs_geom" class="human" type="capsule" fromto="0 0 0.10 0 0 0.90"
            size="0.12" material="cloth"/>
    </body>
    <body name="human_head" mocap="true" pos="1.48 0 1.58">
      <geom name="human_head_geom" class="human" type="sphere" size="0.10"/>
      <!-- gaze/face direction marker: the head's local +x is where the person looks -->
      <site name="human_gaze" pos="0.10 0 0" size="0.015" rgba="0.1 0.1 0.8 1"/>
    </body>
    <!-- Hand at the body origin; the forearm runs back along the body's local +x to the
         elbow. The default pose faces the forearm toward the person (+x world). -->
    <body name="human_hand" mocap="true" pos="1.05 0.10 0.82">
      <geom name="human_hand_geom" class="human" type="sphere" size="0.045"/>
      <geom name="human_forearm_geom" class="human" type="capsule" fromto="0.06 0 0 0.28 0 0"
            size="0.035"/>
      <site name="human_hand_center" pos="0 0 0" size="0.01" rgba="0.8 0.1 0.1 1"/>
    </body>
    <!-- A second hand (the person's other hand, or a second person's), parked far below
         the floor unless a scenario moves it (the strike with two hands). -->
    <body name="human_hand_2" mocap="true" pos="0 0 -100">
      <geom name="human_hand_2_geom" class="human" type="sphere" size="0.045"/>
    </body>
    <!-- Where the controller predicts the hand will be (the paper's P_pre): a ghost with
         no contact, moved by the controller in its own copy of the data and by the
         simulator for display. Group 4 is hidden by default. -->
    <body name="human_hand_predicted" mocap="true" pos="1.05 0.10 0.82">
      <geom name="human_hand_predicted_geom" type="sphere" size="0.045" contype="0"
            conaffinity="0" group="4" rgba="0.9 0.2 0.2 0.3"/>
    </body>
    <!-- The hand's path over the next instants (a capsule from the hand to where its
         tracked velocity takes it): another ghost, shaped and moved by the controller
         in its own copy of the model. Parked out of the way until then. -->
    <body name="human_hand_path" mocap="true" pos="0 0 -100">
      <geom name="human_hand_path_geom" type="capsule" size="0.045 0.05" contype="0"
            conaffinity="0" group="4" rgba="0.9 0.6 0.2 0.2"/>
    </body>
  </worldbody>
</mujoco>
