# sudden_obstacle_far: a box appears in the robot's way at speed, ~5 m ahead (far).
# A straight 4 m wide hallway (walls at y = +-2). The robot starts at rest at x = 0 and
# accelerates towards the goal at x = 16; at t = 2.0 s, when it is near x = 3.0 at about
# 2 m/s (from rest at 2 m/s^2 it reaches 2 m/s after 1 s and 1 m), a 0.4 m x 1.0 m box
# appears across its path at x = 8.5, i.e. its near face is about 5.05 m in front of the
# robot's front. That is more than the braking distance at 2 m/s and 2 m/s^2 (1 m) plus
# 0.15 s of reaction (0.3 m), so a stop is always possible; 1.5 m of room is left on each
# side of the box to go around it. Checks that a new obstacle is taken into the grid at
# once, the braking check (reaction_time, margin) and a replan around it at speed
# without a collision; near / mid / far show how the reaction degrades as the distance
# shrinks (the far box leaves time to swerve without braking hard).
version: 1
name: sudden_obstacle_far
duration_s: 40
seed: 110
stuck_after_s: 15
world:
  obstacles:
    - {type: wall, points: [[-1, -2], [20, -2], [20, 2], [-1, 2], [-1, -2]], thickness: 0.1}
    - {type: box, x: 8.5, y: 0.0, size_x: 0.4, size_y: 1.0, appear_at_s: 2.0}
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
goal: {x: 16.0, y: 0.0, tolerance: 0.3}
expect: reached
