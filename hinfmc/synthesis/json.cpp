#include "hinfmc/synthesis/json.hpp"

#include <cmath>

namespace hinfmc::synthesis {
namespace {

nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json matrix_to_json(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(number(M(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json to_json(const Certificate& certificate) {
  nlohmann::json max_eigenvalues = nlohmann::json::array();
  nlohmann::json margins = nlohmann::json::array();
  nlohmann::json blocks = nlohmann::json::array();
  for (const BlockCertificate& b : certificate.blocks) {
    max_eigenvalues.push_back(number(b.max_eigenvalue));
    margins.push_back(number(b.margin));
    blocks.push_back({{"name", b.name},
                      {"strict", b.strict},
                      {"size", b.eigenvalues.size()},
                      {"max_eigenvalue", number(b.max_eigenvalue)},
                      {"holds", b.holds}});
  }
  return {{"feasible", certificate.feasible},
          {"max_eigenvalues", max_eigenvalues},
          {"margins", margins},
          {"blocks", blocks},
          {"min_eigenvalue_P", number(certificate.min_eigenvalue_P)},
          {"required_margin", number(certificate.required_margin)},
          {"meets_required_margin", certificate.meets_required_margin},
          {"failures", certificate.failures}};
}

nlohmann::json to_json(const SolverSummary& summary) {
  return {{"status", to_string(summary.status)},
          {"reason", summary.reason},
          {"iterations", summary.iterations},
          {"phase1_iterations", summary.phase1_iterations},
          {"centerings", summary.centerings},
          {"seconds", summary.seconds},
          {"objective", number(summary.objective)},
          {"gap_bound", number(summary.gap_bound)},
          {"dual_residual", number(summary.dual_residual)}};
}

nlohmann::json to_json(const SynthesisResult& result) {
  const SynthesisProblem& problem = result.problem;
  nlohmann::json vertices = nlohmann::json::array();
  for (size_t i = 0; i < problem.A.size(); ++i) {
    Eigen::MatrixXd rho = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(problem.A.size()));
    rho(0, static_cast<Eigen::Index>(i)) = 1.0;
    vertices.push_back({{"A", matrix_to_json(problem.A[i])}, {"rho", matrix_to_json(rho)[0]}});
  }
  nlohmann::json Y = nlohmann::json::array();
  for (const Eigen::MatrixXd& Yi : result.Y) Y.push_back(matrix_to_json(Yi));
  nlohmann::json L = nlohmann::json::array();
  if (result.certified()) {
    for (const Eigen::MatrixXd& Li : result.gains()) L.push_back(matrix_to_json(Li));
  }
  nlohmann::json disk = nullptr;
  nlohmann::json dt = nullptr;
  if (problem.disk) {
    disk = {{"q", problem.disk->center()}, {"r", problem.disk->radius()}};
    dt = problem.disk->dt;
  }
  nlohmann::json unboundedness = nullptr;
  if (result.unboundedness) {
    unboundedness = {{"gamma", result.unboundedness->gamma},
                     {"max_gain_norm", result.unboundedness->max_gain_norm},
                     {"max_eigenvalue", result.unboundedness->max_eigenvalue}};
  }
  return {
      {"formulation", to_string(problem.formulation)},
      {"objective", to_string(result.objective)},
      {"objective_value", number(result.objective_value)},
      {"gamma", number(result.gamma)},
      {"C", matrix_to_json(problem.C)},
      {"Q", matrix_to_json(problem.Q_or_identity())},
      {"G", problem.G ? matrix_to_json(*problem.G) : nlohmann::json(nullptr)},
      {"L_f", problem.L_f},
      {"L_phi", problem.L_phi},
      {"dt", dt},
      {"disk", disk},
      {"alpha", problem.alpha},
      {"normalization",
       {{"P_at_least_identity", problem.P_at_least_identity},
        {"kappa", problem.kappa ? nlohmann::json(*problem.kappa) : nlohmann::json(nullptr)}}},
      {"vertices", vertices},
      {"P", matrix_to_json(result.P)},
      {"Y", Y},
      {"L", L},
      {"epsilon", number(result.epsilon)},
      {"R", matrix_to_json(result.R)},
      {"certified", result.certified()},
      {"certificate", to_json(result.certificate)},
      {"solver", to_json(result.solver)},
      {"unboundedness", unboundedness},
      {"notes", result.notes},
  };
}

}  // namespace hinfmc::synthesis
