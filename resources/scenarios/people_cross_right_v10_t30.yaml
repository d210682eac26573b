# people_cross_right_v10_t30: a person crosses the robot's way from its right at 1 m/s.
# Failed until the planner learnt to evade (docs/algorithm.md §4.2): it stopped in the
# person's way and the person walked into it at 6.7 s, the robot standing; now, with
# `evade` (the default), it drives out of the way of the predicted disc and reaches the goal.
# An open 16 m x 12 m hall; the robot drives 12 m along y = 0 (x 0 -> 12). A person (a
# cylinder of radius 0.25 m) walks along x = 6 from y = -3 to y = 5.5 at 1 m/s from
# t = 0 s, reaching the robot's line at t = 3 s, and stands by the far wall. Checks
# that the robot keeps out of a moving person's way (slows, waits or passes behind) and
# never touches it at speed: the target is reached with no collision of its own fault.
version: 1
name: people_cross_right_v10_t30
duration_s: 40
seed: 303
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-2, -6], [14, -6], [14, 6], [-2, 6], [-2, -6]], thickness: 0.1}
    - type: cylinder
      x: 6
      y: -3
      radius: 0.25
      motion: {waypoints: [[6, 5.5]], speed: 1, start_s: 0, loop: false}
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
goal: {x: 12.0, y: 0.0, tolerance: 0.3}
expect: reached
