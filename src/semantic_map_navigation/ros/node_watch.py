"""Waiting for another node of the graph to finish, through the master (no rospy node needed)."""
import time
import xmlrpc.client

import rosgraph


def node_running(master, name):
    """True while `name` is registered with the master and answers on its API."""
    try:
        uri = master.lookupNode(name)
    except (rosgraph.MasterError, OSError):
        return False
    try:
        code, _, _ = xmlrpc.client.ServerProxy(uri).getPid("/node_watch")
    except (OSError, xmlrpc.client.Error):
        return False  # registered but gone (killed without unregistering)
    return code == 1


def wait_until_node_ends(name, caller="/node_watch", poll=1.0, appear_timeout=120.0, say=print):
    """Block until node `name` has started and then ended.  Raises RuntimeError when no master
    answers, or when the node does not appear within `appear_timeout` seconds (0: no bound)."""
    master = rosgraph.Master(caller)
    if not rosgraph.is_master_online():
        raise RuntimeError(f"no ROS master at {rosgraph.get_master_uri()}: cannot wait for {name}")
    start = time.monotonic()
    while not node_running(master, name):
        if appear_timeout and time.monotonic() - start > appear_timeout:
            raise RuntimeError(f"{name} did not start within {appear_timeout:.0f} s")
        time.sleep(poll)
    say(f"waiting for {name} to finish")
    while node_running(master, name):
        time.sleep(poll)
