"""Render the last scene of a recorded bag's /markers as the docs' picture (docs/interface.md) of the scene
the live view and RViz draw, from the markers alone, in the map frame (test/test_foxglove_studio.py keeps
Studio's own screenshots):

    ./dev run python test/helpers/render_markers.py bags/sample_toggles docs/images/markers.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from msg_adapters.state import rotate  # noqa: E402
from parafoil_sim_ros.bags.bag_reading import messages_of  # noqa: E402


def xyz(p):
    return np.array([p.x, p.y, p.z])


def quaternion(q):
    return np.array([q.w, q.x, q.y, q.z])


def in_map(marker, base_link, points=None):
    """Points of a marker (its own by default) in the map frame: its pose applied, then, for a part in
    base_link, the transform map -> base_link (translation, rotation) at its stamp."""
    local = [xyz(p) for p in marker.points] if points is None else points
    placed = np.array([xyz(marker.pose.position) + rotate(quaternion(marker.pose.orientation), p) for p in local])
    if marker.header.frame_id != "base_link":
        return placed
    translation, rotation = base_link
    return np.array([translation + rotate(rotation, p) for p in placed])


def colour(marker):
    return (marker.color.r, marker.color.g, marker.color.b, marker.color.a)


def main(bag, out):
    recorded = messages_of(bag)
    arrays = [deserialize_message(m.data, MarkerArray) for m in recorded if m.topic == "/markers"]
    parts = {m.ns: m for m in arrays[-1].markers}
    stamp = parts["canopy"].header.stamp
    transform = next(t.transform for m in recorded if m.topic == "/tf"
                     for t in deserialize_message(m.data, TFMessage).transforms if t.header.stamp == stamp)
    base_link = (xyz(transform.translation), quaternion(transform.rotation))
    figure = plt.figure(figsize=(8, 7))
    axes = figure.add_subplot(projection="3d")
    wing = in_map(parts["canopy"], base_link)
    axes.add_collection3d(Poly3DCollection(wing.reshape(-1, 3, 3), facecolor=colour(parts["canopy"]),
                                           edgecolor=(0.5, 0.15, 0.0, 1.0), linewidth=0.3))
    lines = in_map(parts["lines"], base_link)
    axes.add_collection3d(Line3DCollection(lines.reshape(-1, 2, 3), colors=[(0.4, 0.4, 0.4, 1.0)], linewidths=0.6))
    payload = in_map(parts["payload"], base_link, [np.zeros(3)])[0]
    axes.scatter(*payload, s=80, marker="s", color=colour(parts["payload"]), label="payload")
    trail = np.array([xyz(p) for p in parts["trail"].points])
    axes.plot(*trail.T, color=colour(parts["trail"]), linewidth=2, label="trail (last minute)")
    start, end = in_map(parts["wind"], base_link)
    axes.quiver(*start, *(end - start), color=colour(parts["wind"]), linewidth=2, label="wind at the canopy")
    centre = in_map(parts["canopy"], base_link, [np.zeros(3)])[0]
    reach = 9.0
    axes.set_xlim(centre[0] - reach, centre[0] + reach)
    axes.set_ylim(centre[1] - reach, centre[1] + reach)
    axes.set_zlim(centre[2] - 1.6 * reach, centre[2] + 0.4 * reach)
    axes.set_xlabel("east [m]")
    axes.set_ylabel("north [m]")
    axes.set_zlabel("up [m]")
    axes.view_init(elev=15, azim=-60)
    axes.legend(loc="upper left")
    axes.set_title(f"{bag}: /markers (map frame), t = {parts['canopy'].header.stamp.sec} s")
    figure.tight_layout()
    figure.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
