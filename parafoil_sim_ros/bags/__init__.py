"""Recording runs to rosbag2-compatible MCAP, and the tools that read them back.

rosbag2's MCAP conventions (docs/recording.md): profile ``ros2``; schema name
``pkg/msg/Type``, encoding ``ros2msg`` with the full concatenated definitions; message encoding
``cdr``; channel metadata ``offered_qos_profiles``; a ``metadata.yaml`` beside the file.
"""
