"""auv_thrusters package."""
