# Planner parameters tuned for the Jackal (0.508 x 0.430 m, 2 m/s) on the BARN obstacle fields:
# a smaller security distance and a softer speed growth of the ellipses than the defaults, since
# BARN's gaps leave the robot only a few centimetres each side. Found with
#   colav-sim batch ../shared/benchmarks/barn/*.yaml --set k_v=0.2,0.25,0.35 \
#       --set l_sec=0.02,0.03,0.04 --set k_omega=0.25,0.5
# Everything not named here keeps its value from the scenario (robot, laser, goal) or the
# defaults. Use it with: colav-sim batch ... --params resources/params/barn.yaml
l_sec: 0.03
k_v: 0.25
