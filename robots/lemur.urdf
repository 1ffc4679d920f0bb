<?xml version="1.0"?>
<!--
  lemur.urdf : a LEMUR IIb-like four-limbed free-climbing robot (JPL), for `climb`.

  Sources.
  PUBLISHED (Bretl et al.; Miller, Bretl, Rock, "Control of a climbing robot using real-time
  convex optimization", the CFC paper in shared/seed, and JPL's LEMUR IIb descriptions):
    * total mass 7 kg; four identical limbs on a circular chassis;
    * three revolute joints per limb, two with axes normal to the chassis plane, one out of it;
    * single-point "finger" end effectors;
    * joint torque limit 3 N*m (the paper's simulation assumes it for every joint).
  CHOSEN here (link lengths and masses are not published; plausible values picked so that the
  total is exactly 7 kg and the reach is about that of the photographs):
    * chassis: solid disc, radius 0.15 m, thickness 0.05 m, 4.0 kg (body, electronics, battery
      and the four shoulder actuators);
    * per limb 0.75 kg: upper 0.20 m / 0.30 kg (link + elbow actuator), fore 0.20 m / 0.25 kg,
      hand (wrist actuator housing) 0.15 kg, finger 0.08 m / 0.05 kg.
      Total = 4.0 + 4 x (0.30 + 0.25 + 0.15 + 0.05) = 7.0 kg.
    * all inertias are of the uniform solid primitive used as the collision shape, CoM at its
      centroid:  box a(x) b(y) c(z): Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12;
      solid cylinder radius r, length h along its axis: I_axis = m r^2/2, I_perp = m(3r^2+h^2)/12.
    * velocity limits 1.0 rad/s (chosen: slow geared servos; climbing is quasi-static).

  Frames and naming (fixed; code and tests depend on them).
    * root link `chassis`, no world link and no root joint: climb gives it a 6-DoF floating base.
      Chassis plane = chassis x-y plane; chassis +z points AWAY from the climbing surface.
      Front = +x, left = +y.
    * limbs fl (+45 deg), rl (+135 deg), rr (-135 deg), fr (-45 deg), measured about chassis z
      from +x; each shoulder sits on the chassis rim (radius 0.15 m) in the chassis plane.
    * per limb L:  L_shoulder (revolute, axis = chassis z, at the rim) -> L_upper
                   L_elbow    (revolute, axis = chassis z, 0.20 m out)  -> L_fore
                   L_wrist    (revolute, axis in the chassis plane, perpendicular to the forearm,
                               0.20 m out)                              -> L_hand
                   L_finger_joint (fixed, 0.08 m along -z of the hand)  -> L_finger
      The ORIGIN of L_finger is the finger TIP = the contact point.
    * Every limb frame has x pointing radially outward along the limb at q = 0.
    * ZERO CONFIGURATION: every limb straight and radial, finger pointing along chassis -z, so the
      tips lie 0.08 m below the chassis plane at radius 0.15 + 0.20 + 0.20 = 0.55 m.
    * Signs: shoulder/elbow positive = counter-clockwise seen from chassis +z; wrist axis = +y of
      the forearm frame, so a POSITIVE wrist angle swings the tip INWARD (toward the chassis,
      under the body) and a negative one swings it outward.
-->
<robot name="lemur">

  <!-- ============================== chassis ============================== -->
  <link name="chassis">
    <inertial>
      <!-- CoM at the disc centre (chosen: symmetric body) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 4.0 kg: chosen (brief: body + electronics + battery + shoulder actuators) -->
      <mass value="4.0"/>
      <!-- solid cylinder r = 0.15, h = 0.05, axis z: Ixx = Iyy = m(3r^2+h^2)/12, Izz = m r^2/2 -->
      <inertia ixx="0.0233333" ixy="0" ixz="0" iyy="0.0233333" iyz="0" izz="0.045"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- radius 0.15 m: chosen (circular chassis is published, its size is not) -->
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
    </collision>
  </link>

  <!-- ============================== limb fl (+45 deg) ============================== -->
  <joint name="fl_shoulder" type="revolute">
    <parent link="chassis"/>
    <child link="fl_upper"/>
    <!-- on the chassis rim: 0.15 m (chosen radius) at +45 deg (layout fixed by the brief), in the chassis plane;
         yaw +45 deg so that the limb's x axis points radially outward -->
    <origin xyz="0.1060660172 0.1060660172 0" rpy="0 0 0.7853981634"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published (paper); +-1.2 rad (69 deg) either side of radial: chosen, keeps the
         limb clear of its neighbours (90 deg apart) in all but extreme elbow poses; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="fl_upper">
    <inertial>
      <!-- CoM at the middle of the 0.20 m link (uniform box) -->
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.30 kg: chosen (structure + elbow actuator) -->
      <mass value="0.30"/>
      <!-- box 0.20 x 0.04 x 0.03 m: Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12 -->
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="0.0010225" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.20 m long (chosen), 0.04 m wide, 0.03 m thick (chosen) -->
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="fl_elbow" type="revolute">
    <parent link="fl_upper"/>
    <child link="fl_fore"/>
    <!-- 0.20 m along the upper link (chosen length) -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published; +-2.2 rad (126 deg): chosen, the forearm folds back until it nearly
         meets the upper link; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-2.2" upper="2.2"/>
  </joint>
  <link name="fl_fore">
    <inertial>
      <!-- CoM at the middle of the 0.18 m box (uniform) -->
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- 0.25 kg: chosen (structure; the wrist actuator is counted in the hand) -->
      <mass value="0.25"/>
      <!-- box 0.18 x 0.04 x 0.03 m (formulas as above) -->
      <inertia ixx="5.20833e-05" ixy="0" ixz="0" iyy="0.00069375" iyz="0" izz="0.000708333"/>
    </inertial>
    <visual>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.20 m joint to joint (chosen); its box stops 0.02 m short of the wrist axis
           so that the finger, which swings about that axis, does not touch it -->
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="fl_wrist" type="revolute">
    <parent link="fl_fore"/>
    <child link="fl_hand"/>
    <!-- 0.20 m along the forearm (chosen length), in the chassis plane -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis in the chassis plane, perpendicular to the forearm (published: the third axis is not
         normal to the plane; its exact direction is chosen); +y of the forearm, so +q swings the
         finger tip inward -->
    <axis xyz="0 1 0"/>
    <!-- effort 3 N*m: published; +-1.2 rad: chosen, beyond about +1.3 rad the finger would hit the
         forearm; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="fl_hand">
    <inertial>
      <!-- CoM on the wrist axis (actuator housing centred on it) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.15 kg: chosen (wrist actuator) -->
      <mass value="0.15"/>
      <!-- solid cylinder r = 0.02, h = 0.05 along y (the wrist axis): Iyy = m r^2/2,
           Ixx = Izz = m(3r^2+h^2)/12 -->
      <inertia ixx="4.625e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="4.625e-05"/>
    </inertial>
    <visual>
      <!-- cylinder axis turned from z onto y (the wrist axis) -->
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="fl_finger_joint" type="fixed">
    <parent link="fl_hand"/>
    <child link="fl_finger"/>
    <!-- finger 0.08 m long (chosen) along -z of the hand: at q = 0 the tip is 0.08 m below the
         chassis plane. The finger frame keeps the hand's axes; its ORIGIN IS THE TIP (contact point). -->
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <link name="fl_finger">
    <inertial>
      <!-- CoM at the middle of the finger rod, 0.04 m back from the tip toward the wrist -->
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <!-- 0.05 kg: chosen (rod + rubber tip) -->
      <mass value="0.05"/>
      <!-- solid cylinder r = 0.006, h = 0.08, axis z (the sphere tip is folded into it) -->
      <inertia ixx="2.71167e-05" ixy="0" ixz="0" iyy="2.71167e-05" iyz="0" izz="9e-07"/>
    </inertial>
    <visual>
      <!-- rod from 0.01 m to 0.08 m behind the tip -->
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </visual>
    <visual>
      <!-- tip sphere r = 0.01 (chosen), centred 0.01 m behind the tip so that its apex IS the tip:
           the contact point lies on the sphere's surface, the sphere does not dig into the hold -->
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <!-- ============================== limb fr (-45 deg) ============================== -->
  <joint name="fr_shoulder" type="revolute">
    <parent link="chassis"/>
    <child link="fr_upper"/>
    <!-- on the chassis rim: 0.15 m (chosen radius) at -45 deg (layout fixed by the brief), in the chassis plane;
         yaw -45 deg so that the limb's x axis points radially outward -->
    <origin xyz="0.1060660172 -0.1060660172 0" rpy="0 0 -0.7853981634"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published (paper); +-1.2 rad (69 deg) either side of radial: chosen, keeps the
         limb clear of its neighbours (90 deg apart) in all but extreme elbow poses; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="fr_upper">
    <inertial>
      <!-- CoM at the middle of the 0.20 m link (uniform box) -->
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.30 kg: chosen (structure + elbow actuator) -->
      <mass value="0.30"/>
      <!-- box 0.20 x 0.04 x 0.03 m: Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12 -->
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="0.0010225" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.20 m long (chosen), 0.04 m wide, 0.03 m thick (chosen) -->
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="fr_elbow" type="revolute">
    <parent link="fr_upper"/>
    <child link="fr_fore"/>
    <!-- 0.20 m along the upper link (chosen length) -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published; +-2.2 rad (126 deg): chosen, the forearm folds back until it nearly
         meets the upper link; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-2.2" upper="2.2"/>
  </joint>
  <link name="fr_fore">
    <inertial>
      <!-- CoM at the middle of the 0.18 m box (uniform) -->
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- 0.25 kg: chosen (structure; the wrist actuator is counted in the hand) -->
      <mass value="0.25"/>
      <!-- box 0.18 x 0.04 x 0.03 m (formulas as above) -->
      <inertia ixx="5.20833e-05" ixy="0" ixz="0" iyy="0.00069375" iyz="0" izz="0.000708333"/>
    </inertial>
    <visual>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.20 m joint to joint (chosen); its box stops 0.02 m short of the wrist axis
           so that the finger, which swings about that axis, does not touch it -->
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="fr_wrist" type="revolute">
    <parent link="fr_fore"/>
    <child link="fr_hand"/>
    <!-- 0.20 m along the forearm (chosen length), in the chassis plane -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis in the chassis plane, perpendicular to the forearm (published: the third axis is not
         normal to the plane; its exact direction is chosen); +y of the forearm, so +q swings the
         finger tip inward -->
    <axis xyz="0 1 0"/>
    <!-- effort 3 N*m: published; +-1.2 rad: chosen, beyond about +1.3 rad the finger would hit the
         forearm; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="fr_hand">
    <inertial>
      <!-- CoM on the wrist axis (actuator housing centred on it) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.15 kg: chosen (wrist actuator) -->
      <mass value="0.15"/>
      <!-- solid cylinder r = 0.02, h = 0.05 along y (the wrist axis): Iyy = m r^2/2,
           Ixx = Izz = m(3r^2+h^2)/12 -->
      <inertia ixx="4.625e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="4.625e-05"/>
    </inertial>
    <visual>
      <!-- cylinder axis turned from z onto y (the wrist axis) -->
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="fr_finger_joint" type="fixed">
    <parent link="fr_hand"/>
    <child link="fr_finger"/>
    <!-- finger 0.08 m long (chosen) along -z of the hand: at q = 0 the tip is 0.08 m below the
         chassis plane. The finger frame keeps the hand's axes; its ORIGIN IS THE TIP (contact point). -->
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <link name="fr_finger">
    <inertial>
      <!-- CoM at the middle of the finger rod, 0.04 m back from the tip toward the wrist -->
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <!-- 0.05 kg: chosen (rod + rubber tip) -->
      <mass value="0.05"/>
      <!-- solid cylinder r = 0.006, h = 0.08, axis z (the sphere tip is folded into it) -->
      <inertia ixx="2.71167e-05" ixy="0" ixz="0" iyy="2.71167e-05" iyz="0" izz="9e-07"/>
    </inertial>
    <visual>
      <!-- rod from 0.01 m to 0.08 m behind the tip -->
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </visual>
    <visual>
      <!-- tip sphere r = 0.01 (chosen), centred 0.01 m behind the tip so that its apex IS the tip:
           the contact point lies on the sphere's surface, the sphere does not dig into the hold -->
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <!-- ============================== limb rl (+135 deg) ============================== -->
  <joint name="rl_shoulder" type="revolute">
    <parent link="chassis"/>
    <child link="rl_upper"/>
    <!-- on the chassis rim: 0.15 m (chosen radius) at +135 deg (layout fixed by the brief), in the chassis plane;
         yaw +135 deg so that the limb's x axis points radially outward -->
    <origin xyz="-0.1060660172 0.1060660172 0" rpy="0 0 2.3561944902"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published (paper); +-1.2 rad (69 deg) either side of radial: chosen, keeps the
         limb clear of its neighbours (90 deg apart) in all but extreme elbow poses; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="rl_upper">
    <inertial>
      <!-- CoM at the middle of the 0.20 m link (uniform box) -->
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.30 kg: chosen (structure + elbow actuator) -->
      <mass value="0.30"/>
      <!-- box 0.20 x 0.04 x 0.03 m: Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12 -->
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="0.0010225" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.20 m long (chosen), 0.04 m wide, 0.03 m thick (chosen) -->
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="rl_elbow" type="revolute">
    <parent link="rl_upper"/>
    <child link="rl_fore"/>
    <!-- 0.20 m along the upper link (chosen length) -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published; +-2.2 rad (126 deg): chosen, the forearm folds back until it nearly
         meets the upper link; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-2.2" upper="2.2"/>
  </joint>
  <link name="rl_fore">
    <inertial>
      <!-- CoM at the middle of the 0.18 m box (uniform) -->
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- 0.25 kg: chosen (structure; the wrist actuator is counted in the hand) -->
      <mass value="0.25"/>
      <!-- box 0.18 x 0.04 x 0.03 m (formulas as above) -->
      <inertia ixx="5.20833e-05" ixy="0" ixz="0" iyy="0.00069375" iyz="0" izz="0.000708333"/>
    </inertial>
    <visual>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.20 m joint to joint (chosen); its box stops 0.02 m short of the wrist axis
           so that the finger, which swings about that axis, does not touch it -->
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="rl_wrist" type="revolute">
    <parent link="rl_fore"/>
    <child link="rl_hand"/>
    <!-- 0.20 m along the forearm (chosen length), in the chassis plane -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis in the chassis plane, perpendicular to the forearm (published: the third axis is not
         normal to the plane; its exact direction is chosen); +y of the forearm, so +q swings the
         finger tip inward -->
    <axis xyz="0 1 0"/>
    <!-- effort 3 N*m: published; +-1.2 rad: chosen, beyond about +1.3 rad the finger would hit the
         forearm; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="rl_hand">
    <inertial>
      <!-- CoM on the wrist axis (actuator housing centred on it) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.15 kg: chosen (wrist actuator) -->
      <mass value="0.15"/>
      <!-- solid cylinder r = 0.02, h = 0.05 along y (the wrist axis): Iyy = m r^2/2,
           Ixx = Izz = m(3r^2+h^2)/12 -->
      <inertia ixx="4.625e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="4.625e-05"/>
    </inertial>
    <visual>
      <!-- cylinder axis turned from z onto y (the wrist axis) -->
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="rl_finger_joint" type="fixed">
    <parent link="rl_hand"/>
    <child link="rl_finger"/>
    <!-- finger 0.08 m long (chosen) along -z of the hand: at q = 0 the tip is 0.08 m below the
         chassis plane. The finger frame keeps the hand's axes; its ORIGIN IS THE TIP (contact point). -->
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <link name="rl_finger">
    <inertial>
      <!-- CoM at the middle of the finger rod, 0.04 m back from the tip toward the wrist -->
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <!-- 0.05 kg: chosen (rod + rubber tip) -->
      <mass value="0.05"/>
      <!-- solid cylinder r = 0.006, h = 0.08, axis z (the sphere tip is folded into it) -->
      <inertia ixx="2.71167e-05" ixy="0" ixz="0" iyy="2.71167e-05" iyz="0" izz="9e-07"/>
    </inertial>
    <visual>
      <!-- rod from 0.01 m to 0.08 m behind the tip -->
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </visual>
    <visual>
      <!-- tip sphere r = 0.01 (chosen), centred 0.01 m behind the tip so that its apex IS the tip:
           the contact point lies on the sphere's surface, the sphere does not dig into the hold -->
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <!-- ============================== limb rr (-135 deg) ============================== -->
  <joint name="rr_shoulder" type="revolute">
    <parent link="chassis"/>
    <child link="rr_upper"/>
    <!-- on the chassis rim: 0.15 m (chosen radius) at -135 deg (layout fixed by the brief), in the chassis plane;
         yaw -135 deg so that the limb's x axis points radially outward -->
    <origin xyz="-0.1060660172 -0.1060660172 0" rpy="0 0 -2.3561944902"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published (paper); +-1.2 rad (69 deg) either side of radial: chosen, keeps the
         limb clear of its neighbours (90 deg apart) in all but extreme elbow poses; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="rr_upper">
    <inertial>
      <!-- CoM at the middle of the 0.20 m link (uniform box) -->
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.30 kg: chosen (structure + elbow actuator) -->
      <mass value="0.30"/>
      <!-- box 0.20 x 0.04 x 0.03 m: Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12 -->
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="0.0010225" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <!-- 0.20 m long (chosen), 0.04 m wide, 0.03 m thick (chosen) -->
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="rr_elbow" type="revolute">
    <parent link="rr_upper"/>
    <child link="rr_fore"/>
    <!-- 0.20 m along the upper link (chosen length) -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis normal to the chassis plane (published: two of the three axes are) -->
    <axis xyz="0 0 1"/>
    <!-- effort 3 N*m: published; +-2.2 rad (126 deg): chosen, the forearm folds back until it nearly
         meets the upper link; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-2.2" upper="2.2"/>
  </joint>
  <link name="rr_fore">
    <inertial>
      <!-- CoM at the middle of the 0.18 m box (uniform) -->
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- 0.25 kg: chosen (structure; the wrist actuator is counted in the hand) -->
      <mass value="0.25"/>
      <!-- box 0.18 x 0.04 x 0.03 m (formulas as above) -->
      <inertia ixx="5.20833e-05" ixy="0" ixz="0" iyy="0.00069375" iyz="0" izz="0.000708333"/>
    </inertial>
    <visual>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.20 m joint to joint (chosen); its box stops 0.02 m short of the wrist axis
           so that the finger, which swings about that axis, does not touch it -->
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="rr_wrist" type="revolute">
    <parent link="rr_fore"/>
    <child link="rr_hand"/>
    <!-- 0.20 m along the forearm (chosen length), in the chassis plane -->
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <!-- axis in the chassis plane, perpendicular to the forearm (published: the third axis is not
         normal to the plane; its exact direction is chosen); +y of the forearm, so +q swings the
         finger tip inward -->
    <axis xyz="0 1 0"/>
    <!-- effort 3 N*m: published; +-1.2 rad: chosen, beyond about +1.3 rad the finger would hit the
         forearm; 1.0 rad/s: chosen -->
    <limit effort="3" velocity="1.0" lower="-1.2" upper="1.2"/>
  </joint>
  <link name="rr_hand">
    <inertial>
      <!-- CoM on the wrist axis (actuator housing centred on it) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.15 kg: chosen (wrist actuator) -->
      <mass value="0.15"/>
      <!-- solid cylinder r = 0.02, h = 0.05 along y (the wrist axis): Iyy = m r^2/2,
           Ixx = Izz = m(3r^2+h^2)/12 -->
      <inertia ixx="4.625e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="4.625e-05"/>
    </inertial>
    <visual>
      <!-- cylinder axis turned from z onto y (the wrist axis) -->
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.02" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="rr_finger_joint" type="fixed">
    <parent link="rr_hand"/>
    <child link="rr_finger"/>
    <!-- finger 0.08 m long (chosen) along -z of the hand: at q = 0 the tip is 0.08 m below the
         chassis plane. The finger frame keeps the hand's axes; its ORIGIN IS THE TIP (contact point). -->
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <link name="rr_finger">
    <inertial>
      <!-- CoM at the middle of the finger rod, 0.04 m back from the tip toward the wrist -->
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <!-- 0.05 kg: chosen (rod + rubber tip) -->
      <mass value="0.05"/>
      <!-- solid cylinder r = 0.006, h = 0.08, axis z (the sphere tip is folded into it) -->
      <inertia ixx="2.71167e-05" ixy="0" ixz="0" iyy="2.71167e-05" iyz="0" izz="9e-07"/>
    </inertial>
    <visual>
      <!-- rod from 0.01 m to 0.08 m behind the tip -->
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </visual>
    <visual>
      <!-- tip sphere r = 0.01 (chosen), centred 0.01 m behind the tip so that its apex IS the tip:
           the contact point lies on the sphere's surface, the sphere does not dig into the hold -->
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

</robot>
