"""Where the package's config files are: the source tree, or the colcon install's share/."""
from pathlib import Path

SOURCE_CONFIG = Path(__file__).resolve().parents[2] / "config"


def config_dir():
    """config/ of a source checkout (pip -e) or share/parafoil_sim_ros/config of a colcon install."""
    if SOURCE_CONFIG.is_dir():
        return SOURCE_CONFIG
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory("parafoil_sim_ros")) / "config"


def resolve_config_path(name):
    """An absolute path as given; a relative one against config_dir() (e.g. scenarios/default.yaml)."""
    path = Path(name).expanduser()
    return path if path.is_absolute() else config_dir() / path
