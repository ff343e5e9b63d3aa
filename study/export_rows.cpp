#include "study/export_rows.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "study/output.hpp"

namespace hinfmc::study {

std::string ExportRow::label() const {
  std::string text = "trial " + std::to_string(trial) + " " + plant + "/" + scenario;
  if (!estimator.empty()) text += " " + estimator + " x" + std::to_string(state);
  return text;
}

std::vector<ExportRow> read_export_rows(Database& db) {
  Statement s(db,
              "SELECT t.trial, t.plant, t.scenario, t.status, t.payload, t.delta_a_norm, "
              "t.l2_gain, COALESCE(m.estimator, ''), COALESCE(m.state, 0), m.rmse, m.nrmse, m.r2, "
              "COALESCE(m.diverged, 0), m.diverged_at FROM trials t LEFT JOIN metrics m ON "
              "m.trial = t.trial AND m.plant = t.plant AND m.scenario = t.scenario ORDER BY "
              "t.trial, t.plant, t.scenario, m.estimator, m.state");
  std::vector<ExportRow> rows;
  while (s.step()) {
    ExportRow r;
    r.trial = s.integer(0);
    r.plant = s.text(1);
    r.scenario = s.text(2);
    r.status = s.text(3);
    r.payload = s.real(4);
    r.delta_a_norm = s.real(5);
    r.l2_gain = s.real(6);
    r.estimator = s.text(7);
    r.state = s.integer(8);
    r.rmse = s.real(9);
    r.nrmse = s.real(10);
    r.r2 = s.real(11);
    r.diverged = s.integer(12);
    r.diverged_at = s.real(13);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string to_csv(const std::vector<ExportRow>& rows) {
  std::ostringstream csv;
  csv << "trial,plant,scenario,status,payload,delta_a_norm,l2_gain,estimator,state,rmse,nrmse,r2,"
         "diverged,diverged_at\n";
  for (const ExportRow& r : rows) {
    const bool has_metrics = !r.estimator.empty();
    csv << r.trial << ',' << r.plant << ',' << r.scenario << ',' << r.status << ',';
    csv << full_precision(r.payload);
    csv << ',';
    csv << full_precision(r.delta_a_norm);
    csv << ',';
    csv << full_precision(r.l2_gain);
    csv << ',' << r.estimator << ',' << (has_metrics ? std::to_string(r.state) : "") << ',';
    for (double v : {r.rmse, r.nrmse, r.r2}) {
      csv << full_precision(v);
      csv << ',';
    }
    csv << (has_metrics ? std::to_string(r.diverged) : "") << ',';
    csv << full_precision(r.diverged_at);
    csv << '\n';
  }
  return csv.str();
}

}  // namespace hinfmc::study
