# u_trap: a U-shaped pocket open towards the robot, the goal behind it (go around).
# A U of walls (3 m wide inside, 2.5 m deep: arms at y = +-1.5 from x = 3 to 5.5, bottom at
# x = 5.5) opens towards the robot, which starts 3 m in front of the opening on the axis;
# the goal is 3 m behind the bottom of the U. The straight line to the goal runs into the
# pocket, the classic local-minimum trap of reactive planners. A planner that sees the U in
# its grid should route around an arm from the start; one that drives in must detect
# the dead end and escape. Checks the A* on the local grid, the dead-end detection and
# the escape. The whole U is within laser range (10 m) from the start.
version: 1
name: u_trap
duration_s: 90
seed: 107
stuck_after_s: 30
world:
  obstacles:
    - {type: wall, points: [[3, 1.5], [5.5, 1.5], [5.5, -1.5], [3, -1.5]], thickness: 0.1}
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
goal: {x: 8.5, y: 0.0, tolerance: 0.3}
expect: reached
