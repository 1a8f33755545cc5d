"""parafoil_sim_ros: a ROS 2 live physics backend for a ram-air parachute training simulator."""
__version__ = "0.12.0"
