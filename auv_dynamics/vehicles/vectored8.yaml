# vectored8: 17.94 kg, 70 x 40 x 47 cm AUV with 8 vectored thrusters (paper 000, Table I).
# Body FRD, SI units, about the centre of gravity (CG). Damping and added mass are
# positive coefficients.
name: vectored8
description: 17.94 kg AUV, 70x40x47 cm, 8 thrusters vectored by pi/4 in two axes (paper 000)

mass: 17.94                       # kg, paper 000 section V
inertia:                          # kg m^2, paper 000 Table I (I_xx = I_yy = I_zz = 0.16)
  - [0.16, 0.0, 0.0]
  - [0.0, 0.16, 0.0]
  - [0.0, 0.0, 0.16]
r_g: [0.0, 0.0, 0.0]              # m, body origin at the CG
# Table I added mass X_udot, Y_vdot, Z_wdot = 5.5, 12.7, 14.57 kg; K_pdot, M_qdot, N_rdot =
# 0.002, 0.002, 0.12 kg m^2 (read as the added-inertia row of the OCR'd table).
added_mass: [5.5, 12.7, 14.57, 0.002, 0.002, 0.12]
damping_linear: [3.03, 3.21, 8.18, 2.0, 0.1, 0.07]          # Table I X_u..N_r (N s/m, N m s/rad)
damping_quadratic: [4.03, 6.21, 5.18, 0.07, 0.07, 0.07]     # Table I X_u|u|..N_r|r| (N s^2/m^2, N m s^2/rad^2)
weight: 176.0                     # N, Table I W = [0, 0, 176]
# Table I gives B = 9.81 m_F without m_F: taken neutrally buoyant, B = W.
buoyancy: 176.0                   # N
# Table I F_b = [0, 0, 0.1] read as the CB 0.1 m above the CG (z up), i.e. -0.1 in FRD:
# passively stable in roll and pitch (righting moment 17.6 N m/rad).
r_b: [0.0, 0.0, -0.1]             # m
water_density: 1025.0             # kg/m^3
tether_attachment: [0.0, 0.0, -0.235]  # m, top of the hull (untethered in paper 000)

limits:
  max_depth: 100.0                # m (BlueROV2-class hull)
  max_velocity: [1.0, 0.6, 0.6, 1.0, 1.0, 1.0]        # body [m/s x3, rad/s x3]
  max_acceleration: [0.5, 0.3, 0.3, 1.0, 1.0, 1.0]    # body [m/s^2 x3, rad/s^2 x3]

# Thrusters: not dimensioned in paper 000. Layout: the BlueROV2 Heavy idea (8 thrusters
# at the corners of the frame) scaled to 70 x 40 x 47 cm, corners at (+-0.25, +-0.15,
# +-0.15) m, each thruster turned pi/4 about two axes so that its unit direction is
# (+-1/2, +-1/sqrt(2), +-1/2), the coefficient pattern of paper 000 eq. 7
# (X: 1/2, Y: 1/sqrt(2), Z: 1/2). Signs: d = (a_x/2, a_z/sqrt(2), a_y a_z/2) for the
# corner signs a, the pattern with the best-conditioned configuration matrix among all
# sign patterns of that form (front four push forward, rear four backward, eq. 7).
# Blue Robotics T200 class at 16 V: 51.5 N forward, 40.2 N reverse, T = k n|n|, n in [-1, 1].
thrusters:
  - {name: t1, position: [0.25, 0.15, -0.15], direction: [0.5, -0.70710678, -0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t2, position: [0.25, 0.15, 0.15], direction: [0.5, 0.70710678, 0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t3, position: [0.25, -0.15, -0.15], direction: [0.5, -0.70710678, 0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t4, position: [0.25, -0.15, 0.15], direction: [0.5, 0.70710678, -0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t5, position: [-0.25, 0.15, -0.15], direction: [-0.5, -0.70710678, -0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t6, position: [-0.25, 0.15, 0.15], direction: [-0.5, 0.70710678, 0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t7, position: [-0.25, -0.15, -0.15], direction: [-0.5, -0.70710678, 0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
  - {name: t8, position: [-0.25, -0.15, 0.15], direction: [-0.5, 0.70710678, -0.5],
     min_thrust: -40.2, max_thrust: 51.5, time_constant: 0.1, thrust_coefficient: 51.5, dead_band: 0.2}
