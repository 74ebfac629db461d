"""auv_tether package."""
