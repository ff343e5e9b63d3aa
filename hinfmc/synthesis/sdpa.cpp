#include "hinfmc/synthesis/sdpa.hpp"

#include <cstdio>
#include <map>
#include <utility>

namespace hinfmc::synthesis {
namespace {

std::string format(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

void write_sdpa(const LmiProblem& lmi, double margin, std::ostream& out) {
  out << "* hinfmc LMI problem: minimize c^T y s.t. sum_j y_j F_j - F_0 >= 0\n";
  out << "* strict blocks shifted by margin " << format(margin) << "\n";
  out << lmi.num_variables() << "\n" << lmi.blocks().size() << "\n";
  for (size_t k = 0; k < lmi.blocks().size(); ++k) {
    out << (k == 0 ? "" : " ") << lmi.blocks()[k].size;
  }
  out << "\n";
  const Eigen::VectorXd c = lmi.objective();
  for (int j = 0; j < c.size(); ++j) out << (j == 0 ? "" : " ") << format(c(j));
  out << "\n";

  // Entries ordered by matrix number, then block: F_0 first.
  std::map<std::pair<int, int>, std::map<std::pair<int, int>, double>> entries;
  for (size_t k = 0; k < lmi.blocks().size(); ++k) {
    const LmiBlock& block = lmi.blocks()[k];
    const int b = static_cast<int>(k) + 1;
    auto& F0 = entries[{0, b}];
    for (const SymmetricEntry& e : block.constant) F0[{e.row, e.col}] += e.value;
    if (block.strict && margin != 0.0) {
      for (int i = 0; i < block.size; ++i) F0[{i, i}] += margin;
    }
    for (const LmiTerm& term : block.terms) {
      auto& Fj = entries[{term.variable + 1, b}];
      for (const SymmetricEntry& e : term.entries) Fj[{e.row, e.col}] -= e.value;
    }
  }
  for (const auto& [key, matrix] : entries) {
    for (const auto& [index, value] : matrix) {
      if (value == 0.0) continue;
      out << key.first << " " << key.second << " " << index.first + 1 << " " << index.second + 1
          << " " << format(value) << "\n";
    }
  }
}

}  // namespace hinfmc::synthesis
