# goal_behind: the goal lies behind the robot.
# A 12 m x 8 m room; the robot starts facing +x towards a wall 4 m ahead and the goal is
# 6 m behind it, slightly to the left, with a post (cylinder, r 0.2) 3 m behind the start,
# almost on the straight line. With the 270 degree laser the robot cannot see straight
# behind it at the start (a 90 degree blind cone to its rear), so it must turn towards the
# goal before it knows what is there. Checks turning in place from rest (max_omega,
# max_acc_omega, the rotation search), that the robot does not back blindly into the unseen
# sector, and the path around the post once it is seen.
version: 1
name: goal_behind
duration_s: 30
seed: 113
stuck_after_s: 10
world:
  obstacles:
    - {type: wall, points: [[-8, -4], [4, -4], [4, 4], [-8, 4], [-8, -4]], thickness: 0.1}
    - {type: cylinder, x: -3.0, y: 0.2, radius: 0.2}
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
goal: {x: -6.0, y: 0.5, tolerance: 0.3}
expect: reached
