// DDS Security for urbantoll's participants: Fast DDS's built-in PKI-DH authentication,
// access control with signed governance and permissions, and AES-GCM-GMAC encryption.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

namespace urbantoll::service {

/// Where a participant's security files are: `dir` as written by deploy/security/make-certs.sh,
/// holding ca.cert.pem (identity and permissions CA), governance.p7s, and per identity
/// <identity>.cert.pem, <identity>.key.pem, <identity>.permissions.p7s.
struct SecurityOptions {
  std::string dir;       // empty = unsecured (the embedded demo; the participant logs a warning)
  std::string identity;  // "server", a vehicle id, "fleet", ...
  bool enabled() const { return !dir.empty(); }
};

/// Adds the security plugin properties for `options` to `qos`; throws std::runtime_error naming
/// the first missing or unreadable file. Does nothing when !options.enabled().
void apply_security(const SecurityOptions& options, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace urbantoll::service
