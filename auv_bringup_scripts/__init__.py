"""auv_bringup_scripts package."""
