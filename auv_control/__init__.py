"""auv_control package."""
