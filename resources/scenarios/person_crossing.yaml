# person_crossing: a person walks across the robot's path.
# An open 16 m x 12 m hall. The robot drives 12 m along y = 0; a person (a cylinder of
# radius 0.25 m) walks back and forth along x = 6 between y = -2.5 and y = 4 at 1.2 m/s from
# t = 0.5 s, so that it crosses y = 0 at t ~ 2.6 s, about 1.8 m in front of the robot. Checks
# that a moving obstacle is handled from the laser alone: that the memory (dropped when a
# newer beam passes through) leaves no wall of stale hits along the person's track, and that
# the robot slows and passes behind or beside the person without touching. The planner does
# not predict motion: timed so that the person walks into the robot's side (start at y = -2
# or -4 with this timing), the drive ends in a collision that only prediction could avoid.
version: 1
name: person_crossing
duration_s: 40
seed: 111
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-2, -6], [14, -6], [14, 6], [-2, 6], [-2, -6]], thickness: 0.1}
    - type: cylinder
      x: 6.0
      y: -2.5
      radius: 0.25
      motion: {waypoints: [[6, -2.5], [6, 4]], speed: 1.2, start_s: 0.5, loop: true}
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
