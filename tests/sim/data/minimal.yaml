version: 1
robot:
  start: {x: 1.5, y: -2}
goal: {x: 4, y: 5}
