# Baxter (Rethink Robotics), right arm. Every value says where it comes from.
#
# Limits
# - position [rad]: URDF <limit lower/upper> of example-robot-data's baxter_description, the
#   same as Rethink's "Hardware Specifications" joint range tables.
# - velocity [rad/s]: Rethink's Hardware Specifications, maximum joint speeds: 2.0 for
#   s0-e1, 4.0 for w0-w2. (The URDF's <limit velocity> says 1.5 for s0-e1; the vendor's
#   figure is what the arm honours.)
# - acceleration [rad/s^2]: neither the URDF nor Rethink gives one. The MoveIt configuration
#   shipped with baxter_simulator (baxter_moveit_config/config/joint_limits.yaml) sets 1.0
#   rad/s^2 and other published configs 2.0: planner defaults chosen for safety, with which
#   the fastest 0.60 m line takes about 2 s or more, slower than most careful human
#   transports, while the paper's real Baxter followed careful profiles without delay. So the
#   arm honours more. We take what the effort limits allow: at the start configuration the
#   effort left after gravity over the joint inertia gives s0 28, s1 6.6 (s1 carries the arm
#   against gravity), e0 44, e1 58 and the wrist 160-370 rad/s^2; we keep 90% of it, capped
#   at 8 for s0-e1 and 16 for the wrist, a margin for the series-elastic actuators:
#   s0 8, s1 6, e0 8, e1 8, w0-w2 16.
#   Consequence: the fastest 0.60 m line takes about 1.0 s; careful human profiles (1.6 s on
#   average) fit, not-careful ones (1.1 s, peaks near 1 m/s, Baxter's quoted top speed) are
#   cut at their acceleration and speed peaks, as the paper found on the real robot.
# - effort [N m]: URDF <limit effort>: 50 for s0-e1, 15 for the wrist (Rethink's peak torques).
#
# Execution chain (robots/controllers/rsdk.py, robots/mujoco_model.py): the paper drove Baxter
# through MoveIt!, whose trajectories go to the RSDK joint trajectory action server
# (baxter_interface 1.2.0, joint_trajectory_action.py): 100 Hz, Bezier interpolation of the
# trajectory's points, default mode position_w_id (raw position commands plus an inverse-
# dynamics feed-forward of the interpolated point). Each joint is a series-elastic actuator:
# motor and link joined by a torsional spring.
# - kp/kv [N m/rad], [N m s/rad]: the servo on each motor. Rethink does not publish the
#   firmware's joint position gains; these are the only ones it publishes, the position
#   controllers of its Gazebo simulator (baxter_simulator, baxter_sim_hardware/config/
#   baxter_sim_controllers.yaml, right arm p and d; its small i terms are left out). They were
#   tuned for a rigid simulated arm, not for a motor behind a spring: see the README's
#   sensitivity figure.
# - spring [N m/rad]: not published by Rethink. 843 for the large joints (s0-e1) and 250 for
#   the wrist are the figures that circulate for Baxter's two SEA sizes; we could not find
#   them in a vendor document, so treat them as unpublished (README: sensitivity sweep).
# - spring_damping [N m s/rad]: not published; 1.0, the order of the joints' passive damping.
# - armature: the motor's reflected rotor inertia [kg m^2]; damping, friction: the gearbox's,
#   on the motor. Order-of-magnitude estimates, no published figures.
# Gravity is compensated at the links (Baxter's firmware always adds gravity compensation).
#
# Start configuration and planes: chosen by `gesto reach baxter --samples 600 --refine 150`
# (planning/workspace.py): random configurations within limits, each keeping its hand
# orientation and taken as the centre of all three lines; those that reach all three 0.60 m
# lines by IK are scored by the worst distance from a joint limit (fraction of the range)
# times the worst manipulability along the lines, and the best is refined by local search.
# This one keeps 26% of every joint's range free along all three lines, with the gripper
# pointing down, the hand 0.34 m in front, 0.47 m right of and 0.42 m below the base frame.
name: baxter
description: Rethink Robotics Baxter, right arm (s0 to w2), from example-robot-data.
urdf:
  source: example-robot-data
  model: baxter_description/urdf/baxter.urdf
end_effector_frame: right_gripper
locked: {}
joints:
  - {name: right_s0, lower: -1.70168, upper: 1.70168, velocity: 2.0, acceleration: 8.0, effort: 50.0, start: -0.084, kp: 700, kv: 100, damping: 1.0, armature: 0.1, friction: 0.5, spring: 843, spring_damping: 1.0}
  - {name: right_s1, lower: -2.147, upper: 1.047, velocity: 2.0, acceleration: 6.0, effort: 50.0, start: -0.001, kp: 10000, kv: 100, damping: 1.0, armature: 0.1, friction: 0.5, spring: 843, spring_damping: 1.0}
  - {name: right_e0, lower: -3.05418, upper: 3.05418, velocity: 2.0, acceleration: 8.0, effort: 50.0, start: 0.082, kp: 4500, kv: 1, damping: 1.0, armature: 0.1, friction: 0.5, spring: 843, spring_damping: 1.0}
  - {name: right_e1, lower: -0.05, upper: 2.618, velocity: 2.0, acceleration: 8.0, effort: 50.0, start: 1.728, kp: 5500, kv: 2, damping: 1.0, armature: 0.1, friction: 0.5, spring: 843, spring_damping: 1.0}
  - {name: right_w0, lower: -3.059, upper: 3.059, velocity: 4.0, acceleration: 16.0, effort: 15.0, start: -0.039, kp: 1000, kv: 0.01, damping: 0.3, armature: 0.02, friction: 0.1, spring: 250, spring_damping: 1.0}
  - {name: right_w1, lower: -1.5708, upper: 2.094, velocity: 4.0, acceleration: 16.0, effort: 15.0, start: -0.087, kp: 900, kv: 0.01, damping: 0.3, armature: 0.02, friction: 0.1, spring: 250, spring_damping: 1.0}
  - {name: right_w2, lower: -3.059, upper: 3.059, velocity: 4.0, acceleration: 16.0, effort: 15.0, start: -0.729, kp: 1000, kv: 0.01, damping: 0.3, armature: 0.02, friction: 0.1, spring: 250, spring_damping: 1.0}
# Base frame: x forward, y left, z up. All three lines are 0.60 m, as in the paper.
planes:
  frontal: {direction: [0, 1, 0], length: 0.60}
  sagittal: {direction: [1, 0, 0], length: 0.60}
  oblique: {direction: [0.70710678, 0.70710678, 0], length: 0.60}
# The RSDK joint trajectory action server's defaults (joint_trajectory_action_server.py:
# --rate 100, --mode position_w_id; this release interpolates by Bezier only).
controller: {kind: rsdk_joint_trajectory_action, rate: 100.0, interpolation: bezier, feed_forward: inverse_dynamics}
simulation:
  timestep: 0.002  # [s], 500 Hz physics
  # Bounds of the seeded repetition-to-repetition changes (robots/simulation.py).
  perturbation: {gain: 0.10, friction: 0.30, start_offset: 0.001, sensor_noise: 0.0001}
