"""A hostile peer for tests and benchmarks: floods sensor_msgs/Joy on TOPIC at RATE messages a
second for SECONDS, cycling through refused, clamped and valid messages (NaN, too few axes, a left
toggle out of range, then both in range), the right toggle at VALUE in the last two, and prints
how many it sent. Each message with axes is padded with EXTRA_AXES random axes (random, so a bag's
compression cannot shrink them), and each carries BUTTONS buttons and a header frame id of
FRAME_ID_CHARS characters (default none): a device's largest message, or more.

usage: flood_toggles.py TOPIC RATE SECONDS VALUE [EXTRA_AXES BUTTONS FRAME_ID_CHARS]
"""
import array
import random
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Joy

MIX = ([float("nan"), 0.0], [], [5.0, None], [0.0, None])  # None: the right toggle's VALUE


def flood_messages(value, extra_axes=0, buttons=0, frame_id_chars=0):
    """The mix's Joy messages, the right toggle at value, padded as the module docstring says."""
    messages, noise = [], random.Random(0)
    for axes in MIX:
        # the message with no axes stays refused for too few: padded, its random first two would steer
        padding = [noise.uniform(-1.0, 1.0) for _ in range(extra_axes)] if axes else []
        message = Joy(axes=array.array("f", [value if a is None else a for a in axes] + padding),
                      buttons=array.array("i", [0] * buttons))
        message.header.frame_id = "j" * frame_id_chars
        messages.append(message)
    return messages


def main():
    topic, rate, seconds, value = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    padding = [int(v) for v in sys.argv[5:8]]
    rclpy.init()
    node = rclpy.create_node("test_flood")
    publisher = node.create_publisher(Joy, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    deadline = time.monotonic() + 60.0
    while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.2)
    messages = flood_messages(value, *padding)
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
