#include "server/vehicle_allow_list.hpp"

#include <fstream>
#include <stdexcept>

#include "common/dds_convert.hpp"
#include "common/log_escape.hpp"

namespace urbantoll::server {

AllowList AllowList::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the vehicle allow-list " + path);
  AllowList list;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    std::string id = line.substr(first, last - first + 1);
    if (!service::valid_vehicle_id(id))
      throw std::runtime_error(path + ":" + std::to_string(number) + ": \"" + service::log_escape(id) +
                               "\" is not a vehicle id (1-32 characters of A-Z a-z 0-9 . _ : -)");
    list.ids_.insert(std::move(id));
  }
  if (in.bad()) throw std::runtime_error("error reading the vehicle allow-list " + path);
  return list;
}

VehicleAdmission::VehicleAdmission(std::string path) : path_(std::move(path)) {
  if (!path_.empty()) list_.store(std::make_shared<const AllowList>(AllowList::read(path_)));
}

bool VehicleAdmission::admits(const std::string& id) const {
  if (path_.empty()) return true;
  const std::shared_ptr<const AllowList> list = list_.load(std::memory_order_acquire);
  return list && list->contains(id);
}

std::size_t VehicleAdmission::reload() {
  if (path_.empty()) return 0;
  auto fresh = std::make_shared<const AllowList>(AllowList::read(path_));
  const std::size_t n = fresh->size();
  list_.store(std::move(fresh), std::memory_order_release);
  return n;
}

std::size_t VehicleAdmission::size() const {
  const std::shared_ptr<const AllowList> list = list_.load(std::memory_order_acquire);
  return list ? list->size() : 0;
}

}  // namespace urbantoll::server
