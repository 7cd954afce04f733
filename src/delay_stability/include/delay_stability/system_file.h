// A delay system written in a YAML file (issue 27): the linear form
//
//   states: [x1, x2]
//   M: [[1, 0], [0, "m"]]                 # optional mass matrix, M x' = ...
//   parameters: {kappa: 0.5, beta: -1.0}
//   delays: {tau1: 0.2, taus: "2*tau1"}   # values or expressions of parameters (and earlier
//                                          # delays)
//   A0: [["-kappa", 0], [0, "-kappa"]]
//   A: {taus: [["beta", 0], [0, "beta"]], tau1: [[0, 0], [1, 0]]}   # one n x n matrix per delay
//   # or, per delay, its factors A = B C:  A: {tau1: {B: [[..]], C: [[..]]}}
//
// or the nonlinear form, with rhs: one expression per state, a delayed state written
// NAME(t-DELAY), and equilibrium: [..] (checked: |f| must vanish) or equilibrium_guess: [..]
// (Newton with the exact Jacobian). Entries are numbers or arithmetic expressions of the
// parameters and delays (GiNaC syntax: + - * / ^, sin cos tan exp log sqrt tanh sinh cosh atan
// ...).
//
// Design: GiNaC parses every expression once and differentiates symbolically (the exact
// Jacobians of rhs with respect to x(t) and to each x(t - tau_k)); the resulting expressions are
// compiled to muparser bytecode, so that at() evaluates numbers only, with no computer algebra per
// point (a chart over 10^5 points does not call GiNaC per point). GiNaC stays in the .cpp file
// (pimpl); this header needs neither library.
//
// Kept for the Hopf normal forms of a later issue: the symbolic rhs lives in the implementation
// with its variables (x(t) and every x(t - tau_k)); directionalDerivative() gives the exact
// derivatives of any order along directions, so the second and third derivatives come without
// reparsing the file.
//
// Contract (implemented in src/system_file.cpp, tested in test/test_system_file.cpp; format in
// the package README).
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/multi_delay_dde.h"

namespace delay_stability {

using ValueMap = std::map<std::string, double>;

// Bad file or bad values: the message names the key and the YAML line (and the known names when
// a name is unknown).
struct SystemFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The linear (or linearised) system at one set of values.
struct SystemPoint {
  MultiDelayDde dde;                    // M^{-1} applied when a mass matrix is given
  std::vector<std::string> term_delay;  // name of the delay of each dde.terms[i]
  Eigen::VectorXd equilibrium;          // nonlinear systems: the equilibrium used; empty if linear
  double equilibrium_residual = 0.0;    // nonlinear: max |f(x*)| at the equilibrium used
  ValueMap values;                      // every parameter and delay value used
};

class SystemFile {
 public:
  static SystemFile load(const std::string& path);
  static SystemFile parse(const std::string& yaml_text, const std::string& source = "<string>");

  SystemFile(SystemFile&&) noexcept;
  SystemFile& operator=(SystemFile&&) noexcept;
  ~SystemFile();

  const std::string& source() const;
  const std::vector<std::string>& states() const;
  const std::vector<std::string>& parameters() const;  // file order
  const std::vector<std::string>& delays() const;      // file order
  bool nonlinear() const;
  ValueMap defaults() const;  // parameters and (evaluated) delays

  // overrides: parameter or delay names (a delay given directly replaces its expression);
  // unknown names -> SystemFileError listing the known ones. Non-finite values, delays <= 0 and
  // (nonlinear) equilibria that do not solve f = 0 also throw SystemFileError.
  SystemPoint at(const ValueMap& overrides = {}) const;

  // Nonlinear systems (throws SystemFileError for a linear file): f(x(t), x(t - tau_k)) at the
  // given values, with history constant (x(t - tau_k) = x). values: as at()'s overrides.
  Eigen::VectorXd rhs(const Eigen::VectorXd& x, const ValueMap& overrides = {}) const;

  // Nonlinear systems: the order-m derivative of rhs at the constant history x, along the
  // directions v_1..v_m, each a vector of length n (1 + K) stacking the perturbation of x(t) and
  // of x(t - tau_k) for the delays in file order:
  //   d^m/ds_1..ds_m f(z + s_1 v_1 + ... + s_m v_m) at s = 0,  z = (x, x, ..., x).
  // Exact (symbolic by GiNaC); meant for the Hopf normal forms (m = 2, 3), not for charts.
  Eigen::VectorXd directionalDerivative(const Eigen::VectorXd& x,
                                        const std::vector<Eigen::VectorXd>& directions,
                                        const ValueMap& overrides = {}) const;

  // The same linearisation as at() but evaluated by GiNaC itself (the reference for the muparser
  // bytecode of at(); slow).
  SystemPoint atSymbolic(const ValueMap& overrides = {}) const;

  struct Impl;

 private:
  explicit SystemFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace delay_stability
