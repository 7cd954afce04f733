#!/usr/bin/python3
"""rostest: two emulated rigs with their closed loops at once (two_rigs.test). For each
namespace: the driver and rig_rt bound different OS-chosen ports, the link comes up, arming
works, a perturbation of the trailer (psi2 = 0.08 rad) decays below 0.01 rad in both at the same
time, and no driver counts foreign datagrams (the rigs do not cross-talk)."""
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import Trigger
from trailer_msgs.msg import CarTrailerState
from trailer_msgs.srv import SetState


class Rig(object):
    def __init__(self, ns):
        self.ns = ns
        self.lock = threading.Lock()
        self.truth = None
        self.diag = {}
        rospy.Subscriber("/%s/rig_emulator/truth" % ns, CarTrailerState, self._on_truth,
                         queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag, queue_size=100)

    def _on_truth(self, m):
        with self.lock:
            self.truth = m

    def _on_diag(self, m):
        for s in m.status:
            if s.name.startswith("%s/rig_driver" % self.ns) or ("/%s/" % self.ns) in s.name:
                if "rig link" in s.name:
                    with self.lock:
                        self.diag = {kv.key: kv.value for kv in s.values}

    def call(self, srv, typ, *args):
        rospy.wait_for_service(srv, timeout=30.0)
        return rospy.ServiceProxy(srv, typ)(*args)


def wait(pred, timeout, what):
    end = time.time() + timeout
    while time.time() < end and not rospy.is_shutdown():
        if pred():
            return
        time.sleep(0.02)
    raise AssertionError("timed out after %g s waiting for %s" % (timeout, what))


class TwoRigs(unittest.TestCase):
    def test_both_closed_loops_work_at_once(self):
        rospy.init_node("two_rigs_test")
        rigs = [Rig(ns) for ns in rospy.get_param("~namespaces").split()]
        for r in rigs:
            wait(lambda: rospy.has_param("/%s/rig_driver/bound_port" % r.ns) and
                 rospy.has_param("/%s/rig_emulator/rig_port" % r.ns), 30.0, r.ns + " ports")
        ports = [rospy.get_param("/%s/rig_driver/bound_port" % r.ns) for r in rigs] + \
                [rospy.get_param("/%s/rig_emulator/rig_port" % r.ns) for r in rigs]
        self.assertEqual(len(set(ports)), len(ports), ports)
        for r in rigs:
            wait(lambda: r.truth is not None and r.diag.get("link up") == "True", 30.0,
                 r.ns + " link up")
        for r in rigs:
            s = CarTrailerState()
            s.psi2 = 0.08
            self.assertTrue(r.call("/%s/rig_emulator/reset" % r.ns, SetState, s).success)
            res = r.call("/%s/rig_driver/arm" % r.ns, Trigger)
            self.assertTrue(res.success, r.ns + ": " + res.message)
        t0 = time.time()
        for r in rigs:
            wait(lambda: time.time() - t0 > 2.0 and abs(r.truth.psi2) < 0.01 and
                 abs(r.truth.Y) < 0.01, 30.0, r.ns + " convergence")
        for r in rigs:
            with r.lock:
                self.assertEqual(r.diag.get("armed"), "True", r.ns)
                self.assertEqual(r.diag.get("foreign datagrams"), "0", r.ns)


if __name__ == "__main__":
    rostest.rosrun("launch_configs", "two_rigs", TwoRigs)
