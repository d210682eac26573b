# long_hallway: top speed in a long straight corridor.
# A 30 m long, 2 m wide hallway (walls at y = +-1, closed at both ends). The robot starts
# at one end and drives to the other, 28 m away. With 0.78 m of room on each side the
# robot should reach and hold max_v (2 m/s) most of the way (ideal time ~15 s) and brake
# in time before the closed end. A tuner learns how much the velocity-stretched ellipses
# (k_v), the grid shift and the local-target hand-over slow a fast straight run down, and
# whether the robot weaves between the walls at speed.
version: 1
name: long_hallway
duration_s: 40
seed: 102
stuck_after_s: 10
world:
  obstacles:
    - {type: wall, points: [[-1, -1], [31, -1], [31, 1], [-1, 1], [-1, -1]], thickness: 0.1}
robot:
  drive: differential
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 0.0, y: 0.0, yaw: 0.0}
laser:
  beams: 720
  fov_deg: 270
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 28.0, y: 0.0, tolerance: 0.3}
expect: reached
