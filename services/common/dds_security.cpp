#include "common/dds_security.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "common/split_list.hpp"

namespace urbantoll::service {

namespace fdds = eprosima::fastdds::dds;

namespace {

/// Identities name files: the characters of a vehicle id only (no path separators).
bool valid_identity(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (const char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == ':' || c == '-';
    if (!ok) return false;
  }
  return id != "." && id != "..";
}

std::string readable_file(const std::filesystem::path& p) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw std::runtime_error("DDS Security: missing file " + p.string() +
                             " (make it with deploy/security/make-certs.sh; docs/security.md)");
  if (!std::ifstream(p).good()) throw std::runtime_error("DDS Security: cannot read " + p.string());
  return "file://" + p.string();  // Fast DDS 2.9 wants file:// and takes the rest as the path
}

std::filesystem::path security_dir(const SecurityOptions& o) {
  std::error_code ec;
  auto dir = std::filesystem::absolute(o.dir, ec);
  if (ec) dir = o.dir;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error("DDS Security: " + o.dir +
                             " is not a folder (make it with deploy/security/make-certs.sh)");
  if (!valid_identity(o.identity))
    throw std::runtime_error("DDS Security: \"" + o.identity +
                             "\" is not an identity (1-64 of A-Za-z0-9._:-)");
  return dir.lexically_normal();
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

bool is_loopback(const std::string& s) { return s.rfind("127.", 0) == 0; }

}  // namespace

std::vector<std::string> security_files(const SecurityOptions& o) {
  if (!o.enabled()) return {};
  const auto dir = security_dir(o);
  std::vector<std::string> files{(dir / "ca.cert.pem").string(), (dir / "governance.p7s").string(),
                                 (dir / (o.identity + ".cert.pem")).string(),
                                 (dir / (o.identity + ".key.pem")).string(),
                                 (dir / (o.identity + ".permissions.p7s")).string()};
  std::error_code ec;
  if (std::filesystem::exists(dir / "permissions_ca.cert.pem", ec))
    files.push_back((dir / "permissions_ca.cert.pem").string());
  return files;
}

void apply_security(const SecurityOptions& options, fdds::DomainParticipantQos& qos) {
  if (!options.enabled()) return;
  const auto files = security_files(options);
  std::vector<std::string> uri;
  uri.reserve(files.size());
  for (const auto& f : files) uri.push_back(readable_file(f));
  const std::string& identity_ca = uri[0];
  const std::string& permissions_ca = uri.size() > 5 ? uri[5] : uri[0];
  auto& props = qos.properties().properties();
  const auto set = [&props](const std::string& name, const std::string& value) {
    for (auto& p : props)
      if (p.name() == name) {
        p.value() = value;
        return;
      }
    props.emplace_back(name, value);
  };
  // Authentication: PKI-DH (X.509 certificates of one identity CA, ECDH key agreement).
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", identity_ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri[2]);
  set("dds.sec.auth.builtin.PKI-DH.private_key", uri[3]);
  // Access control: governance (domain and topic rules) and this identity's grant, both signed by
  // the permissions CA; every remote participant's grant is checked against the same CA.
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", permissions_ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", uri[1]);
  set("dds.sec.access.builtin.Access-Permissions.permissions", uri[4]);
  // Cryptography: AES-GCM (encryption) / GMAC (signing), as the governance asks per topic.
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::string security_mode_message(const SecurityOptions& options, int domain) {
  if (options.enabled())
    return "DDS Security on: identity " + options.identity + " from " + options.dir +
           " (PKI-DH, signed governance and permissions, AES-GCM-GMAC) on domain " + std::to_string(domain);
  return "DDS Security off: any participant on domain " + std::to_string(domain) +
         " may publish epochs and read fixes (embedded demo only; see docs/security.md)";
}

std::string apply_interfaces(const std::string& interfaces, int domain, fdds::DomainParticipantQos& qos) {
  auto& transport = qos.transport();
  std::vector<std::string> addresses;
  if (interfaces == "all") return "Fast DDS builtin transports (UDPv4 on every interface + SHM)";
  if (interfaces.empty()) {
    if (!transport.user_transports.empty() || !transport.use_builtin_transports)
      return "transports of the XML profile";
    addresses.emplace_back("127.0.0.1");
  } else {
    addresses = split_commas(interfaces);
    if (addresses.empty()) throw std::invalid_argument("--interfaces: no address in \"" + interfaces + "\"");
    for (const auto& a : addresses)
      if (!is_ipv4(a))
        throw std::invalid_argument("--interfaces: \"" + a +
                                    "\" is not an IPv4 address (addresses separated by commas, or all)");
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = addresses;
  // Unicast discovery reaches this many participants per domain and host (Fast DDS default 4).
  udp->maxInitialPeersRange = 20;
  transport.user_transports.clear();
  transport.user_transports.push_back(udp);
  transport.user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  transport.use_builtin_transports = false;

  bool loopback = false, other = false;
  for (const auto& a : addresses) (is_loopback(a) ? loopback : other) = true;
  std::string description = "UDPv4 on";
  for (const auto& a : addresses) description += " " + a;
  description += " + SHM";
  if (loopback) {
    // lo carries no multicast: SPDP goes unicast to the participant ports on 127.0.0.1; other
    // listed interfaces keep the standard multicast group (which an explicit list would replace).
    auto& peers = qos.wire_protocol().builtin.initialPeersList;
    eprosima::fastrtps::rtps::Locator_t lo;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(lo, 127, 0, 0, 1);
    peers.push_back(lo);
    if (other) {
      eprosima::fastrtps::rtps::Locator_t mc;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(mc, 239, 255, 0, 1);
      const auto& port = qos.wire_protocol().port;
      mc.port = port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain) + port.offsetd0;
      peers.push_back(mc);
    }
    description += ", discovery unicast to 127.0.0.1";
    if (other) description += " and multicast";
  }
  return description;
}

}  // namespace urbantoll::service
