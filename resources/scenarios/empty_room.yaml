# empty_room: the baseline drive.
# An empty 10 m x 8 m walled room; the robot starts in one corner and drives to the
# opposite one, 8.6 m away diagonally. Nothing is in the way, so the robot should go about
# straight at (close to) full speed and stop inside the tolerance with no replans or
# escapes. A tuner compares time and path length here with the straight-line optimum
# (about 8.6 m, a bit over 5 s) to see what the obstacle ellipses and the acceleration
# search cost when there is nothing to avoid; a regression here breaks everything else.
version: 1
name: empty_room
duration_s: 30
seed: 101
stuck_after_s: 10
world:
  obstacles:
    - {type: wall, points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], thickness: 0.1}
robot:
  drive: differential
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 1.5, y: 1.5, yaw: 0.0}
laser:
  beams: 720
  fov_deg: 270
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 8.5, y: 6.5, tolerance: 0.3}
expect: reached
