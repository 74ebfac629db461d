# Station keeping at 2 m depth; waits for setpoints and waypoints sent with `ros2 topic pub`.
description: auvdh + SMC holding 2 m depth, in real time, commanded on setpoint / waypoints  # shown when the run starts
vehicle: auvdh                  # vehicle name (auv_dynamics/vehicles) or YAML path
controller: smc                 # nftsmc | ftsmc | smc | pid
trajectory: hold                # hold the initial pose until a setpoint or waypoints arrive
trajectory_params: {}           # parameters of that trajectory (hold has none)
nav: ground_truth               # ground_truth (plant truth fed back) | ekf
clock: real                     # real (wall clock, for a person typing commands) | lockstep
rate: 100.0                     # Hz, control rate = plant step rate (default 100)
duration: 0.0                   # s, 0 = run until Ctrl-C (default 60)
seed: 0                         # seed of sensor noise and current (default 0)
initial_position_ned: [0.0, 0.0, 2.0]  # m NED, start 2 m deep (default origin)
initial_yaw_deg: 0.0            # deg, initial heading (default 0)
current_ned: [0.0, 0.0, 0.0]    # m/s NED, mean current; change it live on the current topic
current_sigma: 0.0              # m/s, std of the slowly varying current part (default 0: constant)
current_time_constant: 300.0    # s, correlation time of that part (default 300)
tether: off                     # off | surrogate | bvp (default off)
tether_anchor_ned: [0.0, 0.0, 0.0]  # m NED, surface end of the tether (default origin)
position_fix: false             # publish USBL-like position fixes (default false)
step_timeout: 2.0               # s wall clock, lockstep wait per step before going on (default 2)
record: null                    # bag directory to record to, null = no bag (default null)
report: false                   # write a report from the bag at the end (default false)
node_parameters: {}             # extra ROS parameters per node, e.g. {controller: {gain: 1.0}}
