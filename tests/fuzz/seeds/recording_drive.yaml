version: 1
duration_s: 0.25
laser: {beams: 8, rate_hz: 10}
world:
  obstacles:
    - {type: cylinder, x: 1.5, y: 0.3, radius: 0.2}
robot:
  start: {x: 0, y: 0}
goal: {x: 3, y: 0}
