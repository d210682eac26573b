# doorway_oblique: the narrowest door, approached from well off its axis.
# Until the line-up of docs/algorithm.md §12.3 (narrow_lineup) it ended stuck in the door's mouth,
# facing the post 3 cm away, unable to turn in place or back up blind; now it is reached.
# A wall across a 7 m x 8 m room with one opening of 0.63 m = 2*l2 + 2*l_sec + 2 cells
# (l2 = 0.215 half width of the 0.430 m robot, l_sec = 0.05 default, cell 0.05 m), i.e.
# 0.10 m of room on each side of the robot. Same room as doorway.yaml, but the robot starts
# 1.5 m off the door's axis, only 2.5 m in front of the wall, so it must turn towards the
# door and line up with it before entering: a robot that cuts the corner diagonally
# jams its front corner against the door post. Checks the approach, not just the
# passage: in the narrow passage the robot heads only for way-points its body reaches
# straight and from which it can go on (a place in front of the door where it can turn, then
# through along the axis), and the laser does not see behind (270 degrees), so any backing up
# is along the track it came (backout_memory). As in doorway.yaml, checks that
# the obstacle ellipses with the default security distance still leave the door open in
# the grid (raise l_sec above ~0.1 and it closes), or that the narrow-passage fallback
# (l_sec_min) finds it, and that the robot slows down and passes without touching.
# The wall segments end 0.365 m from the axis; with half a thickness (0.05) beyond each
# end the free opening spans y = -0.315 .. 0.315.
version: 1
name: doorway_oblique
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
  start: {x: 1.0, y: -1.5, yaw: 0.0}
laser:
  beams: 720
  fov_deg: 270
  max_range: 10.0
  rate_hz: 10
  noise_std: 0.01
goal: {x: 5.8, y: 1.2, tolerance: 0.3}
expect: reached
