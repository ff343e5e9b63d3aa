// CSDP (Debian libsdp-dev) as the independent reference solver for the synthesis tests and
// benchmarks. The LmiProblem goes through write_sdpa() to a .dat-s file that CSDP's own reader
// loads, so every comparison also exercises the export.
//
// CSDP reads its parameters from ./param.csdp; solve_with_csdp() runs it in a private
// temporary directory holding either no parameter file (CSDP defaults: relative gap 1e-8) or,
// with tight = true, tolerances of 1e-10 and no objective perturbation (the reference for the
// 1e-6 agreement tests: with its defaults CSDP's dual objective is off by ~3e-5 relative on
// problems whose optimum is far below 1, because its gap test is relative to 1 + |objective|).
// Not thread-safe (changes the working directory while solving).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/synthesis/lmi.hpp"
#include "hinfmc/synthesis/sdpa.hpp"

extern "C" {
#include <declarations.h>
}

namespace hinfmc::synthesis::testing {

struct CsdpResult {
  int code = -1;           ///< easy_sdp's return code (0 success, 1 primal infeasible, ...).
  double objective = 0.0;  ///< cᵀy, CSDP's "dual objective" = the LMI objective.
  double primal_objective = 0.0;
  Eigen::VectorXd y;     ///< The LMI decision vector x.
  double seconds = 0.0;  ///< initsoln + easy_sdp (reading the file excluded).
};

/// A private temporary directory, removed on destruction.
class ScratchDirectory {
 public:
  ScratchDirectory() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "hinfmc_synthesis_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~ScratchDirectory() { std::filesystem::remove_all(path_); }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Runs the scope with `directory` as the working directory.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const std::filesystem::path& directory)
      : saved_(std::filesystem::current_path()) {
    std::filesystem::current_path(directory);
  }
  ~WorkingDirectory() { std::filesystem::current_path(saved_); }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  std::filesystem::path saved_;
};

/// CSDP prints its iteration log to stdout; keep test and benchmark output clean.
class SilenceStdout {
 public:
  SilenceStdout() {
    std::fflush(stdout);
    saved_ = dup(1);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    close(null);
  }
  ~SilenceStdout() {
    std::fflush(stdout);
    dup2(saved_, 1);
    close(saved_);
  }
  SilenceStdout(const SilenceStdout&) = delete;
  SilenceStdout& operator=(const SilenceStdout&) = delete;

 private:
  int saved_;
};

inline void write_tight_csdp_parameters(const std::filesystem::path& directory,
                                        int printlevel = 0) {
  std::ofstream out(directory / "param.csdp");
  out << "axtol=1.0e-10\natytol=1.0e-10\nobjtol=1.0e-10\npinftol=1.0e8\ndinftol=1.0e8\n"
         "maxiter=200\nminstepfrac=0.90\nmaxstepfrac=0.97\nminstepp=1.0e-8\nminstepd=1.0e-8\n"
         "usexzgap=1\ntweakgap=0\naffine=0\nprintlevel="
      << printlevel << "\nperturbobj=0\nfastmode=0\n";
}

inline void write_sdpa_file(const LmiProblem& lmi, double margin,
                            const std::filesystem::path& path) {
  std::ofstream out(path);
  write_sdpa(lmi, margin, out);
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

/// Reads and solves an SDPA file with the CSDP library in the current working directory.
inline CsdpResult solve_sdpa_file_with_csdp(const std::filesystem::path& path) {
  int n = 0;
  int k = 0;
  struct blockmatrix C;
  double* a = nullptr;
  struct constraintmatrix* constraints = nullptr;
  struct blockmatrix X;
  struct blockmatrix Z;
  double* y = nullptr;
  double pobj = 0.0;
  double dobj = 0.0;
  std::string name = path.string();
  CsdpResult result;
  {
    SilenceStdout silence;
    if (read_prob(name.data(), &n, &k, &C, &a, &constraints, 0) != 0) {
      throw std::runtime_error("CSDP cannot read " + name);
    }
    // Timed from its starting point on, as solve_lmi is timed from its phase 1 on.
    const auto start = std::chrono::steady_clock::now();
    initsoln(n, k, C, a, constraints, &X, &y, &Z);
    result.code = easy_sdp(n, k, C, a, constraints, 0.0, &X, &y, &Z, &pobj, &dobj);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  result.objective = dobj;
  result.primal_objective = pobj;
  result.y.resize(k);
  for (int i = 0; i < k; ++i) result.y(i) = y[i + 1];
  free_prob(n, k, C, a, constraints, X, y, Z);
  return result;
}

/// Solves `lmi` (strict blocks shifted by margin) with the CSDP library.
inline CsdpResult solve_with_csdp(const LmiProblem& lmi, double margin, bool tight = true) {
  ScratchDirectory scratch;
  if (tight) write_tight_csdp_parameters(scratch.path());
  write_sdpa_file(lmi, margin, scratch.path() / "problem.dat-s");
  WorkingDirectory cd(scratch.path());
  return solve_sdpa_file_with_csdp(scratch.path() / "problem.dat-s");
}

}  // namespace hinfmc::synthesis::testing
