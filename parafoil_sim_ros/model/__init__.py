"""The parafoil flight model: pure numpy/numba, never imports rclpy (see simulator.py for the order)."""
