// Batch kernels that run one reference estimator per lane: for estimators whose step has
// data-dependent structure (a window of innovations) that lock-step SIMD would not speed up.
// Each lane's numbers are its reference estimator's, bit for bit, by construction.
#include <memory>
#include <vector>

#include "hinfmc/sim/batch.hpp"

namespace hinfmc::sim {

namespace {

class LaneByLane final : public BatchEstimator {
 public:
  LaneByLane(std::vector<std::unique_ptr<Estimator>> lanes, Eigen::Index outputs)
      : lanes_(std::move(lanes)), outputs_(outputs) {}

  void reset(const BatchState& x_hat0, const BatchOutput& y0) override {
    for (int l = 0; l < kLaneWidth; ++l) {
      lanes_[static_cast<std::size_t>(l)]->reset(lane_state(x_hat0, l), lane_output(y0, l));
      set_lane(estimate_, l, lanes_[static_cast<std::size_t>(l)]->estimate());
    }
  }
  void step(const LaneSchedule& rho, const Input& u, const BatchOutput& y_next) override {
    for (int l = 0; l < kLaneWidth; ++l) {
      const IntervalSchedule lane_rho(rho.start[l], rho.middle[l], rho.end[l]);
      lanes_[static_cast<std::size_t>(l)]->step(lane_rho, u, lane_output(y_next, l));
      set_lane(estimate_, l, lanes_[static_cast<std::size_t>(l)]->estimate());
    }
  }
  const BatchState& estimate() const override { return estimate_; }

 private:
  Output lane_output(const BatchOutput& y, int lane) const {
    Output out(outputs_);
    for (Eigen::Index i = 0; i < outputs_; ++i) out[i] = y[static_cast<std::size_t>(i)][lane];
    return out;
  }

  std::vector<std::unique_ptr<Estimator>> lanes_;
  Eigen::Index outputs_;
  BatchState estimate_{};
};

}  // namespace

std::unique_ptr<BatchEstimator> make_batch_adaptive_ekf(const NlpvModel& model,
                                                        const OutputMatrix& C, double dt,
                                                        const AdaptiveFilterOptions& options) {
  std::vector<std::unique_ptr<Estimator>> lanes;
  for (int l = 0; l < kLaneWidth; ++l)
    lanes.push_back(std::make_unique<AdaptiveExtendedKalmanFilter>(model, C, dt, options));
  return std::make_unique<LaneByLane>(std::move(lanes), C.rows());
}

std::unique_ptr<BatchEstimator> make_batch_imm(const OutputMatrix& C, double dt,
                                               const ImmOptions& options) {
  std::vector<std::unique_ptr<Estimator>> lanes;
  for (int l = 0; l < kLaneWidth; ++l)
    lanes.push_back(std::make_unique<InteractingMultipleModelFilter>(C, dt, options));
  return std::make_unique<LaneByLane>(std::move(lanes), C.rows());
}

}  // namespace hinfmc::sim
