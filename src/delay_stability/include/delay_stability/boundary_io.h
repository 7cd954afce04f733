// Files of the exact boundaries and margin maps (generic: no vehicle knowledge; written by both
// stability tools and read by the plot scripts).
//
//   boundary CSV:  curve,kind,omega,<x>,<y>        one row per point (kind static|hopf|sampled)
//   regions CSV:   region,unstable_roots,ring,<x>,<y>   ring 0 = outer boundary, 1.. = holes
//   margin CSV:    <x>,<y>,tau_margin,omega,delay_helps   (tau_margin inf = every tau stable)
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "delay_stability/d_boundary.h"
#include "delay_stability/delay_margin.h"
#include "sim_core/json.h"

namespace delay_stability {

// Throws std::runtime_error when the file cannot be written.
void writeBoundaryCsv(const std::string& path, const std::vector<BoundaryCurve>& curves,
                      const std::string& x = "PY", const std::string& y = "Ppsi1");
void writeRegionsCsv(const std::string& path, const std::vector<Region>& regions,
                     const std::string& x = "PY", const std::string& y = "Ppsi1");
void writeMarginCsv(const std::string& path, const std::vector<MarginPoint>& pts,
                    const std::string& x = "PY", const std::string& y = "Ppsi1");

// JSON members (an object the tools add their own members to): "curves": [...],
// "point_count": N, "points": [{curve, kind, omega, x, y}], "regions": [...] (x, y are the two
// gains, as in the CSV).
sim_core::json::Json boundaryJson(const std::vector<BoundaryCurve>& curves,
                                  const std::vector<Region>& regions);
// "points": .., "stable_at_zero": .., "stable_every_tau": .., "delay_helps": {...}.
sim_core::json::Json marginJson(const std::vector<MarginPoint>& pts,
                                const std::vector<double>& levels);

// "out.csv" -> "out<suffix>" (or out + suffix when there is no .csv).
std::string sidecarName(const std::string& out, const std::string& suffix);

}  // namespace delay_stability
