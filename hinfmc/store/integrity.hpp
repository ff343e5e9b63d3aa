#pragma once
// A campaign database proves its own integrity: every committed trial index carries a
// checksum of its rows in each result table, and the campaign row a checksum of its
// settings, so an edited or damaged database is named as such by every reader instead of
// being summarized, merged or resumed.
//
//   trial_checksums(trial, trials_rows, trials_checksum, metrics_rows, metrics_checksum,
//                   series_rows, series_checksum)   one row per committed trial index,
//                   written in the transaction that writes the trial's rows
//   campaign.checksum                             of every other column of the campaign row,
//                   rewritten with each write of the row
//
// A checksum is CRC-64/XZ (Boost.CRC) over each row's values as SQLite returns them (storage
// class, then the value's bytes), rows in primary-key order. It names accidental damage and
// edits made with sqlite3 or any other tool; it is not a signature: someone who recomputes it
// can forge a database. verify_integrity() also checks, in the same pass, what no checksum can
// vouch for: every value's storage class against its column's declared type, the state and
// estimator domains, the status, trial indices within the campaign's range, a finished
// campaign holding every one of its trials, and rows without a checksum.
//
// Thread safety: as Database (one thread at a time per connection).
#include <cstdint>
#include <vector>

#include "hinfmc/store/result_database.hpp"

namespace hinfmc::study {

/// Writes the trial_checksums rows of `trials` from their rows now in the database (inside
/// the transaction that wrote them). `with_series`: the trials that wrote series rows (the
/// others' series checksum is that of no rows, without a scan of the series table).
void record_trial_checksums(Database& db, const std::vector<std::int64_t>& trials,
                            const std::vector<std::int64_t>& with_series);

/// Copies the trial_checksums of an attached shard (`schema`.trial_checksums) into `db`.
void copy_trial_checksums(Database& db, const char* schema);

/// Rewrites campaign.checksum from the campaign row as it now is.
void record_campaign_checksum(Database& db);

/// InputError naming the file, the table, the trial and what is wrong, for the first
/// mismatch; nothing is written.
void verify_integrity(Database& db);

}  // namespace hinfmc::study
