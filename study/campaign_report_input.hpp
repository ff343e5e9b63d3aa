#pragma once
// Reading a campaign database into the report layer's input, and writing the report —
// `hinfmc report DIR`, also run at the end of `hinfmc run`. Reads only the database.
#include <string>

#include "reports/campaign_report.hpp"
#include "study/result_store.hpp"

namespace hinfmc::study {

reports::ReportInput read_report_input(Database& db);

/// Writes DIR/report.md, report.html, tables.tex, tables.csv and fig/ from
/// DIR/results.sqlite. InputError for a missing or foreign database.
void write_report(const std::string& dir);

}  // namespace hinfmc::study
