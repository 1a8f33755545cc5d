"""The run core, with no ROS: one run's commands, clock, phases, conditions and landing (session.py),
and the REP-103 frames every output is written in (frames.py, flight_log.py). The node, the stations
and the headless tools all fly through it; it uses only the model and common."""
