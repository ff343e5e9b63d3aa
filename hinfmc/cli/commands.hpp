#pragma once
// The hinfmc subcommands. Each `add_*` registers a subcommand, its options and the
// callback that runs it; errors are thrown (InputError → exit 2, SynthesisFailure →
// exit 3, ...) and mapped to exit codes in one place, cli.cpp.
#include <CLI/CLI.hpp>
#include <string>

#include "hinfmc/vocabulary/campaign_summary.hpp"

namespace hinfmc::cli {

void add_linearize(CLI::App& app);
void add_synth(CLI::App& app);
void add_trial(CLI::App& app);
void add_run(CLI::App& app);
void add_export(CLI::App& app);
void add_merge(CLI::App& app);
void add_regress(CLI::App& app);
void add_report(CLI::App& app);
void add_reproduce(CLI::App& app);
void add_worst_case(CLI::App& app);

/// Writes DIR/report.md, report.html, tables.tex, tables.csv and fig/ from
/// DIR/results.sqlite (study/ reads it, reports/ writes it up). InputError for a missing or
/// foreign database or an unwritable directory. `summary`, when given, is the campaign's
/// summary just computed from the same database (write_summary's) by the process that wrote
/// it, which then is neither verified nor computed a second time. `threads`: gnuplot processes at
/// once (0 = one per core).
void write_campaign_report(const std::string& dir,
                           const vocabulary::CampaignSummary* summary = nullptr, int threads = 0);

}  // namespace hinfmc::cli
