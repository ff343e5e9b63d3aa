#include "hinfmc/synthesis/lmi.hpp"

#include <cmath>
#include <stdexcept>

namespace hinfmc::synthesis {
namespace {

void require_same_shape(const AffineMatrix& a, const AffineMatrix& b, const char* operation) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw std::invalid_argument(std::string("AffineMatrix ") + operation + ": shapes " +
                                std::to_string(a.rows()) + "x" + std::to_string(a.cols()) +
                                " and " + std::to_string(b.rows()) + "x" +
                                std::to_string(b.cols()) + " differ");
  }
}

// Upper-triangle entries of a symmetric matrix, exact zeros dropped.
std::vector<SymmetricEntry> upper_entries(const Eigen::MatrixXd& M) {
  std::vector<SymmetricEntry> entries;
  for (int col = 0; col < M.cols(); ++col) {
    for (int row = 0; row <= col; ++row) {
      if (M(row, col) != 0.0) entries.push_back({row, col, M(row, col)});
    }
  }
  return entries;
}

void add_entries(const std::vector<SymmetricEntry>& entries, double scale, Eigen::MatrixXd& M) {
  for (const SymmetricEntry& e : entries) {
    M(e.row, e.col) += scale * e.value;
    if (e.row != e.col) M(e.col, e.row) += scale * e.value;
  }
}

double relative_asymmetry(const Eigen::MatrixXd& M) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  return (M - M.transpose()).cwiseAbs().maxCoeff() / scale;
}

}  // namespace

int VariableBlock::size() const {
  return shape == VariableShape::Symmetric ? rows * (rows + 1) / 2 : rows * cols;
}

Eigen::MatrixXd LmiBlock::Evaluate(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(size, size);
  add_entries(constant, 1.0, F);
  for (const LmiTerm& term : terms) add_entries(term.entries, x(term.variable), F);
  return F;
}

Eigen::MatrixXd LmiBlock::EvaluateLinear(const Eigen::VectorXd& u) const {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(size, size);
  for (const LmiTerm& term : terms) add_entries(term.entries, u(term.variable), F);
  return F;
}

AffineMatrix::AffineMatrix(int rows, int cols)
    : rows_(rows), cols_(cols), constant_(Eigen::MatrixXd::Zero(rows, cols)) {}

AffineMatrix AffineMatrix::Constant(const Eigen::MatrixXd& M) {
  AffineMatrix a(static_cast<int>(M.rows()), static_cast<int>(M.cols()));
  a.constant_ = M;
  return a;
}

AffineMatrix AffineMatrix::Identity(int n) {
  return Constant(Eigen::MatrixXd::Identity(n, n));
}

AffineMatrix AffineMatrix::transpose() const {
  AffineMatrix t(cols_, rows_);
  t.constant_ = constant_.transpose();
  for (const auto& [j, M] : coefficients_) t.coefficients_.emplace(j, M.transpose());
  return t;
}

AffineMatrix AffineMatrix::TimesIdentity(int n) const {
  if (rows_ != 1 || cols_ != 1) {
    throw std::invalid_argument("AffineMatrix::TimesIdentity: expression is " +
                                std::to_string(rows_) + "x" + std::to_string(cols_) +
                                ", expected a 1x1 scalar");
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  AffineMatrix s(n, n);
  s.constant_ = constant_(0, 0) * I;
  for (const auto& [j, M] : coefficients_) s.coefficients_.emplace(j, M(0, 0) * I);
  return s;
}

AffineMatrix& AffineMatrix::operator+=(const AffineMatrix& other) {
  require_same_shape(*this, other, "+");
  constant_ += other.constant_;
  for (const auto& [j, M] : other.coefficients_) {
    auto [it, inserted] = coefficients_.emplace(j, M);
    if (!inserted) it->second += M;
  }
  return *this;
}

AffineMatrix& AffineMatrix::operator-=(const AffineMatrix& other) {
  return *this += -other;
}

AffineMatrix operator*(double s, const AffineMatrix& a) {
  AffineMatrix r = a;
  r.constant_ *= s;
  for (auto& [j, M] : r.coefficients_) M *= s;
  return r;
}

AffineMatrix operator*(const Eigen::MatrixXd& M, const AffineMatrix& a) {
  if (M.cols() != a.rows()) {
    throw std::invalid_argument("matrix * AffineMatrix: " + std::to_string(M.cols()) +
                                " columns against " + std::to_string(a.rows()) + " rows");
  }
  AffineMatrix r(static_cast<int>(M.rows()), a.cols());
  r.constant_ = M * a.constant_;
  for (const auto& [j, coefficient] : a.coefficients_) r.coefficients_.emplace(j, M * coefficient);
  return r;
}

AffineMatrix operator*(const AffineMatrix& a, const Eigen::MatrixXd& M) {
  if (a.cols() != M.rows()) {
    throw std::invalid_argument("AffineMatrix * matrix: " + std::to_string(a.cols()) +
                                " columns against " + std::to_string(M.rows()) + " rows");
  }
  AffineMatrix r(a.rows(), static_cast<int>(M.cols()));
  r.constant_ = a.constant_ * M;
  for (const auto& [j, coefficient] : a.coefficients_) r.coefficients_.emplace(j, coefficient * M);
  return r;
}

Eigen::MatrixXd AffineMatrix::Evaluate(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd value = constant_;
  for (const auto& [j, M] : coefficients_) value += x(j) * M;
  return value;
}

AffineMatrix block_matrix(const std::vector<std::vector<AffineMatrix>>& grid) {
  if (grid.empty() || grid.front().empty()) {
    throw std::invalid_argument("block_matrix: empty grid");
  }
  const size_t block_cols = grid.front().size();
  std::vector<int> row_offsets{0};
  std::vector<int> col_offsets{0};
  for (const auto& block_row : grid) {
    if (block_row.size() != block_cols) {
      throw std::invalid_argument("block_matrix: block rows have different lengths");
    }
    row_offsets.push_back(row_offsets.back() + block_row.front().rows());
  }
  for (const AffineMatrix& a : grid.front()) col_offsets.push_back(col_offsets.back() + a.cols());

  AffineMatrix result(row_offsets.back(), col_offsets.back());
  for (size_t bi = 0; bi < grid.size(); ++bi) {
    for (size_t bj = 0; bj < block_cols; ++bj) {
      const AffineMatrix& a = grid[bi][bj];
      const int rows = row_offsets[bi + 1] - row_offsets[bi];
      const int cols = col_offsets[bj + 1] - col_offsets[bj];
      if (a.rows() != rows || a.cols() != cols) {
        throw std::invalid_argument("block_matrix: block (" + std::to_string(bi) + ", " +
                                    std::to_string(bj) + ") is " + std::to_string(a.rows()) + "x" +
                                    std::to_string(a.cols()) + ", expected " +
                                    std::to_string(rows) + "x" + std::to_string(cols));
      }
      AffineMatrix placed(result.rows(), result.cols());
      placed.constant_.block(row_offsets[bi], col_offsets[bj], rows, cols) = a.constant();
      for (const auto& [j, M] : a.coefficients()) {
        Eigen::MatrixXd C = Eigen::MatrixXd::Zero(result.rows(), result.cols());
        C.block(row_offsets[bi], col_offsets[bj], rows, cols) = M;
        placed.coefficients_.emplace(j, std::move(C));
      }
      result += placed;
    }
  }
  return result;
}

AffineMatrix LmiProblem::AddGroup(const std::string& name, VariableShape shape, int rows,
                                  int cols) {
  if (HasVariable(name)) {
    throw std::invalid_argument("LmiProblem: variable '" + name + "' added twice");
  }
  if (rows < 1 || cols < 1) {
    throw std::invalid_argument("LmiProblem: variable '" + name + "' has an empty shape");
  }
  VariableBlock block{name, shape, rows, cols, num_variables_};
  num_variables_ += block.size();
  variables_.push_back(block);

  AffineMatrix expression(rows, cols);
  int j = block.offset;
  if (shape == VariableShape::Symmetric) {
    for (int r = 0; r < rows; ++r) {
      for (int c = r; c < cols; ++c, ++j) {
        Eigen::MatrixXd E = Eigen::MatrixXd::Zero(rows, cols);
        E(r, c) = 1.0;
        E(c, r) = 1.0;
        expression.coefficients_.emplace(j, std::move(E));
      }
    }
  } else {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c, ++j) {
        Eigen::MatrixXd E = Eigen::MatrixXd::Zero(rows, cols);
        E(r, c) = 1.0;
        expression.coefficients_.emplace(j, std::move(E));
      }
    }
  }
  return expression;
}

AffineMatrix LmiProblem::AddScalar(const std::string& name) {
  return AddGroup(name, VariableShape::Scalar, 1, 1);
}

AffineMatrix LmiProblem::AddSymmetric(const std::string& name, int n) {
  return AddGroup(name, VariableShape::Symmetric, n, n);
}

AffineMatrix LmiProblem::AddFull(const std::string& name, int rows, int cols) {
  return AddGroup(name, VariableShape::Full, rows, cols);
}

void LmiProblem::AddBlock(const std::string& name, const AffineMatrix& M, bool strict) {
  if (M.rows() != M.cols() || M.rows() == 0) {
    throw std::invalid_argument("LMI block '" + name + "' is " + std::to_string(M.rows()) + "x" +
                                std::to_string(M.cols()) + ", expected square and nonempty");
  }
  if (relative_asymmetry(M.constant()) > 1e-12) {
    throw std::invalid_argument("LMI block '" + name + "': constant part is not symmetric");
  }
  LmiBlock block{name, M.rows(), strict, upper_entries(M.constant()), {}};
  for (const auto& [j, coefficient] : M.coefficients()) {
    if (j >= num_variables_) {
      throw std::invalid_argument("LMI block '" + name + "' uses an unknown variable");
    }
    if (relative_asymmetry(coefficient) > 1e-12) {
      throw std::invalid_argument("LMI block '" + name + "': coefficient of x[" +
                                  std::to_string(j) + "] is not symmetric");
    }
    LmiTerm term{j, upper_entries(coefficient)};
    if (!term.entries.empty()) block.terms.push_back(std::move(term));
  }
  blocks_.push_back(std::move(block));
}

void LmiProblem::AddBlock(LmiBlock block) {
  auto check = [&](const SymmetricEntry& e) {
    if (e.row < 0 || e.row > e.col || e.col >= block.size) {
      throw std::invalid_argument(
          "LMI block '" + block.name + "': entry (" + std::to_string(e.row) + ", " +
          std::to_string(e.col) + ") is not in the upper triangle of a " +
          std::to_string(block.size) + "x" + std::to_string(block.size) + " block");
    }
  };
  for (const SymmetricEntry& e : block.constant) check(e);
  int previous = -1;
  for (const LmiTerm& term : block.terms) {
    if (term.variable <= previous || term.variable >= num_variables_) {
      throw std::invalid_argument("LMI block '" + block.name + "': term of x[" +
                                  std::to_string(term.variable) +
                                  "] is out of order or out of range");
    }
    previous = term.variable;
    for (const SymmetricEntry& e : term.entries) check(e);
  }
  blocks_.push_back(std::move(block));
}

void LmiProblem::SetObjective(const std::string& scalar_variable, double weight) {
  const VariableBlock& v = variable(scalar_variable);
  if (v.shape != VariableShape::Scalar) {
    throw std::invalid_argument("LmiProblem::SetObjective: '" + scalar_variable +
                                "' is not a scalar variable");
  }
  objective_.clear();
  objective_[v.offset] = weight;
}

void LmiProblem::SetObjective(const Eigen::VectorXd& c) {
  if (c.size() != num_variables_) {
    throw std::invalid_argument("LmiProblem::SetObjective: c has " + std::to_string(c.size()) +
                                " entries, expected " + std::to_string(num_variables_));
  }
  objective_.clear();
  for (int j = 0; j < c.size(); ++j) {
    if (c(j) != 0.0) objective_[j] = c(j);
  }
}

void LmiProblem::SetInitialValue(const std::string& name, const Eigen::MatrixXd& value) {
  Eigen::VectorXd x = initial_point();
  Assign(name, value, x);
  const VariableBlock& v = variable(name);
  for (int j = v.offset; j < v.offset + v.size(); ++j) initial_point_[j] = x(j);
}

void LmiProblem::Assign(const std::string& name, const Eigen::MatrixXd& value,
                        Eigen::VectorXd& x) const {
  const VariableBlock& v = variable(name);
  if (value.rows() != v.rows || value.cols() != v.cols || x.size() != num_variables_) {
    throw std::invalid_argument("LmiProblem::Assign: '" + name + "' expects a " +
                                std::to_string(v.rows) + "x" + std::to_string(v.cols) +
                                " value and x of size " + std::to_string(num_variables_));
  }
  int j = v.offset;
  for (int r = 0; r < v.rows; ++r) {
    for (int c = v.shape == VariableShape::Symmetric ? r : 0; c < v.cols; ++c, ++j) {
      x(j) = value(r, c);
    }
  }
}

Eigen::VectorXd LmiProblem::objective() const {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(num_variables_);
  for (const auto& [j, value] : objective_) c(j) = value;
  return c;
}

Eigen::VectorXd LmiProblem::initial_point() const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_variables_);
  for (const auto& [j, value] : initial_point_) x(j) = value;
  return x;
}

bool LmiProblem::HasVariable(const std::string& name) const {
  for (const VariableBlock& v : variables_) {
    if (v.name == name) return true;
  }
  return false;
}

const VariableBlock& LmiProblem::variable(const std::string& name) const {
  for (const VariableBlock& v : variables_) {
    if (v.name == name) return v;
  }
  throw std::out_of_range("LmiProblem: no variable named '" + name + "'");
}

Eigen::MatrixXd LmiProblem::Value(const std::string& name, const Eigen::VectorXd& x) const {
  const VariableBlock& v = variable(name);
  Eigen::MatrixXd value(v.rows, v.cols);
  int j = v.offset;
  for (int r = 0; r < v.rows; ++r) {
    for (int c = v.shape == VariableShape::Symmetric ? r : 0; c < v.cols; ++c, ++j) {
      value(r, c) = x(j);
      if (v.shape == VariableShape::Symmetric) value(c, r) = x(j);
    }
  }
  return value;
}

}  // namespace hinfmc::synthesis
