"""sim_demo's check that the master on its port is its own roslaunch's (a port taken by another program)."""
import os
import subprocess
import sys
import threading
import time
import xmlrpc.server

import pytest

from rosstuhl_sim.sim_chair_client import master_is_child

# A stand-in for any ROS XML-RPC server (a node's or a master's): it answers getPid with its own pid.
SERVER = """
import os, sys, xmlrpc.server
s = xmlrpc.server.SimpleXMLRPCServer(("127.0.0.1", 0), logRequests=False)
s.register_function(lambda caller: (1, "", os.getpid()), "getPid")
print(s.server_address[1], flush=True)
s.serve_forever()
"""


@pytest.fixture
def child_server():
    proc = subprocess.Popen([sys.executable, "-c", SERVER], stdout=subprocess.PIPE, text=True)
    try:
        port = int(proc.stdout.readline())
        yield f"http://127.0.0.1:{port}", proc
    finally:
        proc.kill()
        proc.wait(5)


def test_the_masters_parent_decides(child_server):
    uri, _ = child_server
    assert master_is_child(uri, os.getpid())          # started by this process: ours
    assert not master_is_child(uri, os.getppid())     # someone else's child


def test_a_server_in_another_process_tree_is_not_ours():
    server = xmlrpc.server.SimpleXMLRPCServer(("127.0.0.1", 0), logRequests=False)
    server.register_function(lambda caller: (1, "", os.getpid()), "getPid")
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        assert not master_is_child(f"http://127.0.0.1:{server.server_address[1]}", os.getpid())
    finally:
        server.shutdown()


def test_nothing_listening_or_a_bad_answer_is_not_ours(child_server):
    uri, proc = child_server
    proc.kill()
    proc.wait(5)
    deadline = time.monotonic() + 5
    while master_is_child(uri, os.getpid()) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not master_is_child(uri, os.getpid())
    server = xmlrpc.server.SimpleXMLRPCServer(("127.0.0.1", 0), logRequests=False)
    server.register_function(lambda caller: (1, "", "not a pid"), "getPid")
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        assert not master_is_child(f"http://127.0.0.1:{server.server_address[1]}", os.getpid())
    finally:
        server.shutdown()
