#!/usr/bin/python3
"""rostest: an attacker on loopback against the authenticated rig link (protocol v2).

The test runs as root and uses raw sockets: it sniffs the genuine datagrams on `lo` (AF_PACKET)
and sends its own with a hand-made IP/UDP header whose source is the peer's own address and
port, to the driver (as the rig) and to rig_rt (as the driver). While the genuine closed loop
holds the trailer straight it sends: forged v1 packets (valid CRC-32), forged v2 packets under
another key id and under the right key id with a wrong MAC, bit-flipped copies of genuine
packets, and replays of captured genuine packets, at once and seconds later. Throughout, no
forged value reaches `state` (the forged measurements carry Y = 0.5 m, |psi2| ~ 1 rad), the rig
stays straight, the genuine link stays up and armed, and every kind is counted by the driver.
Then rig_rt is killed (roslaunch restarts it: a new session B) and session A, captured before,
is replayed from the new rig's address and port: rejected as a stale session.

With ~mode wrong_key (rig_wrong_key.test) the driver holds another key: the link stays down
with diagnostics ERROR "authentication failed (key id <driver's> vs <rig's>)"."""
import collections
import ctypes
import os
import random
import signal
import socket
import struct
import sys
import threading
import time
import unittest
import zlib

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_test_common import (DRIVER, EMULATOR, Monitor, call_trigger,  # noqa: E402
                             own_rig_rt_pid, set_emulator_state, wait_param, window_max)
from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402

LO = "127.0.0.1"
MEAS_V2, CMD_V2 = 96, 72


RAW = socket.socket(socket.AF_INET, socket.SOCK_RAW, socket.IPPROTO_RAW)


def raw_send(src_port, dst_port, payload):
    """One UDP datagram 127.0.0.1:src_port -> 127.0.0.1:dst_port through a raw IP socket (the
    kernel fills in the IP checksum; UDP checksum 0 = none)."""
    ip = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 28 + len(payload), random.randint(0, 65535), 0,
                     64, socket.IPPROTO_UDP, 0, socket.inet_aton(LO), socket.inet_aton(LO))
    udp = struct.pack("!HHHH", src_port, dst_port, 8 + len(payload), 0)
    RAW.sendto(ip + udp + payload, (LO, 0))


class Sniffer(object):
    """Keeps the UDP payloads seen on lo from two ports, per (source, destination) port. A
    classic BPF filter in the kernel passes only UDP from those ports, so that the test does not
    parse (and burn CPU on) the ROS traffic on lo."""

    def __init__(self, port_a, port_b):
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
        # ldh [12]; jeq IPv4; ldb [23]; jeq UDP; ldh [34] (source port, IHL 5); jeq a; jeq b
        code = [(0x28, 0, 0, 12), (0x15, 0, 6, 0x0800), (0x30, 0, 0, 23), (0x15, 0, 4, 17),
                (0x28, 0, 0, 34), (0x15, 1, 0, port_a), (0x15, 0, 1, port_b),
                (0x06, 0, 0, 0xFFFF), (0x06, 0, 0, 0)]
        prog = b"".join(struct.pack("HBBI", *c) for c in code)
        self.buf = ctypes.create_string_buffer(prog)
        fprog = struct.pack("HL", len(code), ctypes.addressof(self.buf))
        self.sock.setsockopt(socket.SOL_SOCKET, 26, fprog)  # SO_ATTACH_FILTER
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.1)
        self.lock = threading.Lock()
        self.got = {}  # (src port, dst port) -> deque of (time, payload)
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.stop:
            try:
                frame, addr = self.sock.recvfrom(65535)
            except socket.timeout:
                continue
            if addr[2] != socket.PACKET_HOST or len(frame) < 14 + 28:
                continue  # each loopback packet is seen twice (outgoing and host)
            ip = frame[14:]
            ihl = 4 * (ip[0] & 15)
            sport, dport, ulen, _ = struct.unpack("!HHHH", ip[ihl:ihl + 8])
            with self.lock:
                q = self.got.setdefault((sport, dport), collections.deque(maxlen=5000))
                q.append((time.time(), bytes(ip[ihl + 8:ihl + ulen])))

    def between(self, sport, dport, size, n=None):
        """The payloads of that size from sport to dport (the newest n)."""
        with self.lock:
            q = list(self.got.get((sport, dport), ()))[-n:] if n else \
                list(self.got.get((sport, dport), ()))
        return [p for (_, p) in q if len(p) == size]

    def close(self):
        self.stop = True
        self.thread.join()
        self.sock.close()


def v1_measurement(seq, encoder, psi2_raw):
    body = struct.pack("<4sHHIQiHHiHHIQ", b"TRGM", 1, 4, seq, int(time.monotonic() * 1e6),
                       encoder, 3021, psi2_raw, -300000, 15000, 0, 0, 0)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def v1_command(seq, pulse):
    body = struct.pack("<4sHHIQHH", b"TRGC", 1, 1, seq, int(time.monotonic() * 1e6), pulse, 0)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def v2_forged(magic, key_id, size, payload):
    """A v2 packet with a made-up session, counter far ahead, and a random 'MAC'."""
    head = struct.pack("<4sHH4sQQQQ", magic, 2, 5, key_id, random.getrandbits(64), 1 << 40,
                       random.getrandbits(64), random.getrandbits(64))
    return head + payload + os.urandom(16)


def forged_meas_payload():
    # Y = 0.5 m (250000 + 50000 counts), psi2 ~ 1 rad, as v1 bytes 12..47.
    return struct.pack("<QiHHiHHIQ", int(time.monotonic() * 1e6), 300000, 3021, 13700, -300000,
                       15000, 0, 0, 0)


def forged_cmd_payload():
    return struct.pack("<QHH", int(time.monotonic() * 1e6), 20000, 0)  # 2000 us, the end stop


def flipped(p):
    b = bytearray(p)
    i = random.randrange(len(b))
    b[i] ^= 1 << random.randrange(8)
    return bytes(b)


def diag_int(m, key):
    v = m.diag_value(key)
    return int(v) if v is not None else -1


class RigAttack(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rig_attack_test")
        cls.m = Monitor()
        cls.port_file = rospy.get_param("~port_file")

    def wait_link(self):
        self.m.wait(lambda m: m.states > 50 and m.truth is not None and m.diag is not None and
                    m.diag_value("link up") == "True", 30.0, "the genuine link")

    def test_attacks_change_nothing(self):
        if rospy.get_param("~mode", "") == "wrong_key":
            return self.wrong_key()
        self.wait_link()
        drv_port = wait_param(DRIVER + "/bound_port")
        rig_port = wait_param(EMULATOR + "/rig_port")
        key_id = bytes.fromhex(rospy.get_param("/rig_rt/key_id").strip())
        sniff = Sniffer(rig_port, drv_port)
        try:
            self.assertTrue(call_trigger(DRIVER + "/arm").success)
            set_emulator_state(Y=0.01, psi2=0.03)
            t_set = time.time()

            def settled(m):  # held straight for the last second
                now = time.time()
                return (now - t_set > 2.0 and
                        window_max(m.truth_hist, now - 1.0, now, lambda x: abs(x.psi2)) < 0.01 and
                        window_max(m.truth_hist, now - 1.0, now, lambda x: abs(x.Y)) < 0.005)
            self.m.wait(settled, 30.0, "the genuine loop holding the trailer straight")
            meas_a = sniff.between(rig_port, drv_port, MEAS_V2)
            cmds_a = sniff.between(drv_port, rig_port, CMD_V2)
            self.assertGreater(len(meas_a), 100)
            self.assertGreater(len(cmds_a), 100)
            before = {k: diag_int(self.m, k) for k in
                      ("bad MAC", "wrong key id", "unauthenticated (v1) packets",
                       "replayed or old packets", "link loss events", "rig sessions")}
            t0 = time.time()
            with self.m.lock:
                baseline = window_max(self.m.truth_hist, t0 - 1.0, t0, lambda x: abs(x.psi2))
            late = self.flood(sniff, rig_port, drv_port, key_id, meas_a, cmds_a, t0)
            t1 = time.time()
            time.sleep(1.5)  # a diagnostics period after the attack
            self.check_attack_outcome(t0, t1, baseline, late, before)
            self.replay_session_a(drv_port, meas_a, cmds_a)
        finally:
            sniff.close()

    def flood(self, sniff, rig_port, drv_port, key_id, meas_a, cmds_a, t0):
        """8 s of forged, replayed and flipped packets both ways (v1, v2 under another key id
        and under ours, replays at once and, from 3 s on, the captured ones seconds later).
        Returns what is left of the late replays (nothing when all were sent)."""
        end = t0 + 8.0
        late = list(meas_a[:200]) + [None] + list(cmds_a[:200])
        seq = 1 << 30
        while time.time() < end:
            seq += 1
            # As the rig, to the driver.
            raw_send(rig_port, drv_port, v1_measurement(seq, 300000, 13700))
            raw_send(rig_port, drv_port,
                     v2_forged(b"TRGM", os.urandom(4), MEAS_V2, forged_meas_payload()))
            raw_send(rig_port, drv_port,
                     v2_forged(b"TRGM", key_id, MEAS_V2, forged_meas_payload()))
            for p in sniff.between(rig_port, drv_port, MEAS_V2, n=3):
                raw_send(rig_port, drv_port, p)  # replayed at once
                raw_send(rig_port, drv_port, flipped(p))
            # As the driver, to the rig.
            raw_send(drv_port, rig_port, v1_command(seq, 20000))
            raw_send(drv_port, rig_port,
                     v2_forged(b"TRGC", key_id, CMD_V2, forged_cmd_payload()))
            for p in sniff.between(drv_port, rig_port, CMD_V2, n=3):
                raw_send(drv_port, rig_port, p)
                raw_send(drv_port, rig_port, flipped(p))
            if late and time.time() > t0 + 3.0:  # seconds later, 10 per round
                for _ in range(min(10, len(late))):
                    p = late.pop(0)
                    if p is None:
                        continue
                    if len(p) == MEAS_V2:
                        raw_send(rig_port, drv_port, p)
                    else:
                        raw_send(drv_port, rig_port, p)
            time.sleep(0.004)
        return late

    def check_attack_outcome(self, t0, t1, baseline, late, before):
        """Nothing forged reached state or the servo, the genuine link stayed up, and the
        driver counted the attack by reason (before: its counters before the attack)."""
        with self.m.lock:
            states = [s for (t, s) in self.m.state_hist if t0 <= t <= t1]
            diags = [d for (t, d) in self.m.diag_hist if t0 + 0.5 <= t <= t1]
            truth_psi2 = window_max(self.m.truth_hist, t0, t1, lambda x: abs(x.psi2))
            truth_Y = window_max(self.m.truth_hist, t0, t1, lambda x: abs(x.Y))
            target = max(abs(v) for (t, v) in self.m.target_hist if t0 <= t <= t1)
        print("truth |psi2| max: %.4f rad in the second before the attack, %.4f during it; "
              "|Y| max %.4f m; servo target max %.4f rad" % (baseline, truth_psi2, truth_Y,
                                                            target))
        self.assertFalse(late, "the late replay was sent")
        self.assertGreater(len(states), 500, "the genuine state kept coming")
        self.assertLess(max(abs(s.Y) for s in states), 0.05, "a forged Y reached state")
        self.assertLess(max(abs(s.psi2) for s in states), 0.1, "a forged psi2 reached state")
        self.assertLess(truth_psi2, 0.015, "the rig left the genuine loop's hold")
        self.assertLess(truth_Y, 0.01)
        self.assertLess(target, 0.1, "the servo followed a forged command")
        self.assertGreater(len(diags), 3)
        for d in diags:
            self.assertNotEqual(d.level, DiagnosticStatus.ERROR, d.message)
        self.assertEqual(self.m.diag_value("link up"), "True")
        self.assertEqual(self.m.diag_value("armed"), "True")
        self.assertEqual(diag_int(self.m, "link loss events"), before["link loss events"])
        for k in ("bad MAC", "wrong key id", "unauthenticated (v1) packets",
                  "replayed or old packets"):
            self.assertGreater(diag_int(self.m, k), before[k] + 100, k)
        self.assertEqual(diag_int(self.m, "rig sessions"), before["rig sessions"])

    def replay_session_a(self, drv_port, meas_a, cmds_a):
        """Session A (meas_a, cmds_a captured) replayed after a rig_rt restart (session B),
        from B's address: dropped as stale, the new rig does not move."""
        # Session A captured; rig_rt restarts (session B); A replayed from B's address.
        pid = own_rig_rt_pid(self.port_file)
        self.assertIsNotNone(pid)
        os.kill(pid, signal.SIGKILL)
        self.m.wait(lambda m: m.diag_value("link up") == "False", 5.0, "link lost")
        self.m.wait(lambda m: m.diag_value("link up") == "True", 20.0, "session B")
        with open(self.port_file) as f:
            new_port = int(f.read())
        time.sleep(1.2)
        stale0 = diag_int(self.m, "stale session packets")
        sessions0 = diag_int(self.m, "rig sessions")
        t2 = time.time()
        for p in meas_a:
            raw_send(new_port, drv_port, p)
        for p in cmds_a:  # armed commands of session A, to the new rig
            raw_send(drv_port, new_port, p)
        time.sleep(1.5)
        t3 = time.time()
        with self.m.lock:
            seqs = [r.sequence for (t, r) in self.m.raw_hist if t >= t2]
            target = max(abs(v) for (t, v) in self.m.target_hist if t2 <= t <= t3)
        self.assertGreater(diag_int(self.m, "stale session packets"),
                           stale0 + len(meas_a) // 2)
        self.assertEqual(diag_int(self.m, "rig sessions"), sessions0)
        self.assertEqual(self.m.diag_value("link up"), "True")
        self.assertTrue(all(b > a for a, b in zip(seqs, seqs[1:])),
                        "a replayed packet of session A reached rig_raw")
        self.assertEqual(target, 0.0, "session A's armed commands moved the new rig")

    def wrong_key(self):
        other = rospy.get_param("/other_key_id").strip()  # rig_keygen's line
        rig = rospy.get_param("/rig_rt/key_id").strip()
        self.assertNotEqual(other, rig)
        want = "authentication failed (key id %s vs %s)" % (other, rig)
        self.m.wait(lambda m: m.diag is not None and m.diag.message == want, 20.0, want)
        time.sleep(3.0)
        with self.m.lock:
            self.assertEqual(self.m.states, 0, "no state without the key")
            self.assertEqual(self.m.diag.level, DiagnosticStatus.ERROR)
            self.assertEqual(self.m.diag.message, want)
        self.assertEqual(self.m.diag_value("link up"), "False")
        self.assertGreater(int(self.m.diag_value("wrong key id")), 100)


if __name__ == "__main__":
    rostest.rosrun("rig_driver", "rig_attack", RigAttack)
