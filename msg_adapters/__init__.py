"""Conversions between the simulator's plain outputs and ROS 2 messages.

State messages in REP-103 frames (state.py), the scene's markers (markers.py) and each message's
one-time CDR bytes (cdr.py). They take plain data the caller hands them (numbers, numpy arrays and
objects with the named fields) and depend on ROS message types and numpy only: nothing here
imports parafoil_sim_ros, so a front-end or a test can use them without the model.
"""
