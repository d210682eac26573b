# colav planner parameters. Every parameter is listed; a file may give any subset.
# Each comment gives the unit, the allowed range and what the parameter does.

# --- grid and ellipses ---
l_sec: 0.05                       # m, in [0, 0.5]. Security distance added to both semi-axes of every obstacle ellipse
k_v: 0.5                          # s/m, in [0, 3]. Velocity gain: obstacles beside the robot stretch along its heading by k_v*l1*|v|
k_omega: 0.5                      # s/rad, in [0, 3]. Turn-rate gain: obstacles ahead widen across the heading by k_omega*l2*|omega|
k_shift: 1                        # in [0, 2]. Grid shift gain: at speed v the robot sits k_shift*|v|/max_v half-grids back
shift_max: 0.5                    # half grid, in [0, 0.9]. Largest grid shift, as a fraction of half the grid
l_sec_min: 0.01                   # m, in [0, 0.2]. Security distance of the narrow-passage fallback search (bare robot ellipse)
grid_width: 200                   # cells, whole number in [20, 1000]. Occupancy grid width
grid_height: 200                  # cells, whole number in [20, 1000]. Occupancy grid height
cell_size: 0.05                   # m, in [0.01, 0.5]. Edge length of one grid cell
range_cutoff: 0                   # m, in [0, 100]. Readings farther than this are left out of the grid (the footprint check still sees them); 0 uses the grid's reach
memory: 3                         # s, in [0, 30]. How long hits are remembered (dropped earlier when a newer beam passes through)
unseen_memory: 30                 # s, in [0, 600]. How long the footprint check remembers hits the laser does not see now (outside its field of view, or on beams with no reading); the grid keeps them for `memory`
blind_sectors: []                 # deg, a list of [from, to] pairs. Sectors of the laser whose beams are skipped, as from:to pairs in degrees

# --- robot ---
drive: differential               # one of differential, omni. Drive type: differential, or omni (can move sideways)
length: 0.508                     # m, in [0.05, 3]. Footprint length along the heading (a rectangle)
width: 0.43                       # m, in [0.05, 3]. Footprint width across the heading (a rectangle)
radius: 0                         # m, in [0, 1.5]. Footprint radius; above 0 the footprint is this circle instead of the rectangle
track_width: 0                    # m, in [0, 2]. Wheel track b of a differential drive: |v| + |omega|*b/2 <= max_v; 0 ignores it
max_v: 2                          # m/s, in [0.05, 5]. Largest forward speed
max_vy: 1                         # m/s, in [0, 5]. Largest sideways speed of an omni base
max_omega: 3                      # rad/s, in [0.1, 10]. Largest turn rate
max_acc_v: 2                      # m/s^2, in [0.1, 10]. Largest translational acceleration and braking
max_acc_omega: 4                  # rad/s^2, in [0.1, 20]. Largest rotational acceleration
escape_v: 0.2                     # m/s, in [0.01, 1]. Speed when escaping or squeezing through a narrow passage
escape_omega: 0.8                 # rad/s, in [0.05, 3]. Turn rate when escaping

# --- search ---
heuristic: octile                 # one of octile, manhattan. A* heuristic: octile (admissible, optimal paths) or manhattan (the seed's)
target_relocation: 0.6            # m, in [0, 5]. A target inside an obstacle moves to the nearest free cell within this distance
reuse_start_tolerance: 0.25       # m, in [0, 2]. The previous path is reused only if it passes this close to the robot
reuse_end_tolerance: 0.3          # m, in [0, 2]. ...and ends this close to the current local target
dead_end: 8                       # s, in [0.5, 120]. Driving to the reachable cell nearest an unreachable target without progress this long counts as a dead end

# --- smoothing ---
eps_max: 15                       # cells, whole number in [0, 50]. How far the smoother looks sideways from each way-point (epsilon_max)
smooth_stride: 4                  # cells, whole number in [1, 20]. The path is thinned to one way-point every this many cells before smoothing

# --- velocities ---
dt: 0.1                           # s, in [0.01, 1]. Time step of the acceleration search (one cycle)
reaction_time: 0.05               # s, in [0, 2]. Delay beyond one cycle before a command acts: link latency plus watchdog time
margin: 0.03                      # m, in [0, 0.5]. Clearance kept in the braking and footprint checks (covers range noise)
horizon: 3                        # s, in [0.3, 10]. Look-ahead of the acceleration searches
search_max_nodes: 4000            # nodes, whole number in [50, 2e+05]. Node budget of each acceleration search (bounds the cycle time)
escape_hold_cycles: 5             # cycles, whole number in [1, 1000]. Cycles held still by the footprint check before escaping
backout_memory: 30                # s, in [0, 600]. A robot whose laser does not see behind it may back up where its sweep stays inside the space its own footprint covered this recently; 0: never blind
narrow_lineup: 1                  # whole number in [0, 1]. 1: in a narrow passage, head only for way-points the robot's body reaches straight past every hit (lines it up with a door before entering)

# --- people ---
tracking: 1                       # whole number in [0, 1]. 1: track obstacles from the laser and plan around where moving ones will be (a still world plans as with 0)
predict_horizon: 2                # s, in [0, 6]. How far ahead a moving obstacle's way is kept clear in the grid and checked in the braking sweep
predict_margin: 0.1               # m, in [0, 1]. Added to a moving obstacle's radius (its velocity's uncertainty grows it further)
evade: 1                          # whole number in [0, 1]. 1: when the command would leave the robot at rest where a moving obstacle is predicted to reach it, drive out of its way instead (with tracking)

# --- goal ---
goal_tolerance: 0.1               # m, in [0.01, 5]. The goal is reached within this distance
goal_angle_tolerance: 0.1         # rad, in [0.005, 1]. ...and, when it has a heading, within this angle of it
