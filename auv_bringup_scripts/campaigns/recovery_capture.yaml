# The recovery capture rates of docs/recovery.md: the AUVDH recovers vectored8 in its
# hoop, three cases x three current speeds x 50 seeds (USBL and navigation noise, the
# current's direction within +-30 deg of across the approach, the AUV's start), each run
# the recovery Monte Carlo's (auv_control.recovery.monte_carlo). About 5 s per run.
name: recovery_capture
description: >-
  AUVDH recovers vectored8: cases a, b, c x current 0.5, 1.0, 1.5 m/s x 50 seeds, 450 runs
runner: recovery
grid:
  case: [recovery_a, recovery_b, recovery_c]   # 20 deg yaw, 4 m sway, both
  current_speed: [0.5, 1.0, 1.5]               # m/s
  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
         23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43,
         44, 45, 46, 47, 48, 49]
success:
  captured: {is: true}
summary:
  group_by: [case, current_speed]
  heatmap: [case, current_speed]
  metrics: [lateral_offset_m, heading_misalignment_deg, hoop_margin_s, attempts]
