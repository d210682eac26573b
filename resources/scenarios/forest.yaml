# forest: a cluttered field of cylinders (trees, posts, legs).
# 65 cylinders of radius 0.10 .. 0.30 m at fixed, random-looking positions (a Poisson-disc
# draw, seed 2024) in a 16 m x 9 m strip between two walls; every gap between two
# cylinders, and between a cylinder and a wall, is at least 0.90 m, so there is always a
# way through for the 0.43 m wide robot (0.23 m of room each side in the tightest gap).
# Several cylinders stand on the straight line from start to goal, 20 m apart. Checks
# weaving through clutter at speed: the velocity/turn-rate ellipse gains (k_v, k_omega)
# against gaps, the smoother (eps_max) against cutting past trunks, replanning as new
# trunks come into view, and the cycle time with many obstacles in the grid.
version: 1
name: forest
duration_s: 60
seed: 105
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-1.5, -5], [21.5, -5], [21.5, 5], [-1.5, 5], [-1.5, -5]], thickness: 0.1}
    - {type: cylinder, x: 2.07, y: -3.21, radius: 0.24}
    - {type: cylinder, x: 2.09, y: -0.32, radius: 0.26}
    - {type: cylinder, x: 2.31, y: 3.36, radius: 0.27}
    - {type: cylinder, x: 2.36, y: -1.77, radius: 0.25}
    - {type: cylinder, x: 2.50, y: 1.33, radius: 0.24}
    - {type: cylinder, x: 3.21, y: 2.42, radius: 0.11}
    - {type: cylinder, x: 3.28, y: -3.75, radius: 0.10}
    - {type: cylinder, x: 3.41, y: 0.04, radius: 0.15}
    - {type: cylinder, x: 3.61, y: -2.59, radius: 0.14}
    - {type: cylinder, x: 3.67, y: 3.81, radius: 0.19}
    - {type: cylinder, x: 3.99, y: -1.12, radius: 0.21}
    - {type: cylinder, x: 4.17, y: 1.49, radius: 0.15}
    - {type: cylinder, x: 4.70, y: 0.24, radius: 0.25}
    - {type: cylinder, x: 4.79, y: -3.86, radius: 0.11}
    - {type: cylinder, x: 4.83, y: -2.29, radius: 0.14}
    - {type: cylinder, x: 5.05, y: 3.76, radius: 0.22}
    - {type: cylinder, x: 5.30, y: 2.32, radius: 0.19}
    - {type: cylinder, x: 5.40, y: -0.81, radius: 0.11}
    - {type: cylinder, x: 6.21, y: 0.17, radius: 0.23}
    - {type: cylinder, x: 6.24, y: -2.34, radius: 0.26}
    - {type: cylinder, x: 6.28, y: 1.45, radius: 0.11}
    - {type: cylinder, x: 7.04, y: -3.47, radius: 0.11}
    - {type: cylinder, x: 7.08, y: 3.40, radius: 0.13}
    - {type: cylinder, x: 7.59, y: -0.77, radius: 0.12}
    - {type: cylinder, x: 7.67, y: 1.86, radius: 0.26}
    - {type: cylinder, x: 7.82, y: 0.45, radius: 0.21}
    - {type: cylinder, x: 7.92, y: -2.04, radius: 0.11}
    - {type: cylinder, x: 8.74, y: -3.57, radius: 0.27}
    - {type: cylinder, x: 9.01, y: 0.13, radius: 0.12}
    - {type: cylinder, x: 9.01, y: 3.67, radius: 0.16}
    - {type: cylinder, x: 9.47, y: -2.17, radius: 0.18}
    - {type: cylinder, x: 9.52, y: 2.10, radius: 0.16}
    - {type: cylinder, x: 9.97, y: -0.77, radius: 0.25}
    - {type: cylinder, x: 10.21, y: 0.52, radius: 0.14}
    - {type: cylinder, x: 10.78, y: 3.34, radius: 0.26}
    - {type: cylinder, x: 10.94, y: -3.61, radius: 0.15}
    - {type: cylinder, x: 11.34, y: 2.13, radius: 0.13}
    - {type: cylinder, x: 11.53, y: 0.55, radius: 0.21}
    - {type: cylinder, x: 11.71, y: -2.48, radius: 0.30}
    - {type: cylinder, x: 12.09, y: 3.13, radius: 0.11}
    - {type: cylinder, x: 12.20, y: -0.88, radius: 0.25}
    - {type: cylinder, x: 12.65, y: 2.14, radius: 0.11}
    - {type: cylinder, x: 12.99, y: -3.70, radius: 0.27}
    - {type: cylinder, x: 13.09, y: -2.15, radius: 0.11}
    - {type: cylinder, x: 13.30, y: -0.12, radius: 0.12}
    - {type: cylinder, x: 13.34, y: 3.42, radius: 0.13}
    - {type: cylinder, x: 13.72, y: 1.24, radius: 0.27}
    - {type: cylinder, x: 14.04, y: -1.32, radius: 0.24}
    - {type: cylinder, x: 14.12, y: -2.78, radius: 0.18}
    - {type: cylinder, x: 14.28, y: 2.64, radius: 0.17}
    - {type: cylinder, x: 14.87, y: 0.15, radius: 0.24}
    - {type: cylinder, x: 15.01, y: 1.61, radius: 0.15}
    - {type: cylinder, x: 15.27, y: 3.74, radius: 0.22}
    - {type: cylinder, x: 15.38, y: -3.30, radius: 0.18}
    - {type: cylinder, x: 15.80, y: 2.58, radius: 0.12}
    - {type: cylinder, x: 15.88, y: -2.15, radius: 0.10}
    - {type: cylinder, x: 16.20, y: -0.83, radius: 0.24}
    - {type: cylinder, x: 16.63, y: -3.68, radius: 0.13}
    - {type: cylinder, x: 16.80, y: 0.48, radius: 0.25}
    - {type: cylinder, x: 16.98, y: 2.03, radius: 0.23}
    - {type: cylinder, x: 17.41, y: -1.75, radius: 0.24}
    - {type: cylinder, x: 17.61, y: 3.43, radius: 0.20}
    - {type: cylinder, x: 17.80, y: -3.68, radius: 0.13}
    - {type: cylinder, x: 17.97, y: 1.10, radius: 0.10}
    - {type: cylinder, x: 17.99, y: -0.25, radius: 0.11}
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
goal: {x: 20.0, y: 0.0, tolerance: 0.3}
expect: reached
