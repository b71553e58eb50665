"""Where the package's data files (config/, worlds/, models/, euslisp_compat/, launch/) are: the
source tree when this module runs from it (a devel space, the tests), else the package's share
directory as rospack finds it (an install space: share/semantic_map_navigation)."""
import functools
from pathlib import Path

PACKAGE = "semantic_map_navigation"
SOURCE_TREE = Path(__file__).resolve().parents[2]


class DataNotFound(RuntimeError):
    pass


@functools.lru_cache(maxsize=1)
def share_dir():
    if (SOURCE_TREE / "package.xml").is_file():
        return SOURCE_TREE
    try:
        import rospkg
        return Path(rospkg.RosPack().get_path(PACKAGE))
    except ImportError:
        raise DataNotFound(f"{PACKAGE}'s data files: not beside its sources, and rospkg is not installed") from None
    except Exception as error:  # rospkg.ResourceNotFound when the workspace is not sourced
        raise DataNotFound(f"{PACKAGE}'s data files: not beside its sources, and rospack does not find the package "
                           f"(source the workspace's setup.bash) ({type(error).__name__})") from None


def data_path(*parts):
    """A file or folder of the package, e.g. data_path("config", "robots", "pr2.yaml")."""
    return share_dir().joinpath(*parts)
