# omni_robot: an omnidirectional base on a sideways slalom.
# drive: omni (the base can move sideways, max_vy 1 m/s by default). The robot starts
# facing +x in a 6 m x 8 m room; the goal is 5.4 m to its left (+y). Three 2.4 m x 0.3 m
# barriers stand across the way, 1.1 m apart, each shifted 0.7 m off the centre line,
# alternately to +x and -x (a 2.45 m opening on one side, 1.05 m on the other), so the
# short path zigzags. A differential robot has to turn to face each leg; an omni base can
# strafe and move diagonally with its heading barely changing (watch the yaw in
# --trace). Checks that the omni drive model is used end to end: the acceleration search
# over vx, vy and omega, the footprint check for sideways motion (the 0.508 x 0.430
# rectangle presents its long side when strafing), and that sideways speed respects
# max_vy.
version: 1
name: omni_robot
duration_s: 40
seed: 115
stuck_after_s: 12
world:
  obstacles:
    - {type: wall, points: [[-3, -1.5], [3, -1.5], [3, 6.5], [-3, 6.5], [-3, -1.5]], thickness: 0.1}
    - {type: box, x: 0.7, y: 1.3, size_x: 2.4, size_y: 0.3}
    - {type: box, x: -0.7, y: 2.7, size_x: 2.4, size_y: 0.3}
    - {type: box, x: 0.7, y: 4.1, size_x: 2.4, size_y: 0.3}
robot:
  drive: omni
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 0.0, y: 0.0, yaw: 0.0}
laser:
  beams: 360
  fov_deg: 360
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 0.0, y: 5.4, tolerance: 0.3}
expect: reached
