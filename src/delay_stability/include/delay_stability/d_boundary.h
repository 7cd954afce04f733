// D-subdivision of a gain plane: exact stability boundaries of a rank-one loop whose
// characteristic function is affine in two gains (x, y).
//
//   continuous: D(s) = det(s I - A - e^{-s tau} b k^T),  roots s = lambda
//   discrete:   D(z) = det(z I - A - b k^T),              multipliers z (A: the map without
//                                                          feedback, period T_s)
//   k = k0 + x k1 + y k2,  so  D = d0(s) + x d1(s) + y d2(s)   (matrix determinant lemma:
//   D = det(M) - w k^T adj(M) b, M = s I - A, w = e^{-s tau} or 1).
//
// A root crosses the stability boundary at s = i omega (continuous) or z = e^{i theta}
// (discrete). s = 0 (z = 1) gives one real equation: the static line. omega > 0 (0 < theta < pi)
// gives a 2 x 2 real linear system for (x, y): the Hopf (sampled) curves, traced adaptively in
// omega (midpoint refinement where the curve bends), split where the system is singular (a
// branch runs to infinity). theta = pi gives one more line (z = -1). The plane is then cut into
// faces by the clipped curves; each face's number of unstable roots is constant and is taken
// from a caller-supplied count (the root engine), and faces with equal counts are merged.
//
// Generic: no vehicle knowledge (moves to delay_stability with the root engine).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <string>
#include <vector>

namespace delay_stability {

struct AffineLoop {
  Eigen::MatrixXd A;       // n x n
  Eigen::VectorXd b;       // n: input of the (delayed) scalar
  Eigen::VectorXd k0;      // n: feedback row at x = y = 0
  Eigen::VectorXd k1, k2;  // n: d k / dx, d k / dy
  double tau = 0.0;        // delay [s] (continuous only)
  double T_s = 0.0;        // > 0: discrete map of period T_s [s]; theta = omega T_s
  bool discrete() const { return T_s > 0.0; }
};

// Throws std::invalid_argument naming what is wrong (sizes, non-finite, tau < 0 with T_s > 0).
void validateAffineLoop(const AffineLoop& L);

struct AffineValue {
  std::complex<double> d0, d1, d2;  // D(s; x, y) = d0 + x d1 + y d2
  std::complex<double> p;           // det(s I - A): the open loop's part of d0
  double scale = 0.0;               // |det M| + |w| (|c0| + |c1| + |c2|): size of the terms
};
// The three coefficients at s (continuous lambda or discrete z).
AffineValue affineCharacteristic(const AffineLoop& L, std::complex<double> s);

enum class CrossingKind { kStatic, kHopf, kSampled };
const char* crossingKindName(CrossingKind k);  // "static", "hopf", "sampled"

struct GainWindow {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
};
// Throws std::invalid_argument unless finite and lo < hi on both axes ("empty window").
void validateWindow(const GainWindow& w);

struct CurvePoint {
  double omega = 0.0;  // crossing frequency [rad/s] (discrete: theta / T_s)
  double x = 0.0, y = 0.0;
};

struct BoundaryCurve {
  CrossingKind kind = CrossingKind::kHopf;
  std::vector<CurvePoint> points;  // inside the window; ordered by omega (lines: along the line)
  // Side (relative to the direction of travel) into which the crossing root moves to the
  // unstable half plane / outside the unit circle: +1 left, -1 right, 0 mixed or undetermined.
  int unstable_side = 0;
  int crossing_roots = 2;  // roots that cross together: 2 (pair) or 1 (real: lambda = 0, z = +-1)
};

struct BoundaryOptions {
  double flatness = 3e-4;   // midpoint deviation allowed, relative to the window size
  double max_chord = 0.02;  // longest segment inside the window, relative to the window size
  int initial = 400;        // initial omega samples
  int max_depth = 30;       // refinement depth per initial interval
  double omega_max = 0.0;   // 0: from the magnitude bound (no crossing inside the window beyond)
};

struct BoundaryStats {
  long evaluations = 0;     // affineCharacteristic calls
  int singular_points = 0;  // omega where the 2 x 2 system is singular
  int branch_ends = 0;      // ends of the traced branches (omega -> 0, singular, omega_max)
  double omega_max = 0.0;   // upper end of the traced range [rad/s]
};

// Traces every boundary curve and clips it to the window. Throws std::invalid_argument on an
// empty window or a singular configuration (the gains do not enter D, or lambda = 0 is a root
// for every gain).
std::vector<BoundaryCurve> traceBoundary(const AffineLoop& L, const GainWindow& w,
                                         const BoundaryOptions& opt = {},
                                         BoundaryStats* stats = nullptr);

struct Region {
  std::vector<Eigen::Vector2d> vertices;             // outer boundary, counter-clockwise
  std::vector<std::vector<Eigen::Vector2d>> holes;   // clockwise
  double area = 0.0;                                 // outer minus holes
  int unstable_roots = 0;                            // from the count function at `sample`
  Eigen::Vector2d sample = Eigen::Vector2d::Zero();  // a point strictly inside
};

// Faces of the window cut by the curves, merged where neighbouring faces have the same count.
// `count(x, y)` returns the number of unstable roots (called once per face).
std::vector<Region> assembleRegions(const std::vector<BoundaryCurve>& curves, const GainWindow& w,
                                    const std::function<int(double, double)>& count);

// Liang-Barsky clip of the segment p + t (q - p), t in [0, 1], to the closed box [lo, hi]
// (per coordinate): false when they do not meet, else [t0, t1] is the part inside.
bool clipSegmentToBox(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& lo,
                      const Eigen::Vector2d& hi, double& t0, double& t1);

// Signed area of a closed polygon (shoelace).
double polygonArea(const std::vector<Eigen::Vector2d>& p);
// Point in polygon (even-odd rule).
bool insidePolygon(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector2d& q);
// Point inside a region (outer boundary and not in a hole).
bool insideRegion(const Region& r, const Eigen::Vector2d& q);

}  // namespace delay_stability
