// The vehicles a server admits: an optional allow-list file (one id per line, '#' comments),
// swapped atomically when it is reloaded (SIGHUP) so workers never see a half-read list.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <unordered_set>

namespace urbantoll::server {

/// One immutable set of admitted ids.
class AllowList {
 public:
  /// Reads `path`: one vehicle id per line, blank lines and text after '#' ignored, surrounding
  /// blanks trimmed. Throws std::runtime_error (file, line, reason) on an unreadable file or an
  /// id that is not a valid vehicle id; a repeated id is accepted once.
  static AllowList read(const std::string& path);
  bool contains(const std::string& id) const { return ids_.count(id) > 0; }
  std::size_t size() const { return ids_.size(); }

 private:
  std::unordered_set<std::string> ids_;
};

/// Admission check shared by every shard: no file = every well-formed id is admitted.
class VehicleAdmission {
 public:
  VehicleAdmission() = default;
  explicit VehicleAdmission(std::string path);  // reads it now (throws like AllowList::read)
  bool admits(const std::string& id) const;
  /// Re-reads the file; on error keeps the current list and rethrows. Returns the new size.
  std::size_t reload();
  bool enabled() const { return !path_.empty(); }
  std::size_t size() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::atomic<std::shared_ptr<const AllowList>> list_;
};

}  // namespace urbantoll::server
