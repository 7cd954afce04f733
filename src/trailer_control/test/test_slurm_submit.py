#!/usr/bin/python3
"""trailer_batch submit --scheduler slurm on a real one-node Slurm cluster that this test starts
and stops itself, private to the test:

- its own munge key and socket (munged --key-file --socket, AuthInfo=socket= in slurm.conf), its
  own state, spool and log directories and ClusterName, all in a temporary directory;
- SlurmctldPort and SlurmdPort: Slurm's daemons bind their ports themselves (they cannot be
  handed a socket bound by us), so "let the OS choose" is not available. What this test does
  instead of "pick a free port, close it, hope": it asks the OS for two free ports, starts the
  daemons on them and then checks, through /proc/net/tcp{,6} and the daemons' own fd tables,
  that the listening socket of each port belongs to that very daemon process. If another
  process took a port in between (or the daemon could not bind), the daemons are stopped and
  the whole start is retried with new ports (up to 5 times). So a collision is detected, never
  silently shared;
- the daemons (munged, slurmctld, slurmd) run in the foreground as children of this test and
  exactly those processes are stopped at the end;
- a machine-wide lock (flock on /tmp/trailer_suite_heavy.lock) makes two heavy test runs on one
  machine take turns.

It runs `trailer_batch submit --scheduler slurm --shards 4 --wait` and checks that the merged
CSV (and its sidecar) is byte-identical to the unsharded sweep. Skipped (with the reason) only
when the test is not root: slurmctld/slurmd run with SlurmUser=root here.
"""
import fcntl
import os
import random
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest

LOCK = "/tmp/trailer_suite_heavy.lock"
HERE = os.path.dirname(os.path.abspath(__file__))
VEHICLE = os.path.join(HERE, "..", "..", "trailer_dynamics", "config", "car_trailer_full.yaml")


def trailer_batch():
    from catkin.find_in_workspaces import find_in_workspaces

    found = find_in_workspaces(["libexec"], project="trailer_control", path="trailer_batch",
                               first_match_only=True)
    if not found:
        raise RuntimeError("trailer_batch not found in the catkin workspaces (build it first)")
    return found[0]


def free_ports(n):
    socks, ports = [], []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.bind(("", 0))
        socks.append(s)
        ports.append(s.getsockname()[1])
    for s in socks:
        s.close()
    return ports


def listening_inodes(port):
    """Socket inodes listening on TCP `port` (IPv4 and IPv6)."""
    out = set()
    for f in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            with open(f) as fh:
                lines = fh.read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            p = line.split()
            if int(p[1].rsplit(":", 1)[1], 16) == port and p[3] == "0A":  # LISTEN
                out.add(p[9])
    return out


def owns_socket(pid, inodes):
    try:
        for fd in os.listdir("/proc/%d/fd" % pid):
            try:
                link = os.readlink("/proc/%d/fd/%s" % (pid, fd))
            except OSError:
                continue
            if link.startswith("socket:[") and link[8:-1] in inodes:
                return True
    except OSError:
        pass
    return False


class Cluster:
    def __init__(self, root):
        self.root = root
        self.procs = []
        self.env = dict(os.environ)

    def _spawn(self, name, cmd):
        with open(os.path.join(self.root, "log", name + ".stdout"), "w") as log:
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env)
        self.procs.append((name, p))
        return p

    def stop(self):
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in reversed(self.procs):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.procs = []

    def pids(self):
        return [p.pid for _, p in self.procs]

    def start_munge(self):
        key = os.path.join(self.root, "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        self.munge_socket = os.path.join(self.root, "munge", "munge.socket")
        p = self._spawn("munged", [
            "munged", "--foreground", "--force", "--key-file", key, "--socket", self.munge_socket,
            "--pid-file", os.path.join(self.root, "munge", "munged.pid"),
            "--log-file", os.path.join(self.root, "log", "munged.log"),
            "--seed-file", os.path.join(self.root, "munge", "munged.seed")])
        deadline = time.time() + 20
        while time.time() < deadline:
            if p.poll() is not None:
                raise RuntimeError("munged exited with %d (see %s/log)" % (p.returncode, self.root))
            r = subprocess.run("munge -n -S '%s' | unmunge -S '%s'" % (
                self.munge_socket, self.munge_socket), shell=True, capture_output=True)
            if r.returncode == 0:
                return
            time.sleep(0.1)
        raise RuntimeError("munged did not answer on %s" % self.munge_socket)

    def write_conf(self, ctld_port, slurmd_port):
        host = socket.gethostname().split(".")[0]
        r = self.root
        conf = "\n".join([
            "ClusterName=t%d" % os.getpid(),
            "SlurmctldHost=%s" % host,
            "SlurmctldPort=%d" % ctld_port,
            "SlurmdPort=%d" % slurmd_port,
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            "AuthInfo=socket=%s" % self.munge_socket,
            "StateSaveLocation=%s/state" % r,
            "SlurmdSpoolDir=%s/spool" % r,
            "SlurmctldPidFile=%s/slurmctld.pid" % r,
            "SlurmdPidFile=%s/slurmd.pid" % r,
            "SlurmctldLogFile=%s/log/slurmctld.log" % r,
            "SlurmdLogFile=%s/log/slurmd.log" % r,
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "ReturnToService=2",
            "MpiDefault=none",
            "SchedulerType=sched/builtin",
            "JobCompType=jobcomp/none",
            "AccountingStorageType=accounting_storage/none",
            "InactiveLimit=0",
            "MinJobAge=300",
            "NodeName=%s CPUs=%d State=UNKNOWN" % (host, os.cpu_count() or 1),
            "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
            ""])
        path = os.path.join(r, "slurm.conf")
        with open(path, "w") as f:
            f.write(conf)
        self.env["SLURM_CONF"] = path
        return path

    def start_slurm(self):
        for attempt in range(5):
            ctld_port, slurmd_port = free_ports(2)
            conf = self.write_conf(ctld_port, slurmd_port)
            ctld = self._spawn("slurmctld", ["slurmctld", "-D", "-i", "-f", conf])
            slurmd = self._spawn("slurmd", ["slurmd", "-D", "-f", conf])
            ok = self._wait_owned([(ctld, ctld_port), (slurmd, slurmd_port)])
            if ok:
                self.ports = (ctld_port, slurmd_port)
                return self._wait_idle()
            # a port was taken by someone else, or a daemon failed: stop ours, retry
            for name, p in list(self.procs):
                if p in (ctld, slurmd):
                    if p.poll() is None:
                        p.terminate()
                    p.wait()
                    self.procs.remove((name, p))
        raise RuntimeError("could not start slurmctld/slurmd on private ports (see %s/log)"
                           % self.root)

    def _wait_owned(self, pairs, timeout=30):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if any(p.poll() is not None for p, _ in pairs):
                return False
            if all(owns_socket(p.pid, listening_inodes(port)) for p, port in pairs):
                return True
            if any(listening_inodes(port) and not owns_socket(p.pid, listening_inodes(port))
                   for p, port in pairs):
                return False  # someone else listens there
            time.sleep(0.1)
        return False

    def _wait_idle(self, timeout=60):
        deadline = time.time() + timeout
        last = ""
        while time.time() < deadline:
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True,
                               env=self.env)
            last = r.stdout.strip() + r.stderr.strip()
            if r.returncode == 0 and r.stdout.strip() == "idle":
                return
            time.sleep(0.3)
        raise RuntimeError("the node did not become idle: %s" % last)


class SlurmSubmitTest(unittest.TestCase):
    def setUp(self):
        if os.geteuid() != 0:
            self.skipTest("not root: this one-node Slurm cluster runs slurmctld and slurmd as "
                          "SlurmUser=root (run the test suite as root to include it)")
        for exe in ("munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "squeue",
                    "sinfo"):
            self.assertTrue(shutil.which(exe), "%s is not installed (scripts/deb-packages.txt "
                            "has slurm-wlm and munge)" % exe)
        self.lock = open(LOCK, "a")
        fcntl.flock(self.lock, fcntl.LOCK_EX)
        self.root = tempfile.mkdtemp(prefix="trailer_slurm_")
        os.chmod(self.root, 0o700)
        for d in ("munge", "state", "spool", "log", "work"):
            os.makedirs(os.path.join(self.root, d), mode=0o700)
        self.cluster = Cluster(self.root)

    def tearDown(self):
        if hasattr(self, "cluster"):
            pids = self.cluster.pids()
            self.cluster.stop()
            for pid in pids:  # exactly our daemons were started, and they are gone
                self.assertFalse(os.path.exists("/proc/%d/status" % pid) and
                                 "zombie" not in open("/proc/%d/status" % pid).read(),
                                 "daemon %d still running" % pid)
            if getattr(self, "_outcome", None) is None or not self._failed():
                shutil.rmtree(self.root, ignore_errors=True)
            else:
                print("kept %s for inspection" % self.root)
        if hasattr(self, "lock"):
            fcntl.flock(self.lock, fcntl.LOCK_UN)
            self.lock.close()

    def _failed(self):
        res = self._outcome.result if hasattr(self._outcome, "result") else None
        if res is None:
            return False
        return any(t is self for t, _ in res.failures + res.errors)

    def test_submit_four_shards_merge_byte_identical(self):
        self.cluster.start_munge()
        self.cluster.start_slurm()
        tool = trailer_batch()
        work = os.path.join(self.root, "work")
        args = ["sweep", "--params", os.path.abspath(VEHICLE), "--speed", "-1",
                "--gains", "-0.6566,6.182,10", "--vary", "PY=-1:0.2:5", "--vary",
                "Ppsi1=4:8:3", "--delay", "0.05", "--duration", "8"]
        whole = os.path.join(work, "whole.csv")
        r = subprocess.run([tool] + args + ["--threads", "2", "--out", whole],
                           capture_output=True, text=True, env=self.cluster.env)
        self.assertEqual(r.returncode, 0, r.stderr)
        job_dir = os.path.join(work, "job")
        t0 = time.time()
        r = subprocess.run([tool, "submit", "--scheduler", "slurm", "--shards", "4", "--wait",
                            "--time", "10", "--partition", "debug", "--out", job_dir] + args,
                           capture_output=True, text=True, env=self.cluster.env, timeout=600)
        if r.returncode != 0:
            self.fail("submit exited %d: %s%s%s" % (r.returncode, r.stdout, r.stderr,
                                                     self._logs(job_dir)))
        print("submit --wait took %.1f s: %s" % (time.time() - t0, r.stdout.strip()))
        self.assertRegex(r.stdout, r"array_job \d+\nmerge_job \d+")
        merged = os.path.join(job_dir, "merged.csv")
        with open(merged, "rb") as a, open(whole, "rb") as b:
            self.assertEqual(a.read(), b.read())
        with open(merged + ".meta.json", "rb") as a, open(whole + ".meta.json", "rb") as b:
            self.assertEqual(a.read(), b.read())
        for k in range(1, 5):
            self.assertTrue(os.path.isfile(os.path.join(job_dir, "shard_%d.csv" % k)))
        for f in ("shard.sh", "merge.sh", "submit.sh"):
            with open(os.path.join(job_dir, f)) as fh:
                text = fh.read()
            self.assertTrue(text.startswith("#!/bin/bash\n"), f)
            self.assertTrue(os.access(os.path.join(job_dir, f), os.X_OK), f)
        with open(os.path.join(job_dir, "shard.sh")) as fh:
            self.assertIn("#SBATCH --partition=debug", fh.read())
        # a second submission into the same directory is refused
        r = subprocess.run([tool, "submit", "--scheduler", "slurm", "--shards", "4",
                            "--out", job_dir] + args, capture_output=True, text=True,
                           env=self.cluster.env)
        self.assertEqual(r.returncode, 2, r.stderr)

    def _logs(self, job_dir):
        out = ""
        for d in (os.path.join(job_dir, "logs"), os.path.join(self.root, "log")):
            if os.path.isdir(d):
                for f in sorted(os.listdir(d)):
                    try:
                        with open(os.path.join(d, f)) as fh:
                            out += "\n--- %s\n%s" % (f, fh.read()[-2000:])
                    except OSError:
                        pass
        return out


if __name__ == "__main__":
    unittest.main()
