#pragma once
// From a configuration to certified observer gains: the nominal polytope from the Simbody
// arm, the LMI problem of the configured formulation, the solve, and the gains — only when
// the certificate holds. Also the Lipschitz and uncertainty estimates of DESIGN.md §3 for
// this arm, with Simbody plugged into the synthesis layer's estimators.
//
// Thread safety: design_observer() may be called from any thread (Ipopt is serialized
// inside the synthesis layer); it builds its own Arm.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/synthesis/synthesize.hpp"

namespace hinfmc::study {

/// The nominal vertex matrices Aᵢ: the arm linearized at rest at each operating point.
std::vector<sim::StateMatrix> nominal_vertices(const Config& config);

/// L_f of Φ(x) = a·sin(x) by eq. (26) and by the Jacobian norm, over the box
/// |θ| ≤ π, |θ̇| ≤ 10 rad/s (both come out at a; the Jacobian estimate is used).
struct LipschitzReport {
  double phi_pairwise = 0, phi_jacobian = 0;
  double arm_pairwise = 0, arm_jacobian = 0;  ///< remainder f(x, τ*) − A₁(x − x₁*) of the arm
  double L_phi_eq29 = 0, L_phi_spectral = 0;  ///< eq. (29) over configurations; payload samples
};
LipschitzReport estimate_lipschitz(const Config& config, double phi_gain);
nlohmann::json to_json(const LipschitzReport& report);

struct DesignedObserver {
  synthesis::SynthesisResult result;
  sim::GainMatrix L1, L2;  ///< certified vertex gains (first two vertices)
  double gamma = 0;
  double L_f = 0;  ///< the value the LMI used
  /// A contraction factor of the current-observer form's error (linear map and Lipschitz
  /// term) in one norm for every ρ in the simplex (see current_form_bound()); < 1 certifies
  /// the error dynamics contracting, for arbitrarily fast ρ(t). NaN without a disk region.
  double current_form_bound = 0;
  std::string current_form_norm;  ///< the norm the bound holds in
};

/// A contraction factor of the current-observer form's error, e⁺ = M(ρ)e + ΔtG(ρ)δ + noise with
/// M(ρ) = (I − ΔtL(ρ)C)(I + ΔtA(ρ)), G(ρ) = I − ΔtL(ρ)C and ‖δ‖₂ <= L_f‖e‖₂, valid in one norm
/// ‖X‖_N = ‖N^½ X N^−½‖₂ for every ρ in the simplex: max_ρ ‖M(ρ)‖_N + Δt L_f √cond(N)
/// max_ρ ‖G(ρ)‖_N. Any number of vertices: N = P and M bounded part by part at the vertices,
/// maxᵢ ‖I + Δt(Aᵢ − LᵢC)‖_P + Δt² maxᵢ ‖LᵢC‖_P maxⱼ ‖Aⱼ‖_P (the disk LMI alone guarantees the
/// first term <= disk_radius). Two vertices: also, in P and in the discrete Lyapunov functions
/// of M at ρ = 0, ½, 1 and their sum, the maximum of ‖M‖_N over a grid of 1001 values of ρ plus
/// the grid's Lipschitz remainder (M is quadratic in ρ); the smallest wins. Below 1, the
/// error contracts in one common norm for every ρ, hence for any sequence ρ_k.
struct CurrentFormBound {
  double value = 0;
  std::string norm;  ///< which norm gave it ("P", "Lyapunov of M(1/2)", ...)
};
CurrentFormBound current_form_bound(const std::vector<Eigen::MatrixXd>& A, const Eigen::MatrixXd& C,
                                    const std::vector<Eigen::MatrixXd>& L, const Eigen::MatrixXd& P,
                                    double dt, double L_f);

/// The LMI problem for `config.synthesis` with measurement `measurement` and Φ gain
/// `phi_gain` (used when L_f is to be estimated).
synthesis::SynthesisProblem make_problem(const Config& config, Measurement measurement,
                                         double phi_gain);

/// Solves and certifies; throws SynthesisFailure with the solver's reason when the result is
/// not certified (infeasible, unbounded, iteration limit, ...), InputError when malformed.
DesignedObserver design_observer(const Config& config, Measurement measurement, double phi_gain);

/// The configuration and the settings that define `problem`, for the message of a refused
/// synthesis: "campaign.toml: [synthesis] bounded-real, measure = full, L_f = 1e4, ...".
std::string synthesis_origin(const Config& config, const synthesis::SynthesisProblem& problem,
                             Measurement measurement);

/// For trials that do not run the H∞ observer: no LMI is solved; the result holds only the
/// nominal vertices (the matrices a design would certify), the gains stay empty.
DesignedObserver vertices_only(const Config& config);

/// Whether `config`'s campaign runs the H∞ observer (and so needs certified gains).
bool runs_hinf(const Config& config);

/// Everything a trial of `scenario` on `plant` needs from the configuration and the design,
/// measured by `measurement` (default: [synthesis] measure). The trial's coverage is judged
/// against the design's L_φ (config.synthesis.L_phi for a campaign without the H∞ observer).
TrialSetup make_trial_setup(const Config& config, const Scenario& scenario, PlantKind plant,
                            const DesignedObserver& observer,
                            std::optional<Measurement> measurement = std::nullopt);

/// The payload interval a campaign samples: [payload_min, payload_max] (uniform, truncated
/// normal) or the fixed payload_mean.
std::pair<double, double> payload_range(const UncertaintyModel& uncertainty);

/// The largest model error a payload in [lo, hi] causes at the vertices,
/// max_p max_i ‖A_i(p) − A_i(nominal)‖₂ (a grid of 65 payloads with both ends; A_i(p) the
/// closed-form linearization the nlpv trials use), plus [uncertainty] delta_a_bound: the L_φ
/// that `L_phi = "payload"` certifies. 0 payload error for user-given vertices.
double payload_L_phi(const Config& config, double lo, double hi);

/// The largest s in [0, 1] with feasible(s), to within `tolerance`, for a predicate that is
/// true at 0 and monotone (true up to some s*, false beyond): 1 when feasible(1), else
/// bisection.
double bisect_largest(const std::function<bool(double)>& feasible, double tolerance);

/// `L_phi = "payload"` resolved: the design at L_φ = payload_L_phi(range); when that design
/// is infeasible, the largest certifiable interval among those shrunk toward the nominal
/// payload, [c − s(c − lo), c + s(hi − c)] with c the nominal payload clamped to the range
/// (bisection on s to 1 %), and its design. Throws SynthesisFailure when not even the
/// nominal payload (s = 0, L_φ = the ΔA bound) can be certified.
struct PayloadCertificate {
  double payload_lo = 0, payload_hi = 0;      ///< the campaign's payload range
  double wanted_L_phi = 0;                    ///< L_φ covering the whole range
  bool feasible = true;                       ///< the whole range was certified
  double certified_lo = 0, certified_hi = 0;  ///< the interval certified
  double certified_L_phi = 0;                 ///< the L_φ of the design used
  std::string formulation_note;               ///< how L_φ enters the formulation
};
DesignedObserver design_for_payload(const Config& config, Measurement measurement, double phi_gain,
                                    PayloadCertificate& certificate);

/// The certified region (`hinfmc synth --max-lphi`): the largest L_φ with a certified design
/// and the largest payload interval that L_φ covers.
///
/// Algorithm: only the paper formulation's LMI depends on L_φ (its L_φ²R term; the
/// bounded-real LMI takes ΔA·x as a disturbance, so every L_φ is "certified" and the search
/// says so instead). From the configured L_φ (at least 10⁻³), double while certified (up to
/// 10⁴) or halve until certified (down to 10⁻⁶); then bisect between the last certified and
/// the first refused value to `relative_tolerance`. The payload interval: the largest s in
/// [0, 1] with payload_L_phi([c − s(c − lo), c + s(hi − c)]) <= the largest L_φ (c the nominal
/// payload in the campaign's range), to 10⁻³.
struct CertifiedRegionStep {
  double L_phi = 0;
  bool certified = false;
  double gamma = 0;    ///< NaN when not certified
  std::string status;  ///< the solver's status
};
struct CertifiedRegion {
  bool depends_on_L_phi = true;  ///< false for the bounded-real formulation
  bool found = false;            ///< some L_φ >= 10⁻⁶ is certified
  bool at_search_limit = false;  ///< still certified at 10⁴
  double max_L_phi = 0, gamma = 0;
  std::vector<CertifiedRegionStep> steps;  ///< every L_φ tried, in order
  double payload_lo = 0, payload_hi = 0;   ///< the campaign's payload range
  double covered_lo = 0, covered_hi = 0;   ///< the payload interval max_L_phi covers
  bool covers_range = false;
  std::string note;
};
CertifiedRegion certified_region(const Config& config, Measurement measurement, double phi_gain,
                                 double relative_tolerance = 1e-3);

}  // namespace hinfmc::study
