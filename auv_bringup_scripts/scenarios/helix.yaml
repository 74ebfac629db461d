# UUV Simulator benchmark: helix of radius 4 m, one turn, 4 m descent in 60 s.
description: vectored8 + NFTSMC on a 4 m helix (1 turn, 4 m descent in 60 s), lockstep  # shown when the run starts
vehicle: vectored8              # vehicle name (auv_dynamics/vehicles) or YAML path
controller: nftsmc              # nftsmc | ftsmc | smc | pid
trajectory: helix               # trajectory scenario of auv_control.trajectories
trajectory_params: {}           # parameters (defaults: radius 4 m, turns 1, descent 4 m, duration 60 s)
nav: ground_truth               # ground_truth (plant truth fed back) | ekf
clock: lockstep                 # lockstep (plant owns /clock, as fast as the graph goes) | real
rate: 100.0                     # Hz, control rate = plant step rate (default 100)
duration: 70.0                  # s of simulated time, 0 = until Ctrl-C (default 60)
seed: 0                         # seed of sensor noise and current (default 0)
initial_position_ned: [0.0, 0.0, 0.0]  # m NED, start position = the helix start (default origin)
initial_yaw_deg: 0.0            # deg, initial heading (default 0)
current_ned: [0.0, 0.0, 0.0]    # m/s NED, mean current (default none)
current_sigma: 0.0              # m/s, std of the slowly varying current part (default 0: constant)
current_time_constant: 300.0    # s, correlation time of that part (default 300)
tether: off                     # off | surrogate | bvp (default off)
tether_anchor_ned: [0.0, 0.0, 0.0]  # m NED, surface end of the tether (default origin)
position_fix: false             # publish USBL-like position fixes (default false)
step_timeout: 2.0               # s wall clock, lockstep wait per step before going on (default 2)
record: null                    # bag directory to record to, null = no bag (default null)
report: false                   # write a report from the bag at the end (default false)
node_parameters: {}             # extra ROS parameters per node, e.g. {controller: {gain: 1.0}}
