# narrow_corridor: a long 0.8 m corridor with a right-angle bend.
# An L-shaped corridor, 0.8 m wide between the wall faces (0.185 m of room on each side
# of the 0.43 m robot), 7.5 m along x, then 5.5 m along y after a 90 degree bend. The
# robot's diagonal (0.666 m) fits the width, so it can turn on the spot at the bend, but
# a wide curve cannot. Checks sustained driving with little clearance: whether the default
# ellipses (l_sec, k_v, k_omega) leave the corridor open or the narrow-passage search must
# take over, the speed the planner dares (escape_v in narrow passages) and the turn at the
# bend without touching the inner corner.
version: 1
name: narrow_corridor
duration_s: 90
seed: 121
stuck_after_s: 20
world:
  obstacles:
    # corridor centre line: (-1, 0) -> (6, 0) -> (6, 5.5); wall centres 0.45 m off it
    - {type: wall, points: [[-1.5, 0.45], [5.55, 0.45], [5.55, 6]], thickness: 0.1}
    - {type: wall, points: [[-1.5, -0.45], [6.45, -0.45], [6.45, 6]], thickness: 0.1}
    - {type: wall, points: [[-1.5, -0.45], [-1.5, 0.45]], thickness: 0.1}
    - {type: wall, points: [[5.55, 6], [6.45, 6]], thickness: 0.1}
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
goal: {x: 6.0, y: 5.0, tolerance: 0.3}
expect: reached
