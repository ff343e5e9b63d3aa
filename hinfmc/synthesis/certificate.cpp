#include "hinfmc/synthesis/certificate.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <sstream>

namespace hinfmc::synthesis {

Certificate certify(const LmiProblem& lmi, const Eigen::VectorXd& x, double required_margin) {
  Certificate certificate;
  certificate.required_margin = required_margin;
  certificate.min_eigenvalue_P = std::numeric_limits<double>::quiet_NaN();
  if (x.size() != lmi.num_variables() || !x.allFinite()) {
    certificate.failures = "no point (x has " + std::to_string(x.size()) + " entries, expected " +
                           std::to_string(lmi.num_variables()) + " finite ones)";
    return certificate;
  }
  std::ostringstream failures;
  bool feasible = true;
  bool meets_margin = true;
  for (const LmiBlock& block : lmi.blocks()) {
    const Eigen::MatrixXd F = block.Evaluate(x);
    BlockCertificate b;
    b.name = block.name;
    b.strict = block.strict;
    b.eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(F, Eigen::EigenvaluesOnly).eigenvalues();
    b.max_eigenvalue = b.eigenvalues.maxCoeff();
    b.margin = -b.max_eigenvalue;
    b.holds = block.strict ? b.max_eigenvalue < 0.0 : b.max_eigenvalue <= 0.0;
    if (!b.holds) {
      feasible = false;
      failures << block.name << ": max eigenvalue " << b.max_eigenvalue << "; ";
    }
    const double rounding = 1e-9 * std::max(1.0, F.cwiseAbs().maxCoeff());
    if (block.strict && b.max_eigenvalue > -required_margin + rounding) meets_margin = false;
    certificate.blocks.push_back(std::move(b));
  }
  if (lmi.HasVariable("P") && lmi.variable("P").shape == VariableShape::Symmetric) {
    const Eigen::MatrixXd P = lmi.Value("P", x);
    certificate.min_eigenvalue_P =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .minCoeff();
    if (!(certificate.min_eigenvalue_P > 0.0)) {
      feasible = false;
      failures << "P: min eigenvalue " << certificate.min_eigenvalue_P << "; ";
    }
  }
  certificate.feasible = feasible;
  certificate.meets_required_margin = feasible && meets_margin;
  certificate.failures = failures.str();
  return certificate;
}

}  // namespace hinfmc::synthesis
