"""Pure conversions from the flight model's state (NED / FRD) to REP-103 frames and ROS messages.

This package is the one place where frames change: ``frames`` is plain numpy (used by the
scenario runner's CSV as well), ``ros_messages`` builds the ROS 2 message objects.
"""
