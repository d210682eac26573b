# Found by colav-sim tune: the best of 30 evaluations (budget 30, seed 1, NLopt GN_CRS2_LM (global), then LN_SBPLX (local)).
# Tuned on 50 scenario(s): barn_000.yaml barn_006.yaml barn_012.yaml barn_018.yaml barn_024.yaml barn_030.yaml barn_036.yaml barn_042.yaml barn_048.yaml barn_054.yaml barn_060.yaml barn_066.yaml and 38 more
# Searched: k_v in [0.1, 1], k_omega in [0.1, 1]; from the defaults
# Objective: mean BARN score (2024: t_opt / clip(t, 2 t_opt, 8 t_opt)), higher is better; every run as expected and no collision are constraints, never traded for speed.
# Reached: mean score 0.4999, 50/50 as expected, 0 collision(s) (evaluation 26); the base: mean score 0.4556, 47/50 as expected, 0 collision(s).
# Validated on 68 scenario(s) it did not see: mean time 9.7513, 62/68 as expected, 6 collision(s) (by time: not every one has a reference path length).
# Everything not named here keeps its value from the scenario or the defaults.
k_v: 0.3012812529042934
k_omega: 0.11640533897008709
