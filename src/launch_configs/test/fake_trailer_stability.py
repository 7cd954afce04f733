#!/usr/bin/python3
"""Stand-in for `trailer_stability` (and, with --steer, `vsc_stability`) in the bag_report tests: checks the command line of
doc/interfaces.md (subcommand, --params file with every vehicle key, --speed, gains, ranges) and
answers with fixed, known results: roots -0.4 +- 1i and -1.2; chart max_re = 0.5 P_Y - 0.01
(stable iff P_Y < 0.02). Every call is appended to $FAKE_LOG as a JSON list of its arguments."""
import json
import os
import sys

import numpy as np
import yaml

KEYS = ("m1", "m2", "J1", "J2", "e_f", "e_r", "b", "l_c", "l_2", "C_F", "C_R", "C_T")
VSC_KEYS = ("m", "I_z", "a", "b", "C_f", "C_r", "mu_f", "mu_r")  # as vsc_stability (--steer)


def flag(args, name, required=True):
    if name in args:
        return args[args.index(name) + 1]
    if required:
        sys.stderr.write("fake_trailer_stability: missing %s\n" % name)
        sys.exit(2)
    return None


def main(args):
    if os.environ.get("FAKE_LOG"):
        with open(os.environ["FAKE_LOG"], "a") as f:
            f.write(json.dumps(args) + "\n")
    if not args or args[0] not in ("roots", "chart"):
        sys.exit(2)
    with open(flag(args, "--params")) as f:
        veh = yaml.safe_load(f)
    vsc = "--steer" in args
    missing = [k for k in (VSC_KEYS if vsc else KEYS) if k not in veh]
    if missing:
        sys.stderr.write("fake_trailer_stability: --params lacks %s\n" % missing)
        sys.exit(2)
    float(flag(args, "--speed"))
    float(flag(args, "--delay", required=False) or 0.0)
    if args[0] == "roots":
        g = [float(x) for x in flag(args, "--gains").split(",")]
        assert len(g) == (2 if vsc else 3) and "--json" in args
        print(json.dumps({"roots": [{"re": -0.4, "im": 1.0}, {"re": -0.4, "im": -1.0},
                                    {"re": -1.2, "im": 0.0}], "max_re": -0.4, "stable": True}))
        return 0
    float(flag(args, "--ppsi2"))
    ry = flag(args, "--py").split(":")
    r1 = flag(args, "--ppsi1").split(":")
    with open(flag(args, "--out"), "w") as f:
        f.write("PY,Ppsi1,max_re,unstable_roots\n")
        for p1 in np.linspace(float(r1[0]), float(r1[1]), int(r1[2])):
            for py in np.linspace(float(ry[0]), float(ry[1]), int(ry[2])):
                m = 0.5 * py - 0.01
                f.write("%r,%r,%r,%d\n" % (py, p1, m, 1 if m > 0 else 0))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
