# office: room to room through an office floor.
# A 16 m x 10 m floor: a 2 m wide corridor (y = 0 .. 2) between four rooms below and four
# above, each 4 m wide with a 0.9 m door onto the corridor, plus some furniture (desks,
# a cabinet). The robot starts in the lower-left room facing away from its door and must
# leave through that door, follow the corridor for ~10 m and enter the upper-right room
# through its door, to a goal beside a desk. The goal is 13 m away as the crow flies but
# well outside the 10 m local grid at the start, so this checks the local-target
# hand-over, that the global route picks the right doors (the other doors lead into dead
# rooms), turning through 0.9 m doors at moderate speed, and holding speed in the corridor.
# Wall segments end 0.5 m either side of a door's centre: 1.0 m minus the 0.1 m thickness
# leaves a 0.9 m opening.
version: 1
name: office
duration_s: 90
seed: 104
stuck_after_s: 20
world:
  obstacles:
    # outer walls
    - {type: wall, points: [[0, -4], [16, -4], [16, 6], [0, 6], [0, -4]], thickness: 0.1}
    # lower corridor wall (y = 0), doors at x = 3, 7, 11, 15
    - {type: wall, points: [[0, 0], [2.5, 0]], thickness: 0.1}
    - {type: wall, points: [[3.5, 0], [6.5, 0]], thickness: 0.1}
    - {type: wall, points: [[7.5, 0], [10.5, 0]], thickness: 0.1}
    - {type: wall, points: [[11.5, 0], [14.5, 0]], thickness: 0.1}
    # upper corridor wall (y = 2), doors at x = 1, 5, 9, 13
    - {type: wall, points: [[1.5, 2], [4.5, 2]], thickness: 0.1}
    - {type: wall, points: [[5.5, 2], [8.5, 2]], thickness: 0.1}
    - {type: wall, points: [[9.5, 2], [12.5, 2]], thickness: 0.1}
    - {type: wall, points: [[13.5, 2], [16, 2]], thickness: 0.1}
    # room dividers
    - {type: wall, points: [[4, -4], [4, 0]], thickness: 0.1}
    - {type: wall, points: [[8, -4], [8, 0]], thickness: 0.1}
    - {type: wall, points: [[12, -4], [12, 0]], thickness: 0.1}
    - {type: wall, points: [[4, 2], [4, 6]], thickness: 0.1}
    - {type: wall, points: [[8, 2], [8, 6]], thickness: 0.1}
    - {type: wall, points: [[12, 2], [12, 6]], thickness: 0.1}
    # furniture
    - {type: box, x: 1.0, y: -3.2, size_x: 1.6, size_y: 0.8}            # desk, start room
    - {type: box, x: 3.6, y: -2.0, size_x: 0.6, size_y: 1.2}            # cabinet, start room
    - {type: box, x: 6.0, y: -3.0, size_x: 1.6, size_y: 0.8}            # desk
    - {type: box, x: 10.0, y: 4.6, size_x: 1.6, size_y: 0.8}            # desk
    - {type: box, x: 14.5, y: 5.2, size_x: 1.6, size_y: 0.8}            # desk, goal room
    - {type: cylinder, x: 15.3, y: 3.2, radius: 0.3}                    # plant, goal room
robot:
  drive: differential
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 2.0, y: -1.8, yaw: -1.57}
laser:
  beams: 720
  fov_deg: 270
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 14.0, y: 4.2, tolerance: 0.3}
expect: reached
