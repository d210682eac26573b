# blind_sectors: a laser with two blind sectors (mount posts) on a cluttered route.
# The 720-beam 270 degree laser returns nothing in [-100, -80] and [80, 100] degrees, where
# the posts of a mount block it: the robot cannot see what is straight beside it. The
# sectors go to the planner's blind_sectors parameter too, so those beams are skipped
# rather than read as free space. The route is a 3 m wide, 16 m long hallway with
# cylinders (posts, r 0.2) alternately left and right of the centre line and two low
# boxes, so the robot keeps passing obstacles at its sides, exactly in the blind sectors.
# Checks that the grid memory (memory, 3 s) keeps obstacles that have moved into a blind
# sector, that beams in a blind sector do not clear them, and that the footprint check
# and turns near an obstacle beside the robot stay collision-free.
version: 1
name: blind_sectors
duration_s: 60
seed: 116
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-1.5, -1.5], [16.5, -1.5], [16.5, 1.5], [-1.5, 1.5], [-1.5, -1.5]], thickness: 0.1}
    - {type: cylinder, x: 2.0, y: 0.6, radius: 0.2}
    - {type: cylinder, x: 4.0, y: -0.6, radius: 0.2}
    - {type: box, x: 6.0, y: 0.9, size_x: 0.8, size_y: 1.1}
    - {type: cylinder, x: 8.0, y: -0.6, radius: 0.2}
    - {type: cylinder, x: 9.5, y: 0.7, radius: 0.2}
    - {type: box, x: 11.0, y: -0.9, size_x: 0.8, size_y: 1.1}
    - {type: cylinder, x: 12.5, y: 0.5, radius: 0.2}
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
  blind_sectors_deg: [[-100, -80], [80, 100]]
goal: {x: 15.0, y: 0.0, tolerance: 0.3}
expect: reached
