"""A hostile peer for tests and benchmarks: floods sensor_msgs/Joy on TOPIC at RATE messages a
second for SECONDS, cycling through refused, clamped and valid messages (NaN, too few axes, a left
toggle out of range, then both in range), the right toggle at VALUE in the last two, and prints
how many it sent.

usage: flood_toggles.py TOPIC RATE SECONDS VALUE
"""
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Joy

MIX = ([float("nan"), 0.0], [], [5.0, None], [0.0, None])  # None: the right toggle's VALUE


def flood_messages(value):
    """The mix's Joy messages, the right toggle at value."""
    return [Joy(axes=[value if a is None else a for a in axes]) for axes in MIX]


def main():
    topic, rate, seconds, value = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    rclpy.init()
    node = rclpy.create_node("test_flood")
    publisher = node.create_publisher(Joy, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    deadline = time.monotonic() + 60.0
    while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.2)
    messages = flood_messages(value)
    start = time.monotonic()
    sent = 0
    while (now := time.monotonic()) < start + seconds:
        due = int((now - start) * rate)
        while sent < due:
            publisher.publish(messages[sent % len(messages)])
            sent += 1
        time.sleep(0.0005)
    print(sent, flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
