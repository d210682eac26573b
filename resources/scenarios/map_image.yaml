# map_image: the world read from an occupancy image (world.map) instead of shapes.
# maps/two_rooms.pgm is an 80 x 60 pixel ASCII PGM at 0.1 m per pixel (8 m x 6 m, origin
# at its lower-left corner): a border wall, a middle wall from the floor to y = 4.4 that
# leaves a 1.4 m opening at the top, a 0.8 m pillar in the right room and a partition
# hanging from the top wall in the left room (2 m wide passage beneath it). The robot
# starts in the lower left and the goal is in the lower right, right behind the middle
# wall, so the way leads up, through the opening and back down past the pillar. Checks
# the map_server-style reader (resolution, origin, occupied_thresh, the PGM row order:
# the first row is the top) and the planner on pixel-staircase walls, and it is the
# template for driving in recorded maps.
version: 1
name: map_image
duration_s: 60
seed: 119
stuck_after_s: 15
world:
  map:
    image: maps/two_rooms.pgm
    resolution: 0.1
    origin: [0.0, 0.0, 0.0]
    occupied_thresh: 0.65
robot:
  drive: differential
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 1.0, y: 1.0, yaw: 0.0}
laser:
  beams: 720
  fov_deg: 270
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 5.0, y: 1.0, tolerance: 0.3}
expect: reached
