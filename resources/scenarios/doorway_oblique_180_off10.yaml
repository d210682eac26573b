# doorway_oblique_180_off10: doorway_oblique's room and robot (the 0.43 m x 0.508 m Jackal, a 0.63 m
# door: 0.10 m of room on each side), the robot starts 1.0 m off the door's axis (right of it), 180 degree laser. Stuck before
# the swept-track memory (backout_memory=0): it wedges and can only back out along the track
# it came; reached with it.
# Checks the line-up before a narrow door (docs/algorithm.md §12.3) and backing out along
# the swept track where the laser does not see (§12.4), without touching the posts.
version: 1
name: doorway_oblique_180_off10
duration_s: 90
seed: 117
stuck_after_s: 20
world:
  obstacles:
    - {type: wall, points: [[0, -4], [7, -4], [7, 4], [0, 4], [0, -4]], thickness: 0.1}
    - {type: wall, points: [[3.5, -4], [3.5, -0.365]], thickness: 0.1}
    - {type: wall, points: [[3.5, 0.365], [3.5, 4]], thickness: 0.1}
robot:
  drive: differential
  length: 0.508
  width: 0.430
  max_v: 2.0
  max_omega: 3.0
  max_acc_v: 2.0
  max_acc_omega: 4.0
  start: {x: 1.0, y: -1.0, yaw: 0.0}
laser:
  beams: 360
  fov_deg: 180
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 5.8, y: 1.2, tolerance: 0.3}
expect: reached
