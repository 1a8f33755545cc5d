"""The ROS 2 node (``parafoil-sim``) and its wiring: parameters, pacing against the wall clock,
diagnostics, the simulation_interfaces services and the Foxglove live view. Thin around the run
core: parameters in, topics and services out, the recorder fed."""
