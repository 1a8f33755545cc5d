"""What the terminal stations share (parafoil-console, parafoil-instructor): a curses screen on the ROS
graph, started with --ros-args and stopped cleanly (common/cli.py), and its lines drawn to its size."""
import sys

from ..common.cli import StopRequest, split_ros_args, start_rclpy


def terminal_main(prog, description, node_name, make_screen, run, argv=None):
    """main() of a terminal tool on the ROS graph (parafoil-console, parafoil-instructor): no
    arguments of its own, --ros-args for rclpy, a curses screen run(screen, make_screen(node), stop)
    until it returns or a signal asks it to stop."""
    import argparse
    import curses
    import rclpy
    own, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    argparse.ArgumentParser(prog=prog, description=description,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args(own)
    with StopRequest() as stop:
        if not start_rclpy(prog, ros_args):
            return 2
        node = rclpy.create_node(node_name)
        try:
            curses.wrapper(run, make_screen(node), stop)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
    return 0


def draw(screen, lines, whole=False):
    """A terminal tool's lines on its curses screen, cut to its size. whole clears it first, so a
    new answer is sent in full (curses otherwise sends only the characters that changed)."""
    if whole:
        screen.clear()
    screen.erase()
    rows, columns = screen.getmaxyx()
    for row, text in enumerate(lines[: rows - 1]):
        screen.addnstr(row, 0, text, max(1, columns - 1))
    screen.refresh()
