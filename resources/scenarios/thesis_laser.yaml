# thesis_laser: the thesis robot's laser, 180 beams over 180 degrees, on an office route.
# One beam per degree over the front half only: nothing is seen behind the robot or at
# more than 90 degrees to its side, and beams are 1 degree apart (17 cm at 10 m, so thin
# obstacles far away can fall between beams). The route leaves a 6 m x 5 m room through a
# 0.9 m door in its right wall, runs 7 m up a 2 m wide corridor and turns through a
# second 0.9 m door into another room, where the goal stands beside a cabinet. Checks the
# planner with a sparse, front-only scan: turns through doors, where the wall beside and
# behind the robot must come from the grid memory, and whether the defaults tuned for the
# 720-beam laser still hold (memory, l_sec, range_cutoff).
version: 1
name: thesis_laser
duration_s: 90
seed: 118
stuck_after_s: 20
world:
  obstacles:
    # room A (start): x 0 .. 6, y 0 .. 5, door in its right wall at y = 2.5
    - {type: wall, points: [[6, 3.0], [6, 5], [0, 5], [0, 0], [8, 0], [8, 9.5]], thickness: 0.1}
    - {type: wall, points: [[6, 2.0], [6, 0]], thickness: 0.1}
    # corridor x 6 .. 8 up to y = 12; room B x 8 .. 14, y 8 .. 12, door at y = 10 in x = 8
    - {type: wall, points: [[6, 5], [6, 12], [14, 12], [14, 8], [8, 8]], thickness: 0.1}
    - {type: wall, points: [[8, 10.5], [8, 12]], thickness: 0.1}
    # furniture
    - {type: box, x: 2.0, y: 4.2, size_x: 1.6, size_y: 0.8}
    - {type: box, x: 4.5, y: 1.0, size_x: 0.8, size_y: 0.8}
    - {type: box, x: 12.8, y: 11.4, size_x: 1.6, size_y: 0.6}
    - {type: cylinder, x: 7.5, y: 6.5, radius: 0.15}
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
  beams: 180
  fov_deg: 180
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 12.5, y: 10.0, tolerance: 0.3}
expect: reached
