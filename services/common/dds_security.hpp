// DDS Security for urbantoll's participants: Fast DDS's built-in PKI-DH authentication,
// access control with signed governance and permissions, and AES-GCM-GMAC encryption.
// Also the participants' network interfaces (docs/security.md).
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>
#include <vector>

namespace urbantoll::service {

/// Where a participant's security files are: `dir` as written by deploy/security/make-certs.sh,
/// holding ca.cert.pem (identity and permissions CA), governance.p7s, and per identity
/// <identity>.cert.pem, <identity>.key.pem, <identity>.permissions.p7s. An optional
/// permissions_ca.cert.pem, when present, is the permissions CA instead of ca.cert.pem.
struct SecurityOptions {
  std::string dir;       // empty = unsecured (the embedded demo; the participant logs a warning)
  std::string identity;  // "server", a vehicle id, "fleet", ...
  bool enabled() const { return !dir.empty(); }
};

/// The files apply_security() uses for `options`, in the order they are checked.
std::vector<std::string> security_files(const SecurityOptions& options);

/// Adds the security plugin properties for `options` to `qos`; throws std::runtime_error naming
/// the first missing or unreadable file. Does nothing when !options.enabled().
void apply_security(const SecurityOptions& options, eprosima::fastdds::dds::DomainParticipantQos& qos);

/// The line to log at start: which identity is used, or, unsecured, the warning
/// "DDS Security off: any participant on domain N may publish epochs and read fixes (...)".
std::string security_mode_message(const SecurityOptions& options, int domain);

/// Restricts the participant's UDPv4 transport to `interfaces`, IPv4 addresses separated by
/// commas: Fast DDS's builtin transports are replaced by UDPv4 with that interface whitelist plus
/// shared memory. With only loopback addresses, discovery goes unicast to 127.0.0.1 (lo has no
/// multicast); with other addresses multicast discovery stays, plus unicast to 127.0.0.1 when it
/// is in the list.
///   ""    = the default: 127.0.0.1, unless `qos` already has user transports (an XML profile or
///           FASTRTPS_DEFAULT_PROFILES_FILE chose them), which are then left alone;
///   "all" = Fast DDS's builtin transports, every interface (the behaviour before the option).
/// Throws std::invalid_argument for anything else that is not a list of IPv4 addresses.
/// Returns a description for the log ("UDPv4 on 127.0.0.1 + SHM", ...).
std::string apply_interfaces(const std::string& interfaces, int domain,
                             eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace urbantoll::service
