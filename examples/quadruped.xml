<!-- A small quadruped for ite's "your own robot" path (docs/mujoco.md): a 0.3 m torso, four
     two-joint legs swinging in the sagittal plane, position-controlled hips and knees.
     Forward is +x. Used with examples/quadruped.toml:
       ite eval --robot mjcf:examples/quadruped.xml --robot-config examples/quadruped.toml ... -->
<mujoco model="quadruped">
  <compiler angle="radian"/>
  <option timestep="0.005" integrator="Euler"/>
  <default>
    <joint type="hinge" axis="0 1 0" limited="true" damping="0.2" armature="0.005"/>
    <geom condim="3" friction="0.9 0.005 0.0001" contype="1" conaffinity="1"/>
    <position kp="12" ctrllimited="true" forcelimited="true" forcerange="-4 4"/>
  </default>
  <!-- how ite render draws it (no effect on the physics) -->
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.95 0.96 1"
             width="256" height="256"/>
    <texture name="checker" type="2d" builtin="checker" rgb1="0.78 0.78 0.74" rgb2="0.6 0.6 0.56"
             width="256" height="256"/>
    <material name="floor" texture="checker" texrepeat="5 5" texuniform="true"/>
  </asset>
  <worldbody>
    <light directional="true" pos="0 0 5" dir="-0.3 -0.4 -1" castshadow="true"/>
    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="1" material="floor"/>
    <body name="torso" pos="0 0 0.27">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.15 0.08 0.025" mass="2.0" contype="0" conaffinity="1"
            rgba="0.2 0.38 0.75 1"/>
      <body name="fl_thigh" pos="0.12 0.1 0">
        <joint name="fl_hip" range="-0.9 0.9"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.018" mass="0.15" contype="0"/>
        <body name="fl_shin" pos="0 0 -0.12">
          <joint name="fl_knee" range="-1.4 0.3"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.11" size="0.014" mass="0.08" contype="0"/>
          <geom name="fl_foot" type="sphere" pos="0 0 -0.11" size="0.02" mass="0.02"/>
        </body>
      </body>
      <body name="fr_thigh" pos="0.12 -0.1 0">
        <joint name="fr_hip" range="-0.9 0.9"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.018" mass="0.15" contype="0"/>
        <body name="fr_shin" pos="0 0 -0.12">
          <joint name="fr_knee" range="-1.4 0.3"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.11" size="0.014" mass="0.08" contype="0"/>
          <geom name="fr_foot" type="sphere" pos="0 0 -0.11" size="0.02" mass="0.02"/>
        </body>
      </body>
      <body name="hl_thigh" pos="-0.12 0.1 0">
        <joint name="hl_hip" range="-0.9 0.9"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.018" mass="0.15" contype="0"/>
        <body name="hl_shin" pos="0 0 -0.12">
          <joint name="hl_knee" range="-0.3 1.4"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.11" size="0.014" mass="0.08" contype="0"/>
          <geom name="hl_foot" type="sphere" pos="0 0 -0.11" size="0.02" mass="0.02"/>
        </body>
      </body>
      <body name="hr_thigh" pos="-0.12 -0.1 0">
        <joint name="hr_hip" range="-0.9 0.9"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.12" size="0.018" mass="0.15" contype="0"/>
        <body name="hr_shin" pos="0 0 -0.12">
          <joint name="hr_knee" range="-0.3 1.4"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.11" size="0.014" mass="0.08" contype="0"/>
          <geom name="hr_foot" type="sphere" pos="0 0 -0.11" size="0.02" mass="0.02"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="fl_hip" joint="fl_hip" ctrlrange="-0.6 0.6"/>
    <position name="fl_knee" joint="fl_knee" ctrlrange="-0.9 0.1"/>
    <position name="fr_hip" joint="fr_hip" ctrlrange="-0.6 0.6"/>
    <position name="fr_knee" joint="fr_knee" ctrlrange="-0.9 0.1"/>
    <position name="hl_hip" joint="hl_hip" ctrlrange="-0.6 0.6"/>
    <position name="hl_knee" joint="hl_knee" ctrlrange="-0.1 0.9"/>
    <position name="hr_hip" joint="hr_hip" ctrlrange="-0.6 0.6"/>
    <position name="hr_knee" joint="hr_knee" ctrlrange="-0.1 0.9"/>
  </actuator>
</mujoco>
