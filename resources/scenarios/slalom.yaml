# slalom: S-curves through staggered gates at speed.
# A 3 m wide hallway (walls at y = +-1.5), 17 m long, with four 0.3 m thick baffles
# fixed alternately to the upper and the lower wall every 3 m; each leaves a 1.1 m gap
# at the other wall, so the robot must swing from side to side, about 1.8 m across every
# 3 m. Checks driving curves fast: the turn-rate ellipse widening (k_omega), the
# acceleration search under max_acc_omega, smoothing (eps_max, smooth_stride) that cuts
# the corners without touching the baffle ends, and how much speed the S-curves cost.
version: 1
name: slalom
duration_s: 60
seed: 120
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-1.5, -1.5], [16, -1.5], [16, 1.5], [-1.5, 1.5], [-1.5, -1.5]], thickness: 0.1}
    - {type: box, x: 3.0, y: 0.55, size_x: 0.3, size_y: 1.8}
    - {type: box, x: 6.0, y: -0.55, size_x: 0.3, size_y: 1.8}
    - {type: box, x: 9.0, y: 0.55, size_x: 0.3, size_y: 1.8}
    - {type: box, x: 12.0, y: -0.55, size_x: 0.3, size_y: 1.8}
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
goal: {x: 14.5, y: 0.0, tolerance: 0.3}
expect: reached
