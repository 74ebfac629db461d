# Paper 001: the AUVDH ROV dives to 5 m and turns to 45 deg with the boundary-layer SMC.
description: auvdh + SMC, smoothed step to 5 m depth and 45 deg heading (paper 001), lockstep  # shown when the run starts
vehicle: auvdh                  # vehicle name (auv_dynamics/vehicles) or YAML path
controller: smc                 # nftsmc | ftsmc | smc | pid
trajectory: step                # trajectory scenario of auv_control.trajectories (step_y: also y = 3 m)
trajectory_params: {}           # parameters of that trajectory (defaults: depth 5 m, yaw_deg 45)
nav: ground_truth               # ground_truth (plant truth fed back) | ekf (IMU + DVL + depth, paper 001)
clock: lockstep                 # lockstep (plant owns /clock, as fast as the graph goes) | real
rate: 100.0                     # Hz, control rate = plant step rate (default 100)
duration: 60.0                  # s of simulated time, 0 = until Ctrl-C (default 60)
seed: 0                         # seed of sensor noise and current (default 0)
initial_position_ned: [0.0, 0.0, 0.0]  # m NED, start position (default origin)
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
