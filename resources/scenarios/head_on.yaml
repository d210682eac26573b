# head_on: an obstacle comes straight at the robot along its path.
# A 4 m wide hallway (walls at y = +-2), 20 m long. A cylinder of radius 0.3 m (another
# robot, a slow walker) starts at x = 14 on the robot's line and moves towards it along
# y = 0 at 0.5 m/s until x = -2; the robot starts at x = 0 and drives to x = 15. They meet
# around x ~ 11 after ~6 s. There is 1.4 m of room on each side of the obstacle to dodge.
# Checks that an approaching obstacle is avoided in time (the robot must leave the line,
# not wait for the obstacle to turn away, and must not be hit head-on), that replanning
# keeps up with an obstacle whose remembered hits move, and that the robot returns to the
# line and reaches the goal after passing.
version: 1
name: head_on
duration_s: 40
seed: 112
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-3, -2], [17, -2], [17, 2], [-3, 2], [-3, -2]], thickness: 0.1}
    - type: cylinder
      x: 14.0
      y: 0.0
      radius: 0.3
      motion: {waypoints: [[14, 0], [-2, 0]], speed: 0.5, start_s: 0.0, loop: false}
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
goal: {x: 15.0, y: 0.0, tolerance: 0.3}
expect: reached
