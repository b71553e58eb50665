"""The box and cluster messages: JSK's md5 sums (pinned), and jsk_recognition_msgs' own types
published when that package is importable."""
import os
import subprocess
import sys

import pytest

pytest.importorskip("rospy")

from semantic_map_navigation.msg import BoundingBox, BoundingBoxArray, ClusterPointIndices  # noqa: E402

# jsk_recognition_msgs' md5 sums: a subscriber of JSK's types connects only when they agree
JSK_MD5 = {"BoundingBox": "f4b35de043f6031fe29bcfe43eeb9dca", "BoundingBoxArray": "c8f4a8bb1acd18ce778d183912bb472d",
           "ClusterPointIndices": "d43e94ea5e491effac7685a42b7b9d14"}


def test_the_packages_copies_have_jsks_md5_sums():
    assert {m.__name__: m._md5sum for m in (BoundingBox, BoundingBoxArray, ClusterPointIndices)} == JSK_MD5


def test_jsk_recognition_msgs_types_are_used_when_installed(tmp_path):
    fake = tmp_path / "jsk_recognition_msgs" / "msg"
    fake.mkdir(parents=True)
    (tmp_path / "jsk_recognition_msgs" / "__init__.py").write_text("")
    (fake / "__init__.py").write_text(
        "from semantic_map_navigation.msg import BoundingBox as _B, BoundingBoxArray as _A, "
        "ClusterPointIndices as _C\n"
        "class BoundingBox(_B): _type = 'jsk_recognition_msgs/BoundingBox'\n"
        "class BoundingBoxArray(_A): _type = 'jsk_recognition_msgs/BoundingBoxArray'\n"
        "class ClusterPointIndices(_C): _type = 'jsk_recognition_msgs/ClusterPointIndices'\n")
    probe = ("from semantic_map_navigation.ros import recognition_msgs, messages\n"
             "print(recognition_msgs.SOURCE, recognition_msgs.BoundingBoxArray._type,\n"
             "      type(messages.bounding_box_msg.__globals__['BoundingBox']()).__module__)")
    with_jsk = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60,
                              env=dict(os.environ, PYTHONPATH=f"{tmp_path}:{os.environ.get('PYTHONPATH', '')}"))
    assert with_jsk.returncode == 0, with_jsk.stderr
    assert with_jsk.stdout.split() == ["jsk_recognition_msgs", "jsk_recognition_msgs/BoundingBoxArray",
                                       "jsk_recognition_msgs.msg"]
    without = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert without.stdout.split()[:2] == ["semantic_map_navigation", "semantic_map_navigation/BoundingBoxArray"]
