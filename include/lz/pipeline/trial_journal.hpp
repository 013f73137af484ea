#pragma once
// Finished descents of a trial campaign on disk, so that an interrupted campaign (a live one of
// 10 trials runs about 3 h on 2 cores) goes on where it stopped (`lz-eval trials --resume`) instead
// of starting again. One text file per descent, named by its row, trial and the campaign's key;
// written whole after each descent (a temporary file renamed over it), so a descent cut short
// leaves no file and is run again. A descent is reused only under the same key: the same binary,
// graph file contents, settings, mode, comparison and stop rules (campaignKey()).
#include <cstdint>
#include <string>

#include "lz/pipeline/trial_campaign.hpp"

namespace lz::pipeline {

/// A 16-hex-digit fingerprint of everything that decides a campaign's descents: `salt` (the
/// caller's identity of the code, e.g. a hash of the running binary), the graph file's contents
/// (the built-in graph: its name), the user's settings, the mode, the comparison and the stop rules.
std::string campaignKey(const CampaignOptions& o, const std::string& salt);

/// FNV-1a 64 of a file's bytes as 16 hex digits; "" when it cannot be read.
std::string fileFingerprint(const std::string& path);

/// Not shared between threads except through distinct descents (each its own file).
class TrialJournal {
 public:
  /// dir: the folder (created on the first save); key: campaignKey().
  TrialJournal(std::string dir, std::string key);

  /// The descent recorded for (row, trial, snapshot) under this key into `run` (run.row is left to
  /// the caller); false when there is none, or it cannot be read whole (then the descent runs again).
  bool load(const std::string& row_name, int trial, bool snapshot, TrialRun& run) const;

  /// Records a finished descent (and its snapshot as a PNG beside it). Throws InputError naming the
  /// file when it cannot write.
  void save(const std::string& row_name, bool snapshot, const TrialRun& run) const;

  /// The file a descent is recorded in.
  std::string path(const std::string& row_name, int trial, bool snapshot) const;

 private:
  std::string dir_, key_;
};

}  // namespace lz::pipeline
