"""The boundary CSV of the stability tools (trailer_stability, vsc_stability, dde_stability
boundary; written by delay_stability's boundary_io): rows curve,kind,omega,<x>,<y>."""
import csv


def read_boundary(path):
    """Returns (x name, y name, [(kind, [x...], [y...]), ...]) in curve order. ValueError when
    the header is not curve,kind,omega,<x>,<y>."""
    curves = {}
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r, [])
        if header[:3] != ["curve", "kind", "omega"] or len(header) < 5:
            raise ValueError("%s: unexpected header %s (allowed: curve,kind,omega,<x>,<y>)"
                             % (path, header))
        for row in r:
            if not row:
                continue
            c = curves.setdefault(int(row[0]), (row[1], [], []))
            c[1].append(float(row[3]))
            c[2].append(float(row[4]))
    return header[3], header[4], [curves[k] for k in sorted(curves)]
