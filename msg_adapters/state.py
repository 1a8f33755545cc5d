"""The simulator's state as ROS 2 messages, in REP-103 frames.

Frames follow REP-103/105: world ``map`` is ENU with its origin on the ground at the scenario's
initial east/north, body ``base_link`` is FLU at the jumper (the payload's c.g.). Every stamp is sim time. The caller
hands the state already in these frames (parafoil_sim_ros/core/frames.py converts the model's).
"""
import math

import numpy as np

from builtin_interfaces.msg import Time
from geometry_msgs.msg import (Point, PoseStamped, Quaternion, TransformStamped, TwistStamped, Vector3,
                               Vector3Stamped)
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Joy, Temperature


WORLD_FRAME = "map"
BODY_FRAME = "base_link"
KELVIN_OFFSET = 273.15


def stamp(clock_ns):
    """builtin_interfaces/Time of an integer sim-time in nanoseconds."""
    return Time(sec=int(clock_ns // 1_000_000_000), nanosec=int(clock_ns % 1_000_000_000))


def stamp_ns(time_msg):
    return time_msg.sec * 1_000_000_000 + time_msg.nanosec


def rotate(q_wxyz, v):
    """v rotated by the unit quaternion q (w, x, y, z)."""
    w, x, y, z = q_wxyz
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _vector(v):
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


class StateMessages:
    """The messages of one step, built once and published on every topic.

    enu: the state in REP-103 frames, with the fields of parafoil_sim_ros.core.frames.EnuState
    (position_enu_m, q_flu2enu (w, x, y, z), velocity_flu_mps, omega_flu_radps, v_air_flu_mps,
    wind_enu_mps); air: the step's pressure_pa, temperature_k and toggles (.left, .right in [0, 1]),
    as a model Observation has them; clock_ns: its sim time.
    """

    def __init__(self, enu, air, clock_ns):
        s = self.enu = enu
        header_stamp = stamp(clock_ns)
        self.clock = Clock(clock=header_stamp)
        position = Point(x=float(s.position_enu_m[0]), y=float(s.position_enu_m[1]), z=float(s.position_enu_m[2]))
        orientation = Quaternion(w=float(s.q_flu2enu[0]), x=float(s.q_flu2enu[1]), y=float(s.q_flu2enu[2]),
                                 z=float(s.q_flu2enu[3]))
        self.pose = PoseStamped()
        self.pose.header.stamp = header_stamp
        self.pose.header.frame_id = WORLD_FRAME
        self.pose.pose.position = position
        self.pose.pose.orientation = orientation

        self.twist = TwistStamped()
        self.twist.header.stamp = header_stamp
        self.twist.header.frame_id = BODY_FRAME
        self.twist.twist.linear = _vector(s.velocity_flu_mps)
        self.twist.twist.angular = _vector(s.omega_flu_radps)

        self.odom = Odometry()
        self.odom.header = self.pose.header
        self.odom.child_frame_id = BODY_FRAME
        self.odom.pose.pose = self.pose.pose
        self.odom.twist.twist = self.twist.twist

        self.air_velocity = Vector3Stamped()
        self.air_velocity.header.stamp = header_stamp
        self.air_velocity.header.frame_id = BODY_FRAME
        self.air_velocity.vector = _vector(s.v_air_flu_mps)

        self.wind = Vector3Stamped()
        self.wind.header.stamp = header_stamp
        self.wind.header.frame_id = WORLD_FRAME
        self.wind.vector = _vector(s.wind_enu_mps)

        self.static_pressure = FluidPressure(fluid_pressure=float(air.pressure_pa), variance=0.0)
        self.static_pressure.header.stamp = header_stamp
        self.static_pressure.header.frame_id = BODY_FRAME
        self.temperature = Temperature(temperature=float(air.temperature_k - KELVIN_OFFSET), variance=0.0)
        self.temperature.header.stamp = header_stamp
        self.temperature.header.frame_id = BODY_FRAME

        self.toggles = Joy(axes=[float(air.toggles.left), float(air.toggles.right)])
        self.toggles.header.stamp = header_stamp
        self.toggles.header.frame_id = BODY_FRAME

        self.transform = TransformStamped()
        self.transform.header = self.pose.header
        self.transform.child_frame_id = BODY_FRAME
        self.transform.transform.translation = _vector(s.position_enu_m)
        self.transform.transform.rotation = orientation


def ground_velocity_enu(odom):
    """World-frame (ENU) ground velocity of a nav_msgs/Odometry: its FLU twist rotated by its pose."""
    q = odom.pose.pose.orientation
    v = odom.twist.twist.linear
    return rotate((q.w, q.x, q.y, q.z), np.array([v.x, v.y, v.z]))


def compass_heading_deg(yaw_enu_rad):
    """Compass bearing (0 north, 90 east) of an REP-103 yaw (0 east, counter-clockwise)."""
    return (90.0 - math.degrees(yaw_enu_rad)) % 360.0
