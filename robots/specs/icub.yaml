# iCub (v2.5, icub-models' iCubGazeboV2_5), torso and right arm: the chain iCub's own
# Cartesian controller uses. Every value says where it comes from.
#
# Limits
# - position [rad]: URDF <limit lower/upper>, the same as the iCub firmware's jntPosMin /
#   jntPosMax in robotology/robots-configuration.
# - velocity [rad/s]: the URDF's 5e4 rad/s are placeholders, and the firmware's jntVelMax
#   (1000 deg/s in robots-configuration's right_arm files) is a fault threshold, not a motion
#   limit. We take 100 deg/s (1.745 rad/s) for the arm, the joint speed bound iCub's software
#   and simulator use for arm and head joints, and 1.0 rad/s for the torso, which carries the
#   upper body (an engineering choice; no published figure).
# - acceleration [rad/s^2]: no published figure. At the start configuration the effort below
#   over the joint inertia allows 35-92 rad/s^2 at the torso and 90-430 at the arm; we take
#   4.0 for the torso and 8.0 for the arm, the ranges iCub's minimum-jerk controller produces
#   for human-speed reaching with a 0.3-0.5 s trajectory time.
# - effort [N m]: the URDF's 5e4 are placeholders. The torso and shoulder use the same
#   brushless-motor-plus-harmonic-drive class as the legs, whose URDF efforts are 37 N m; we
#   take 37 for the torso, 20 for the shoulder and elbow (cable-driven through the shoulder
#   differential) and 2 for the tendon-driven wrist. Estimates, used for the torque check.
#
# Execution chain (robots/controllers/icub.py): iCub's Cartesian controller (icub-main,
# ServerCartesianController.cpp, MultiRefMinJerkCtrl in iKinInv.cpp, minJerkCtrl.cpp) at its
# 10 ms period, streaming position-direct set-points to the joint servos.
# - kp/kv [N m/rad], [N m s/rad]: the joint position PIDs of the same model's simulator, as
#   shipped with icub-models (share/iCub/conf/gazebo_icub_torso.ini and
#   gazebo_icub_right_arm_no_hand_for_no_hand_model.ini, [POSITION_CONTROL], metric_units,
#   N m/deg converted to N m/rad: torso yaw 1.745 -> 99.98, roll and pitch 20 -> 1145.9; kd
#   1.0 -> 57.3 (yaw), 0.174 -> 9.97; arm 1.745 -> 99.98 and 0.174 -> 9.97, wrist yaw kd 0;
#   their ki are left out). The real robot's firmware gains (robots-configuration) are in
#   motor units for its current loops and are not a joint torque PID we could use.
# - damping, armature and friction are order-of-magnitude estimates (no published figures).
#
# Start configuration: chosen by `gesto reach icub --samples 1500 --refine 150 --seed 1`
# (planning/workspace.py, see baxter.yaml): 165 of 1500 random configurations reached
# 0.30 m in all three directions with the hand orientation held; the best keeps 14% of
# every joint's range free, leaning the torso 32 degrees forward, the hand 0.29 m in front,
# 0.23 m right of and 0.15 m below the waist (root_link).
# Plane lengths: from that centre the arm reaches 0.42 m frontal, 0.42 m sagittal and
# 0.54 m oblique lines (binary search by IK); we take 0.30, 0.27 and 0.33 m, about two
# thirds of each, ordered like the paper's iCub (oblique longest, sagittal shortest).
name: icub
description: iCub (v2.5), torso and right arm, from icub-models.
urdf:
  source: icub-models
  model: iCubGazeboV2_5
end_effector_frame: r_hand_dh_frame
locked: {}
joints:
  - {name: torso_pitch, lower: -0.34907, upper: 1.22173, velocity: 1.0, acceleration: 4.0, effort: 37.0, start: 0.557, kp: 1145.9, kv: 9.97, damping: 1.0, armature: 0.05, friction: 0.2}
  - {name: torso_roll, lower: -0.5236, upper: 0.5236, velocity: 1.0, acceleration: 4.0, effort: 37.0, start: -0.0621, kp: 1145.9, kv: 9.97, damping: 1.0, armature: 0.05, friction: 0.2}
  - {name: torso_yaw, lower: -0.87266, upper: 0.87266, velocity: 1.0, acceleration: 4.0, effort: 37.0, start: -0.1254, kp: 99.98, kv: 57.3, damping: 1.0, armature: 0.05, friction: 0.2}
  - {name: r_shoulder_pitch, lower: -1.66679, upper: 0.17453, velocity: 1.745, acceleration: 8.0, effort: 20.0, start: -0.4813, kp: 99.98, kv: 9.97, damping: 0.3, armature: 0.02, friction: 0.1}
  - {name: r_shoulder_roll, lower: 0.0, upper: 2.80649, velocity: 1.745, acceleration: 8.0, effort: 20.0, start: 0.8295, kp: 99.98, kv: 9.97, damping: 0.3, armature: 0.02, friction: 0.1}
  - {name: r_shoulder_yaw, lower: -0.64577, upper: 1.39626, velocity: 1.745, acceleration: 8.0, effort: 20.0, start: 0.4988, kp: 99.98, kv: 9.97, damping: 0.3, armature: 0.02, friction: 0.1}
  - {name: r_elbow, lower: 0.2618, upper: 1.85005, velocity: 1.745, acceleration: 8.0, effort: 20.0, start: 0.7817, kp: 99.98, kv: 9.97, damping: 0.3, armature: 0.02, friction: 0.1}
  - {name: r_wrist_prosup, lower: -1.0472, upper: 1.0472, velocity: 1.745, acceleration: 8.0, effort: 2.0, start: -0.3716, kp: 99.98, kv: 9.97, damping: 0.05, armature: 0.005, friction: 0.02}
  - {name: r_wrist_pitch, lower: -1.39626, upper: 0.43633, velocity: 1.745, acceleration: 8.0, effort: 2.0, start: -0.6788, kp: 99.98, kv: 9.97, damping: 0.05, armature: 0.005, friction: 0.02}
  - {name: r_wrist_yaw, lower: -0.34907, upper: 0.43633, velocity: 1.745, acceleration: 8.0, effort: 2.0, start: 0.0323, kp: 99.98, kv: 0.0, damping: 0.05, armature: 0.005, friction: 0.02}
# Root frame: x backward, y right, z up (iCub's convention). Frontal is left-right, sagittal
# forward-backward, oblique halfway.
planes:
  frontal: {direction: [0, 1, 0], length: 0.30}
  sagittal: {direction: [1, 0, 0], length: 0.27}
  oblique: {direction: [0.70710678, 0.70710678, 0], length: 0.33}
# The paper set the execution time of each sub-step to the dataset's period, 1/22 s; the
# controller raises any trajectory time below 10 periods to 0.1 s
# (MultiRefMinJerkCtrl::set_execTime), so 0.1 s is what runs (robots/controllers/icub.py).
controller: {kind: icub_cartesian_controller, rate: 100.0, trajectory_time: 0.04545}
simulation:
  timestep: 0.002  # [s], 500 Hz physics
  perturbation: {gain: 0.10, friction: 0.30, start_offset: 0.001, sensor_noise: 0.0001}
