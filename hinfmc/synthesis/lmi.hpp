// The LMI layer: one description of a semidefinite program in "LMI form",
//
//   minimize  cᵀx   subject to   F_k(x) = F_k0 + Σ_j x_j F_kj ≺ 0   (or ⪯ 0),   k = 1..K,
//
// used unchanged by the Ipopt solver, by the certificate and by the SDPA export.
//
// The decision vector x is partitioned into named variable groups (a symmetric P, full Y_i,
// scalars such as mu = gamma² or epsilon). Blocks are assembled from AffineMatrix expressions
// (PA + AᵀP, Y_i C, ...) whose coefficients are then stored sparsely per variable.
//
// Strictness: a strict block F_k(x) ≺ 0 is solved and exported as F_k(x) ⪯ −margin·I, where
// the margin belongs to the solver options (SolverOptions::margin); a non-strict block
// (normalizations such as P ⪰ I or the gain bound ‖Y_i‖₂ ≤ κ) is used as F_k(x) ⪯ 0.
//
// Thread safety: LmiProblem and AffineMatrix are plain values; const member functions may be
// called concurrently.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace hinfmc::synthesis {

/// How a named group of decision variables maps to a matrix.
enum class VariableShape {
  Scalar,     ///< 1×1.
  Symmetric,  ///< n×n symmetric, stored as the upper triangle row by row (n(n+1)/2 entries).
  Full,       ///< rows×cols, stored row-major.
};

/// A named group of decision variables stored contiguously in x, starting at `offset`.
struct VariableBlock {
  std::string name;
  VariableShape shape = VariableShape::Scalar;
  int rows = 1;
  int cols = 1;
  int offset = 0;

  /// Number of entries of x this group occupies.
  int size() const;
};

/// One entry of a sparse symmetric matrix; only the upper triangle is stored (row <= col).
struct SymmetricEntry {
  int row = 0;
  int col = 0;
  double value = 0.0;
};

/// The coefficient matrix F_kj of decision variable j in one block.
struct LmiTerm {
  int variable = 0;
  std::vector<SymmetricEntry> entries;
};

/// One constraint block F(x) = F0 + Σ_j x_j F_j, meaning F(x) ≺ 0 (strict) or F(x) ⪯ 0.
struct LmiBlock {
  std::string name;
  int size = 0;
  bool strict = true;
  std::vector<SymmetricEntry> constant;  ///< F0, upper triangle.
  std::vector<LmiTerm> terms;            ///< Sorted by variable; every term is nonzero.

  /// The dense symmetric matrix F(x).
  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& x) const;
  /// The dense symmetric matrix of the linear part, F(u) − F0 = Σ_j u_j F_j (a direction).
  Eigen::MatrixXd EvaluateLinear(const Eigen::VectorXd& u) const;
};

/// An affine matrix expression M(x) = M0 + Σ_j x_j M_j (dense coefficients), used to assemble
/// LMI blocks from the math: `P * A + A.transpose() * P`, `Y * C`, `mu * I`, ...
class AffineMatrix {
 public:
  /// The rows×cols zero expression.
  AffineMatrix(int rows, int cols);
  /// A constant expression.
  static AffineMatrix Constant(const Eigen::MatrixXd& M);
  /// The n×n identity as a constant expression.
  static AffineMatrix Identity(int n);
  /// The rows×cols zero expression.
  static AffineMatrix Zero(int rows, int cols) { return AffineMatrix(rows, cols); }

  int rows() const { return rows_; }
  int cols() const { return cols_; }

  AffineMatrix transpose() const;
  /// s·I_n for a 1×1 expression s (a scalar variable times the identity).
  AffineMatrix TimesIdentity(int n) const;

  AffineMatrix& operator+=(const AffineMatrix& other);
  AffineMatrix& operator-=(const AffineMatrix& other);
  friend AffineMatrix operator+(AffineMatrix a, const AffineMatrix& b) { return a += b; }
  friend AffineMatrix operator-(AffineMatrix a, const AffineMatrix& b) { return a -= b; }
  friend AffineMatrix operator-(const AffineMatrix& a) { return -1.0 * a; }
  friend AffineMatrix operator*(double s, const AffineMatrix& a);
  friend AffineMatrix operator*(const Eigen::MatrixXd& M, const AffineMatrix& a);
  friend AffineMatrix operator*(const AffineMatrix& a, const Eigen::MatrixXd& M);

  /// M(x) as a dense matrix.
  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& x) const;

  const Eigen::MatrixXd& constant() const { return constant_; }
  /// Coefficient matrix of every decision variable that appears, keyed by its index in x.
  const std::map<int, Eigen::MatrixXd>& coefficients() const { return coefficients_; }

 private:
  friend class LmiProblem;
  friend AffineMatrix block_matrix(const std::vector<std::vector<AffineMatrix>>& grid);
  int rows_;
  int cols_;
  Eigen::MatrixXd constant_;
  std::map<int, Eigen::MatrixXd> coefficients_;
};

/// Assembles a block matrix expression from a grid of expressions given row by row.
/// Throws std::invalid_argument when the sizes in a block row or block column disagree.
AffineMatrix block_matrix(const std::vector<std::vector<AffineMatrix>>& grid);

/// A linear-objective LMI problem: variables, blocks, objective and an initial point hint.
class LmiProblem {
 public:
  /// Adds a scalar variable group and returns it as a 1×1 expression.
  AffineMatrix AddScalar(const std::string& name);
  /// Adds a symmetric n×n variable group and returns it as an n×n expression.
  AffineMatrix AddSymmetric(const std::string& name, int n);
  /// Adds a full rows×cols variable group and returns it as an expression.
  AffineMatrix AddFull(const std::string& name, int rows, int cols);

  /// Adds the block M(x) ≺ 0 (strict) or M(x) ⪯ 0. M must be square and symmetric in every
  /// coefficient (relative asymmetry > 1e-12 throws std::invalid_argument naming the block).
  void AddBlock(const std::string& name, const AffineMatrix& M, bool strict);
  /// Adds a block given directly in sparse form (upper-triangle entries, terms sorted by
  /// variable). Throws std::invalid_argument naming the block when an index is out of range.
  void AddBlock(LmiBlock block);

  /// Minimize the named scalar variable times `weight` (the objective cᵀx).
  void SetObjective(const std::string& scalar_variable, double weight = 1.0);
  /// Minimize cᵀx for an explicit c (size num_variables()).
  void SetObjective(const Eigen::VectorXd& c);

  /// Sets entries of the initial point hint for one variable group (a matrix of its shape;
  /// for symmetric groups the upper triangle is read).
  void SetInitialValue(const std::string& name, const Eigen::MatrixXd& value);

  int num_variables() const { return num_variables_; }
  const std::vector<VariableBlock>& variables() const { return variables_; }
  const std::vector<LmiBlock>& blocks() const { return blocks_; }
  /// The objective vector c (zero-padded to num_variables()).
  Eigen::VectorXd objective() const;
  /// The initial point hint (zero where not set). Not required to be feasible.
  Eigen::VectorXd initial_point() const;

  /// True when a variable group of this name exists.
  bool HasVariable(const std::string& name) const;
  /// The variable group of this name; throws std::out_of_range naming it when absent.
  const VariableBlock& variable(const std::string& name) const;
  /// The value of a variable group at x as a matrix of its shape.
  Eigen::MatrixXd Value(const std::string& name, const Eigen::VectorXd& x) const;
  /// Writes a matrix of the group's shape into its entries of x (the inverse of Value; for
  /// symmetric groups the upper triangle is read).
  void Assign(const std::string& name, const Eigen::MatrixXd& value, Eigen::VectorXd& x) const;

 private:
  AffineMatrix AddGroup(const std::string& name, VariableShape shape, int rows, int cols);

  int num_variables_ = 0;
  std::vector<VariableBlock> variables_;
  std::vector<LmiBlock> blocks_;
  std::map<int, double> objective_;
  std::map<int, double> initial_point_;
};

}  // namespace hinfmc::synthesis
