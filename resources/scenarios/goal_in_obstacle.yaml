# goal_in_obstacle: the goal is inside a solid box; the drive must end stuck, untouched.
# A 10 m x 8 m room with a 2 m x 2 m box whose centre is the goal, 5 m ahead of the
# robot. The goal is 1 m from the box's faces, beyond target_relocation (0.6 m), so the
# planner cannot move it to a free cell; a goal the planner had to move out of an
# obstacle would not count as reached anyway. The expected outcome is stuck (no progress
# for stuck_after_s = 8 s) with no collision: the robot should drive up to the box, stop
# at a safe distance (or hold) and not push into it, nor wander about. Checks the
# unreachable-target handling (driving to the nearest reachable cell, dead_end) and
# that the stuck detection fires.
version: 1
name: goal_in_obstacle
duration_s: 40
seed: 114
stuck_after_s: 8
world:
  obstacles:
    - {type: wall, points: [[-1, -4], [9, -4], [9, 4], [-1, 4], [-1, -4]], thickness: 0.1}
    - {type: box, x: 5.0, y: 0.0, size_x: 2.0, size_y: 2.0}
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
goal: {x: 5.0, y: 0.0, tolerance: 0.2}
expect: stuck
