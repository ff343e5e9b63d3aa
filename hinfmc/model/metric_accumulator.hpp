#pragma once
// The computation of the vocabulary's metrics (vocabulary/metric_table.hpp; DESIGN.md §7, §11),
// accumulated in one pass over the samples k = 0..N, per state j, with e = x_j − x̂_j:
//   steady RMSE_j  = √( mean_{t_k >= T_s} e² )          (T_s = MetricSettings::steady_from)
//   RMSE_j         = √( mean_k e² )                      (whole horizon, the paper's)
//   peak error_j   = max_{t_k >= T_s} |e|
//   convergence_j  = t_{m+1}, m the last sample with |e| > band_j among those before
//                    T − dwell (an exit in the horizon's last `convergence_dwell` cannot be
//                    told from a spike); 0 when none leaves the band; +∞ (censored: not
//                    converged within the horizon) when the exit at m lasts to the end.
//                    band_j is fixed per case and state (MetricSettings), not per estimator,
//                    so convergence times compare across estimators.
//   NRMSE_j        = RMSE_j / (max_k x_j − min_k x_j) · 100 %
//   R²_j           = 1 − Σ_k e² / Σ_k (x_j − x̄_j)²
// The band is known from the start, so one pass keeps, per state, the last sample outside it
// before T − dwell and whether the error has been outside ever since. Sums of squares about
// the mean use Welford's update.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "hinfmc/config/metric_settings.hpp"
#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::study {

/// Every metric of the vocabulary per state: values[metric][j] for x_{j+1}.
struct StateMetrics {
  vocabulary::PerMetric<std::array<double, sim::kStates>> values{};

  std::array<double, sim::kStates>& operator[](vocabulary::MetricId metric) {
    return values[vocabulary::index_of(metric)];
  }
  const std::array<double, sim::kStates>& operator[](vocabulary::MetricId metric) const {
    return values[vocabulary::index_of(metric)];
  }
  /// Every value NaN (an estimator that diverged has no metric).
  void invalidate();
};

/// The true state's statistics the metrics need — its mean and sum of squares about it
/// (Welford) and its range — which are the same for every estimator of a trial: a trial
/// accumulates them once and every estimator's MetricsAccumulator reads them.
class TruthAccumulator {
 public:
  void add(const sim::State& x);
  std::int64_t count() const { return n_; }

 private:
  friend class MetricsAccumulator;
  std::int64_t n_ = 0;
  sim::State mean_ = sim::State::Zero();
  sim::State m2_ = sim::State::Zero();  // Σ (x − x̄)², Welford
  sim::State min_ = sim::State::Constant(std::numeric_limits<double>::infinity());
  sim::State max_ = sim::State::Constant(-std::numeric_limits<double>::infinity());
};

class MetricsAccumulator {
 public:
  /// `dt` is the sample interval (the convergence time is the sample after the last
  /// excursion), `duration` the horizon T (for the default T_s), `bands` the case's
  /// convergence band per state (convergence_bands()).
  MetricsAccumulator(MetricSettings settings, double dt, double duration, const sim::State& bands);
  /// Sample k at time t (samples must come in order, k = 0..N).
  void add(double t, const sim::State& x, const sim::State& x_hat);
  StateMetrics result() const { return result(truth_); }
  /// The same with the true state's statistics kept by the caller: add_error() for every
  /// sample, and `truth` must have seen exactly the same samples' x.
  void add_error(double t, const sim::State& x, const sim::State& x_hat);
  StateMetrics result(const TruthAccumulator& truth) const;
  std::int64_t count() const { return n_; }
  std::int64_t steady_count() const { return steady_n_; }

 private:
  MetricSettings settings_;
  double dt_;
  double steady_from_;   // T_s less Δt/1000, so that a T_s on the sample grid is not lost
  double judged_until_;  // T − dwell (less Δt/1000): exits that begin later are not judged
  sim::State bands_;
  std::int64_t n_ = 0, steady_n_ = 0;
  sim::State squared_error_ = sim::State::Zero();
  sim::State steady_squared_error_ = sim::State::Zero();
  sim::State peak_ = sim::State::Zero();
  TruthAccumulator truth_;  // add()'s own
  // Per state: the last judged sample outside the band (−∞: none), and whether every sample
  // since the start of that exit has been outside (the exit lasts to the end).
  std::array<double, sim::kStates> last_out_{};
  std::array<bool, sim::kStates> out_since_{};
};

/// The fixed error scale of each state for a case measured by C with noise σ_v: σ_v for a
/// measured state, rate_scale for any other (only rates go unmeasured). The convergence band
/// and the normalized calibration criterion are in these units.
sim::State state_scales(const MetricSettings& settings, const sim::OutputMatrix& C,
                        double measurement_noise);

/// The convergence band of each state for a case measured by C with noise σ_v:
/// max(k·σ_v, floor) for a measured state, max(k·rate_scale, floor) for any other.
sim::State convergence_bands(const MetricSettings& settings, const sim::OutputMatrix& C,
                             double measurement_noise);

}  // namespace hinfmc::study
