#pragma once
// Tests that edit a campaign database on purpose (an older version's settings, a campaign
// marked unfinished, hostile names) reseal it afterwards, as a forger who knows the format
// would: every checksum recomputed from the rows as they now are (store/integrity.hpp), so
// that the check under test is the one that refuses, not the integrity check before it.
#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <vector>

#include "hinfmc/store/integrity.hpp"

namespace hinfmc::testing {

inline void reseal(const std::string& database) {
  study::Database db(database, SQLITE_OPEN_READWRITE);
  const auto distinct_trials = [&](const char* table) {
    std::vector<std::int64_t> trials;
    study::Statement s(db, (std::string("SELECT DISTINCT trial FROM ") + table).c_str());
    while (s.step()) trials.push_back(s.integer(0));
    return trials;
  };
  db.exec("BEGIN; DELETE FROM trial_checksums;");
  study::record_trial_checksums(db, distinct_trials("trials"), distinct_trials("series"));
  study::record_campaign_checksum(db);
  db.exec("COMMIT");
}

}  // namespace hinfmc::testing
