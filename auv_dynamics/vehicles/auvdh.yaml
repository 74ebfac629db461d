# AUVDH: 135 kg, 6-thruster ROV with a docking hoop (paper 001, Lin et al. 2015).
# Body FRD, SI units, about the centre of gravity (CG). Damping and added mass are
# positive coefficients (the paper prints them with Fossen's negative signs).
name: auvdh
description: 135 kg open-frame ROV with docking hoop, 6 thrusters (paper 001)

mass: 135.0                       # kg, paper 001 eq. 7
inertia:                          # kg m^2 about the CG, paper 001 eq. 7 (lower-right block of M_RB)
  - [2.51, 0.0, 0.0]
  - [0.0, 3.38, -0.01]
  - [0.0, -0.01, 1.73]
r_g: [0.0, 0.0, 0.0]              # m, CG relative to the body origin (origin at the CG)
added_mass: [20.392, 53.435, 126.144, 2.802, 13.703, 5.263]   # diag of M_A, paper 001 eq. 12 (kg, kg m^2)
damping_linear: [3.221, 3.291, 5.682, 0.679, 5.319, 1.275]     # D_L, summary after paper 001 eq. 14 (N s/m, N m s/rad)
damping_quadratic: [105.3, 139.6, 273.8, 15.52, 33.24, 0.204] # D_Q, same summary (N s^2/m^2, N m s^2/rad^2)
weight: 1324.35                   # N, m g with g = 9.81
# Not in the paper (its 0.05 m^3 volume gives ~500 N, too little for a 135 kg ROV
# whose floater is not counted): a small positive margin of 0.5 % (6.6 N) so the ROV
# surfaces slowly when unpowered, as ROVs are trimmed.
buoyancy: 1330.97                 # N
# Not in the paper: CB 5 cm above the CG (FRD z up is negative). This gives the passive
# roll/pitch stability the paper reports (righting moment ~66 N m/rad).
r_b: [0.0, 0.0, -0.05]            # m
water_density: 1025.0             # kg/m^3, sea water
tether_attachment: [0.0, 0.0, 0.0]  # m, paper 001 assumption 5: the tether end force acts at the CG

limits:
  max_depth: 100.0                # m
  max_velocity: [1.0, 0.5, 0.5, 0.3, 0.3, 0.3]        # body [m/s x3, rad/s x3], paper 001: slow, ~0.5 m/s, 0.3 rad/s
  max_acceleration: [0.25, 0.15, 0.15, 0.3, 0.3, 0.3] # body [m/s^2 x3, rad/s^2 x3]

# Thrusters (Tecnadyne 520/540 class: about 100 N forward, 80 N reverse, square-law
# lookup table of thrust [N] vs command voltage [V] as paper 001 uses; not given in
# the paper). Directions are paper 001 eq. 6 with alpha = beta = 45 deg: T1/T2 tilted
# beta in the y-z plane, T3/T4 vectored alpha in the x-y plane, T5/T6 vertical.
# Positions: eq. 6 as printed is not realisable by point thrusters in columns 1-4 (a
# moment column r x d is always orthogonal to d, but the printed columns have
# m . d = -0.3945, 0.3945, 0.2152, -0.2152). Each position is the least-squares fit
# r = d x m, the unique r orthogonal to d whose moment r x d is closest to the printed
# column m; columns 5 and 6 are reproduced exactly. See auv_thrusters tests.
thrusters:
  - {name: t1, position: [0.0, 0.0775, 0.0775], direction: [0.0, -0.70710678, 0.70710678],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
  - {name: t2, position: [0.0, -0.0775, 0.0775], direction: [0.0, 0.70710678, 0.70710678],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
  - {name: t3, position: [-0.33025, 0.33025, 0.21525], direction: [0.70710678, 0.70710678, 0.0],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
  - {name: t4, position: [-0.33025, -0.33025, 0.21525], direction: [0.70710678, -0.70710678, 0.0],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
  - {name: t5, position: [0.0355, -0.275, 0.0], direction: [0.0, 0.0, 1.0],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
  - {name: t6, position: [0.0355, 0.275, 0.0], direction: [0.0, 0.0, 1.0],
     min_thrust: -80.0, max_thrust: 100.0, time_constant: 0.15, dead_band: 0.0,
     lookup_table: [[-5, -80], [-4, -51.2], [-3, -28.8], [-2, -12.8], [-1, -3.2], [0, 0], [1, 4], [2, 16], [3, 36], [4, 64], [5, 100]]}
