#pragma once
// Reading a campaign database into the report layer's input, and writing the report —
// `hinfmc report DIR`, also run at the end of `hinfmc run`. Reads only the database.
#include <cstdint>
#include <string>

#include "reports/campaign_report.hpp"
#include "study/result_store.hpp"

namespace hinfmc::study {

/// Figures draw at most the first this many trial indices (their per-trial rows are held in
/// memory); the tables and statistics always use every stored trial. Keeps the memory of
/// `hinfmc run` flat in the number of trials.
constexpr std::int64_t kReportFigureTrials = 2000;

reports::ReportInput read_report_input(Database& db);

/// Writes DIR/report.md, report.html, tables.tex, tables.csv and fig/ from
/// DIR/results.sqlite. InputError for a missing or foreign database.
void write_report(const std::string& dir);

}  // namespace hinfmc::study
