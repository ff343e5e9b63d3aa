// hinfmc regress: compare a campaign with a stored baseline (study/regression.hpp), or
// record one.
#include <iostream>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/store/result_database.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/study/regression.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

struct RegressOptions {
  std::string dir;
  std::string baseline;
  std::string write_baseline;
  std::string rtol_text, atol_text;
};

void run_regress(const RegressOptions& o) {
  if (!o.write_baseline.empty()) {
    if (!o.baseline.empty())
      throw InputError("--write-baseline and --baseline: expected one of them, not both");
    require_writable_file(o.write_baseline, "--write-baseline", {results_database_path(o.dir)});
    // A running or stopped campaign holds only some rows: its baseline would pin a fragment.
    // A finished shard records finished_at as a whole campaign does, and may be recorded.
    if (ResultReader::open_directory(o.dir).campaign().finished_at.empty())
      throw InputError(o.dir + ": unfinished campaign (no finished_at): run --resume first");
    const vocabulary::OrderedJson baseline = build_baseline(o.dir);
    const std::string text = baseline.dump(1) + "\n";
    if (text.size() > kMaxBaselineBytes)
      throw InputError(o.dir + ": its baseline would be " + std::to_string(text.size()) +
                       " bytes, over the " + kMaxBaselineText +
                       " limit of a baseline file; expected a smaller campaign");
    write_file_atomically(o.write_baseline, text, "--write-baseline");
    std::cout << "wrote baseline " << o.write_baseline << " (" << baseline["rows"].size()
              << " rows)\n";
    return;
  }
  if (o.baseline.empty())
    throw InputError("regress: expected --baseline FILE or --write-baseline FILE");
  Tolerance tolerance;
  if (!o.rtol_text.empty()) tolerance.rtol = parse_real(o.rtol_text, "--rtol", 0.0);
  if (!o.atol_text.empty()) tolerance.atol = parse_real(o.atol_text, "--atol", 0.0);
  const double rtol = tolerance.rtol, atol = tolerance.atol;
  const vocabulary::OrderedJson then = read_baseline(o.baseline);
  const vocabulary::OrderedJson now = build_baseline(o.dir);
  const std::vector<std::string> drift = compare_with_baseline(now, then, tolerance, o.baseline);
  if (drift.empty()) {
    std::cout << "regress: " << now["rows"].size() << " rows and the summary match " << o.baseline
              << " (rtol " << rtol << ", atol " << atol << ")\n";
    return;
  }
  std::cout << "regress: " << drift.size() << " value(s) drifted from " << o.baseline << " (rtol "
            << rtol << ", atol " << atol << "):\n";
  const std::size_t shown = std::min<std::size_t>(drift.size(), 50);
  for (std::size_t i = 0; i < shown; ++i) std::cout << "  " << drift[i] << '\n';
  if (shown < drift.size()) std::cout << "  ... and " << drift.size() - shown << " more\n";
  throw RegressionDrift(std::to_string(drift.size()) + " value(s) drifted, first: " + drift[0]);
}

}  // namespace

void add_regress(CLI::App& app) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* sub = app.add_subcommand(
      "regress", "Compare a campaign with a stored baseline (exit 1 on drift), or record one");
  sub->add_option("dir", o->dir, "Campaign directory")->required();
  sub->add_option("--baseline", o->baseline, "Baseline file to compare with");
  sub->add_option("--write-baseline", o->write_baseline, "Record the campaign as a baseline file");
  sub->add_option("--rtol", o->rtol_text, "Relative tolerance (default 1e-9)");
  sub->add_option("--atol", o->atol_text, "Absolute tolerance (default 1e-12)");
  sub->callback([o] { run_regress(*o); });
}

}  // namespace hinfmc::cli
