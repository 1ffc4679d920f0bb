<?xml version="1.0"?>
<!--
  free_flyer.urdf : Stanford's planar Free-Flyer (Aerospace Robotics Lab) as used for the chimney
  climb of the CFC paper (shared/seed), for `climb`.

  Sources.
  PUBLISHED (the CFC paper): the robot floats on an air cushion on a horizontal granite table
    (planar: x, y, yaw); it has two two-link arms; each arm ends in a rubber wheel on a bearing;
    gravity is simulated by a weight hanging over the table edge on a pulley; chimney climb between
    vertical walls whose holds have a 45 deg half-angle.
  GIVEN BY THE BRIEF: base disc radius 0.25 m; links 0.30 m; wheel radius about 0.03 m; 5 N*m
    joint torque limits.
  CHOSEN here (not published):
    * base mass 10.0 kg (disc of thickness 0.10 m: structure, air tanks, batteries, computer and the
      two shoulder actuators); upper links 0.55 kg (link + elbow actuator), forearms 0.35 kg,
      wheels 0.10 kg. Total = 10.0 + 2 x (0.55 + 0.35 + 0.10) = 12.0 kg.
      The mass barely matters to the statics: only the hanging weight loads the robot in the plane
      (the table carries the real weight), so a hold set gives `gravity: [0, -F/m_total, 0]` with
      F the hanging weight's pull (see holds/chimney.yaml).
    * inertias of uniform solid primitives = the collision shapes, CoM at the centroid:
      box a(x) b(y) c(z): Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12;
      solid cylinder radius r, length h along z: Ixx = Iyy = m(3r^2+h^2)/12, Izz = m r^2/2.
    * velocity limits 2.0 rad/s (chosen).

  Frames and naming (fixed; code and tests depend on them).
    * `world` => base_planar (planar, axis z) => `base`: the base moves in the table (x-y) plane and
      turns about z. Base front = +x, left = +y.
    * arms mounted on the base rim (radius 0.25 m) at +90 deg (left, base +y) and -90 deg (right,
      base -y), in the base plane z = 0. Each arm frame has x pointing radially outward at q = 0.
      With the base at yaw = +pi/2 (front = world +y = "up" the chimney) the left arm reaches to
      world -x and the right arm to world +x: the chimney walls are x = -d and x = +d.
    * arm A in {left, right}: A_shoulder (revolute z, at the rim) -> A_upper (0.30 m)
                              A_elbow    (revolute z, 0.30 m out) -> A_fore  (0.30 m)
                              A_wheel_joint (fixed, 0.30 m out)   -> A_wheel
      The ORIGIN of A_wheel is the WHEEL CENTRE = the contact point (point-contact model). Because
      the wheel turns freely on its bearing it cannot carry friction along the hold face; the paper
      seats it in a V-shaped hold whose two faces' normals are the two edges of the friction
      cone: a 90 deg V gives the 45 deg half-angle, i.e. an exact 2-edge cone with mu = 1.
    * ZERO CONFIGURATION: both arms straight and radial (left along base +y, right along base -y).
      Positive angles are counter-clockwise seen from +z.
-->
<robot name="free_flyer">

  <!-- the table: fixed world frame, no mass -->
  <link name="world"/>

  <joint name="base_planar" type="planar">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <!-- plane normal = table normal (published: planar air-cushion motion) -->
    <axis xyz="0 0 1"/>
  </joint>

  <link name="base">
    <inertial>
      <!-- CoM at the disc centre (chosen: symmetric) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 10.0 kg: chosen (see header) -->
      <mass value="10.0"/>
      <!-- solid cylinder r = 0.25, h = 0.10, axis z -->
      <inertia ixx="0.164583" ixy="0" ixz="0" iyy="0.164583" iyz="0" izz="0.3125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- radius 0.25 m: given; thickness 0.10 m: chosen -->
      <geometry><cylinder radius="0.25" length="0.10"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.25" length="0.10"/></geometry>
    </collision>
  </link>

  <!-- ============================== left arm ============================== -->
  <joint name="left_shoulder" type="revolute">
    <parent link="base"/>
    <child link="left_upper"/>
    <!-- on the base rim: radius 0.25 m (given) at +90 deg (chosen layout, see header); yaw +90 deg
         so that the arm's x axis points radially outward -->
    <origin xyz="0 0.25 0" rpy="0 0 1.5707963268"/>
    <axis xyz="0 0 1"/>
    <!-- effort 5 N*m: given; +-1.6 rad: chosen, a little past tangent to the rim either way;
         2.0 rad/s: chosen -->
    <limit effort="5" velocity="2.0" lower="-1.6" upper="1.6"/>
  </joint>
  <link name="left_upper">
    <inertial>
      <!-- CoM at the middle of the 0.30 m link (uniform box) -->
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <!-- 0.55 kg: chosen (link + elbow actuator) -->
      <mass value="0.55"/>
      <!-- box 0.30 x 0.04 x 0.03 m -->
      <inertia ixx="0.000114583" ixy="0" ixz="0" iyy="0.00416625" iyz="0" izz="0.00419833"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <!-- 0.30 m long (given), 0.04 x 0.03 m section (chosen) -->
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="left_elbow" type="revolute">
    <parent link="left_upper"/>
    <child link="left_fore"/>
    <!-- 0.30 m along the upper link (given) -->
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- effort 5 N*m: given; +-2.5 rad (143 deg): chosen, folds back until the links nearly touch;
         2.0 rad/s: chosen -->
    <limit effort="5" velocity="2.0" lower="-2.5" upper="2.5"/>
  </joint>
  <link name="left_fore">
    <inertial>
      <!-- CoM at the middle of the 0.27 m box (uniform) -->
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <!-- 0.35 kg: chosen -->
      <mass value="0.35"/>
      <!-- box 0.27 x 0.04 x 0.03 m -->
      <inertia ixx="7.29167e-05" ixy="0" ixz="0" iyy="0.0021525" iyz="0" izz="0.00217292"/>
    </inertial>
    <visual>
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.30 m elbow to wheel centre (given); its box stops at the wheel rim -->
      <geometry><box size="0.27 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <geometry><box size="0.27 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="left_wheel_joint" type="fixed">
    <parent link="left_fore"/>
    <child link="left_wheel"/>
    <!-- wheel centre at the end of the 0.30 m forearm (given). The wheel's spin on its bearing is
         not modelled (fixed joint); its ORIGIN IS THE WHEEL CENTRE (contact point). -->
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.10 kg: chosen (rubber wheel + bearing + axle) -->
      <mass value="0.10"/>
      <!-- solid cylinder r = 0.03, h = 0.02, axis z (the wheel axle is normal to the table) -->
      <inertia ixx="2.58333e-05" ixy="0" ixz="0" iyy="2.58333e-05" iyz="0" izz="4.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- radius 0.03 m (given, "about 0.03"), width 0.02 m (chosen) -->
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>

  <!-- ============================== right arm ============================== -->
  <joint name="right_shoulder" type="revolute">
    <parent link="base"/>
    <child link="right_upper"/>
    <!-- on the base rim: radius 0.25 m (given) at -90 deg (chosen layout, see header); yaw -90 deg
         so that the arm's x axis points radially outward -->
    <origin xyz="0 -0.25 0" rpy="0 0 -1.5707963268"/>
    <axis xyz="0 0 1"/>
    <!-- effort 5 N*m: given; +-1.6 rad: chosen, a little past tangent to the rim either way;
         2.0 rad/s: chosen -->
    <limit effort="5" velocity="2.0" lower="-1.6" upper="1.6"/>
  </joint>
  <link name="right_upper">
    <inertial>
      <!-- CoM at the middle of the 0.30 m link (uniform box) -->
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <!-- 0.55 kg: chosen (link + elbow actuator) -->
      <mass value="0.55"/>
      <!-- box 0.30 x 0.04 x 0.03 m -->
      <inertia ixx="0.000114583" ixy="0" ixz="0" iyy="0.00416625" iyz="0" izz="0.00419833"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <!-- 0.30 m long (given), 0.04 x 0.03 m section (chosen) -->
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="right_elbow" type="revolute">
    <parent link="right_upper"/>
    <child link="right_fore"/>
    <!-- 0.30 m along the upper link (given) -->
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- effort 5 N*m: given; +-2.5 rad (143 deg): chosen, folds back until the links nearly touch;
         2.0 rad/s: chosen -->
    <limit effort="5" velocity="2.0" lower="-2.5" upper="2.5"/>
  </joint>
  <link name="right_fore">
    <inertial>
      <!-- CoM at the middle of the 0.27 m box (uniform) -->
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <!-- 0.35 kg: chosen -->
      <mass value="0.35"/>
      <!-- box 0.27 x 0.04 x 0.03 m -->
      <inertia ixx="7.29167e-05" ixy="0" ixz="0" iyy="0.0021525" iyz="0" izz="0.00217292"/>
    </inertial>
    <visual>
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <!-- the forearm is 0.30 m elbow to wheel centre (given); its box stops at the wheel rim -->
      <geometry><box size="0.27 0.04 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.135 0 0" rpy="0 0 0"/>
      <geometry><box size="0.27 0.04 0.03"/></geometry>
    </collision>
  </link>

  <joint name="right_wheel_joint" type="fixed">
    <parent link="right_fore"/>
    <child link="right_wheel"/>
    <!-- wheel centre at the end of the 0.30 m forearm (given). The wheel's spin on its bearing is
         not modelled (fixed joint); its ORIGIN IS THE WHEEL CENTRE (contact point). -->
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 0.10 kg: chosen (rubber wheel + bearing + axle) -->
      <mass value="0.10"/>
      <!-- solid cylinder r = 0.03, h = 0.02, axis z (the wheel axle is normal to the table) -->
      <inertia ixx="2.58333e-05" ixy="0" ixz="0" iyy="2.58333e-05" iyz="0" izz="4.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- radius 0.03 m (given, "about 0.03"), width 0.02 m (chosen) -->
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>

</robot>
