"""The scene as visualization_msgs/MarkerArray, which RViz and Foxglove both draw (REP-103 map frame).

Parts (marker namespaces): ``canopy`` an arched wing of the canopy file's span, chord and arc
height (a round canopy: a dome of its inflated diameter), at the canopy centre with the body's
attitude; ``lines`` two risers up from the payload's shoulders and the lines from each riser to
the canopy's leading and trailing edges on its side (a round canopy's skirt); ``payload`` a box at
the payload (a jumper, or a cargo cube of the payload's drag area), the point the state's pose
gives; ``trail`` its path over the last minute (a point every half second, and the present);
``ground`` the field at the ground, centred under the jumper on a GROUND_CELL_M grid (so it never
ends in view and never moves with each step); ``target`` the scenario's landing target, a
disc on the ground, when it has one; ``wind`` an arrow of the wind at the canopy, 1 m per m/s;
``pattern`` the planned landing pattern (core/pattern.py), a line from the downwind checkpoint through
the base and final checkpoints, each at its height, to the target, when the run has one.
The parts that move with the jumper (canopy, lines, payload, wind) are in ``base_link`` and frame-locked:
a viewer places them through /tf at the time it draws, which goes out every step, where the markers go
out at 10 Hz (RViz's and Foxglove's ``frame_locked``); placed in ``map`` at their own stamp, a viewer
following base_link would draw the body up to a marker period behind it, 5 m in freefall. The rest
(trail, ground, target, pattern) stay in ``map``. The canopy's vertices are formed once, in its own
FLU axes, and scaled only while it opens.
"""
import collections
import math

import numpy as np
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .state import BODY_FRAME, WORLD_FRAME, rotate, stamp

MARKER_PERIOD_S = 0.1          # 10 Hz of sim time
TRAIL_S = 60.0
TRAIL_PERIOD_S = 0.5           # a trail point every half second: 120 points, a few kB a message
GROUND_HALF_SIZE_M = 5000.0    # the 3D views' far plane (the shipped layout's 5000 m): ground to the horizon drawn
GROUND_CELL_M = 1000.0
SPAN_SEGMENTS = 16
CANOPY_RGBA = (0.95, 0.35, 0.1, 0.95)
LINE_RGBA = (0.85, 0.85, 0.85, 1.0)
PAYLOAD_RGBA = (0.2, 0.3, 0.8, 1.0)
TRAIL_RGBA = (1.0, 0.85, 0.2, 1.0)
GROUND_RGBA = (0.35, 0.55, 0.3, 1.0)
WIND_RGBA = (0.3, 0.8, 1.0, 1.0)
TARGET_RGBA = (0.9, 0.1, 0.1, 1.0)
PATTERN_RGBA = (1.0, 1.0, 1.0, 0.8)
PAYLOAD_SIZE_M = (0.4, 0.5, 1.2)   # a jumper's chest depth, shoulder width and height, FLU
RISER_LENGTH_M = 0.55              # a sport rig's risers: the lines meet them above the jumper's head
SHOULDER_BELOW_TOP_M = 0.2         # the risers' harness ends, below the payload box's top


def arched_wing_flu(span_m, chord_m, arc_height_m, segments=SPAN_SEGMENTS):
    """(leading edge, trailing edge) points, shape (segments + 1, 3) each, of a wing arched over a
    circle whose chord is the span and whose sagitta is the arc height, centred on its aerodynamic
    centre (the arc's apex lies arc_height_m above the tips), in the canopy's FLU axes."""
    half = 0.5 * span_m
    if arc_height_m <= 1e-9:
        y = np.linspace(-half, half, segments + 1)
        z = np.zeros_like(y)
    else:
        radius = (half * half + arc_height_m * arc_height_m) / (2.0 * arc_height_m)
        half_angle = math.asin(min(1.0, half / radius))
        angles = np.linspace(-half_angle, half_angle, segments + 1)
        y = radius * np.sin(angles)
        z = radius * np.cos(angles) - radius + 0.5 * arc_height_m  # apex +a/2, tips -a/2
    leading = np.column_stack([np.full_like(y, 0.25 * chord_m), y, z])
    trailing = np.column_stack([np.full_like(y, -0.75 * chord_m), y, z])
    return leading, trailing


def dome_flu(diameter_m, rings=6, segments=SPAN_SEGMENTS):
    """(triangles, skirt points) of a hemispherical dome of the given mouth diameter, apex up, its
    mouth 3/8 R below the canopy centre (the enclosed air's centroid, round_canopy.py), FLU."""
    radius = 0.5 * diameter_m
    polar = np.linspace(0.5 * math.pi, 0.0, rings + 1)            # skirt (90 deg from the apex) to apex
    azimuth = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    rings_xyz = [np.column_stack([radius * math.sin(a) * np.cos(azimuth), radius * math.sin(a) * np.sin(azimuth),
                                  np.full_like(azimuth, radius * math.cos(a) - 0.375 * radius)]) for a in polar]
    triangles = [p for lower, upper in zip(rings_xyz, rings_xyz[1:]) for i in range(segments)
                 for p in (lower[i], lower[i + 1], upper[i], upper[i], lower[i + 1], upper[i + 1])]
    return triangles, rings_xyz[0][:-1:2]


def canopy_shape_flu(canopy):
    """(triangles, line attachment points) of the canopy in its FLU axes about its centre. canopy
    has a canopy file's fields: canopy_type ("ram_air" or "round") and geometry (span_m, chord_m,
    arc_height_m of a wing; projected_diameter_m of a round canopy)."""
    if canopy.canopy_type == "round":
        return dome_flu(canopy.geometry.projected_diameter_m)
    leading, trailing = arched_wing_flu(canopy.geometry.span_m, canopy.geometry.chord_m, canopy.geometry.arc_height_m)
    triangles = [p for i in range(SPAN_SEGMENTS)
                 for p in (leading[i], trailing[i], leading[i + 1], leading[i + 1], trailing[i], trailing[i + 1])]
    stations = np.rint(np.linspace(0, SPAN_SEGMENTS, 6)).astype(int)  # three line groups a side
    return triangles, [edge[i] for i in stations for edge in (leading, trailing)]


def _point(v):
    return Point(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _colour(rgba):
    return ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _pose(position, q_wxyz=(1.0, 0.0, 0.0, 0.0)):
    return Pose(position=_point(position),
                orientation=Quaternion(w=float(q_wxyz[0]), x=float(q_wxyz[1]), y=float(q_wxyz[2]),
                                       z=float(q_wxyz[3])))


class CanopyShape:
    """One canopy's drawn parts in the body's FLU axes about the payload (canopy as canopy_shape_flu
    takes it; r_canopy_flu its centre's offset from the payload [m]); the payload a box of
    payload_size_m (FLU) whose shoulders carry the risers."""

    def __init__(self, canopy, r_canopy_flu, payload_size_m):
        self.r_canopy_flu = np.asarray(r_canopy_flu, dtype=float)
        self._triangles, self._attachments = canopy_shape_flu(canopy)
        self.triangles = self.triangles_at(1.0)
        _, width_m, height_m = payload_size_m
        shoulders = [np.array((0.0, side * 0.4 * width_m, 0.5 * height_m - SHOULDER_BELOW_TOP_M))
                     for side in (1.0, -1.0)]
        self.riser_tops_flu = [shoulder + (0.0, 0.0, RISER_LENGTH_M) for shoulder in shoulders]
        self._risers = [_point(p) for shoulder, top in zip(shoulders, self.riser_tops_flu) for p in (shoulder, top)]
        self.line_points = self.lines_at(1.0)

    def triangles_at(self, size):
        """The wing's triangles about its centre, drawn at size: the points themselves scaled, as Foxglove
        draws a triangle list without its marker's scale (Studio 1.48: a canopy opening from a point
        drawn full size from line stretch), where RViz would apply it."""
        return [_point(size * p) for p in self._triangles]

    def lines_at(self, size):
        """The risers, then the lines from each riser's top to the attachment points on its side
        (left, +y, for the left riser) of the canopy drawn at size (1: as inflated; less while it opens)."""
        return self._risers + [_point(p) for attachment in self._attachments
                               for p in (self.riser_tops_flu[0 if attachment[1] >= 0.0 else 1],
                                         self.r_canopy_flu + size * attachment)]


class SceneMarkers:
    """Builds the MarkerArray of a run's present state; keeps the trail between calls.

    canopies maps the Observation's canopy names (main, and reserve for a jump that has one) to
    CanopyShape's (canopy, r_canopy_flu); a round canopy's payload is a cube of
    canopy.payload.drag_area_m2."""

    def __init__(self, canopies):
        canopy = canopies["main"][0]
        self.payload_size_m = (PAYLOAD_SIZE_M if canopy.canopy_type == "ram_air"
                               else (math.sqrt(canopy.payload.drag_area_m2),) * 3)
        self.shapes = {name: CanopyShape(*parts, self.payload_size_m) for name, parts in canopies.items()}
        self.trail = collections.deque(maxlen=int(round(TRAIL_S / TRAIL_PERIOD_S)))
        self._last_trail_ns = None

    def reset(self):
        """A new run: the trail starts again."""
        self.trail.clear()
        self._last_trail_ns = None

    def markers(self, enu, clock_ns, target=None, canopy="main", inflated_share=1.0,
                pattern=None):
        """MarkerArray for EnuState enu (frames.enu_state) at sim time clock_ns under ``canopy`` (a
        name of the constructor's canopies, or none); target, if given, is (east_m, north_m,
        radius_m) in the map frame; pattern, if given, the planned pattern's points (east_m, north_m,
        up_m) in the map frame, in the order flown. With no canopy (freefall) the canopy and its lines are deleted
        (the same parts, so a viewer's list keeps its order). While
        it opens, the canopy is drawn at the square root of its inflated share of the area about its
        centre (its points scaled), its lines meeting it there."""
        canopy_out = canopy in self.shapes
        shape = self.shapes.get(canopy, self.shapes["main"])
        position, q = enu.position_enu_m, enu.q_flu2enu
        if self._last_trail_ns is None or clock_ns - self._last_trail_ns >= TRAIL_PERIOD_S * 1e9:
            self.trail.append(_point(position))
            self._last_trail_ns = clock_ns
        trail = list(self.trail) + [_point(position)]  # up to the present
        header_stamp = stamp(clock_ns)

        def marker(ns, kind, pose, scale, rgba, frame=WORLD_FRAME, **fields):
            m = Marker(ns=ns, id=0, type=kind, action=Marker.ADD, pose=pose,
                       scale=Vector3(x=float(scale[0]), y=float(scale[1]), z=float(scale[2])),
                       color=_colour(rgba), lifetime=Duration(sec=0), frame_locked=frame == BODY_FRAME, **fields)
            m.header.frame_id = frame
            m.header.stamp = header_stamp
            return m

        wind_flu = rotate((q[0], -q[1], -q[2], -q[3]), enu.wind_enu_mps)  # the body's FLU axes
        size = math.sqrt(min(1.0, max(0.0, inflated_share)))
        canopy_flu = shape.r_canopy_flu
        ground_east, ground_north = (GROUND_CELL_M * round(v / GROUND_CELL_M) for v in position[:2])
        parts = [
            marker("canopy", Marker.TRIANGLE_LIST, _pose(canopy_flu), (1.0, 1.0, 1.0), CANOPY_RGBA, BODY_FRAME,
                   points=shape.triangles if size == 1.0 else shape.triangles_at(size)),
            marker("lines", Marker.LINE_LIST, _pose((0.0, 0.0, 0.0)), (0.03, 0.0, 0.0), LINE_RGBA, BODY_FRAME,
                   points=shape.line_points if size == 1.0 else shape.lines_at(size)),
            marker("payload", Marker.CUBE, _pose((0.0, 0.0, 0.0)), self.payload_size_m, PAYLOAD_RGBA, BODY_FRAME),
            marker("trail", Marker.LINE_STRIP, _pose((0.0, 0.0, 0.0)), (0.15, 0.0, 0.0), TRAIL_RGBA,
                   points=trail),
            marker("ground", Marker.CUBE, _pose((ground_east, ground_north, -0.05)),
                   (2 * GROUND_HALF_SIZE_M, 2 * GROUND_HALF_SIZE_M, 0.1), GROUND_RGBA),
            marker("wind", Marker.ARROW, _pose((0.0, 0.0, 0.0)), (0.2, 0.4, 0.4), WIND_RGBA, BODY_FRAME,
                   points=[_point(canopy_flu), _point(canopy_flu + wind_flu)]),
        ]
        if not canopy_out:  # in its bag: the same parts, the canopy's and its lines' deleted
            for part in parts[:2]:
                part.action, part.points = Marker.DELETE, []
        if target is not None:
            east, north, radius = target
            parts.append(marker("target", Marker.CYLINDER, _pose((east, north, 0.02)), (2 * radius, 2 * radius, 0.04),
                                TARGET_RGBA))
        if pattern is not None:
            parts.append(marker("pattern", Marker.LINE_STRIP, _pose((0.0, 0.0, 0.0)), (0.5, 0.0, 0.0), PATTERN_RGBA,
                                points=[_point(p) for p in pattern]))
        return MarkerArray(markers=parts)
