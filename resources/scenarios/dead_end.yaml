# dead_end: a closed corridor between the robot and its goal (turn back and go round).
# The robot starts inside a 2 m wide, 6 m long corridor (x = -1 .. 5, walls at y = +-1)
# facing its closed end at x = 5; the goal is 3 m beyond that end wall, in a 21 m x 12 m
# hall. The only way is back out of the open end (1 m behind the start, in the laser's
# unseen rear sector at first) and around the outside of the corridor, about 14 m in all.
# Checks that the planner gives up the way straight ahead once the end wall is seen, turns
# round in the corridor without touching it, and does not oscillate between the end wall
# and the open end (a longer corridor than the 10 m grid can hold is beyond a local
# planner: the way round is not in its grid). stuck_after_s is long to give the turn time.
version: 1
name: dead_end
duration_s: 150
seed: 106
stuck_after_s: 30
world:
  obstacles:
    - {type: wall, points: [[-7, -6], [14, -6], [14, 6], [-7, 6], [-7, -6]], thickness: 0.1}
    - {type: wall, points: [[-1, 1], [5, 1], [5, -1], [-1, -1]], thickness: 0.1}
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
goal: {x: 8.0, y: 0.0, tolerance: 0.3}
expect: reached
