// SHA-256 chain of charge records: canonical text, hashing with OpenSSL EVP, verification.
#include "tolling/store/hash_chain.hpp"

#include <openssl/evp.h>

#include <array>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace urbantoll::store {
namespace {

void append_escaped(std::string& out, const std::string& field) {
  for (const char c : field) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  out += '\n';
}

void append_int(std::string& out, std::int64_t v) {
  out += std::to_string(v);
  out += '\n';
}

std::string to_hex(const unsigned char* bytes, unsigned n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * n);
  for (unsigned i = 0; i < n; ++i) {
    hex += kDigits[bytes[i] >> 4];
    hex += kDigits[bytes[i] & 0xf];
  }
  return hex;
}

struct MdCtxFree {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};

}  // namespace

const std::string& genesis_hash() {
  static const std::string kGenesis(64, '0');
  return kGenesis;
}

std::string canonical_text(const charging::ChargeRecord& r) {
  std::string out;
  out.reserve(256 + r.detail_json.size());
  append_escaped(out, r.vehicle);
  append_escaped(out, r.zone);
  append_escaped(out, r.trip);
  append_int(out, r.start_ns);
  append_int(out, r.end_ns);
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.3f\n", r.distance_m);
  out += buf.data();
  append_int(out, r.amount_minor);
  append_escaped(out, r.currency);
  append_escaped(out, charging::to_string(r.evidence));
  append_escaped(out, charging::to_string(r.status));
  append_escaped(out, r.band);
  append_escaped(out, r.vehicle_class);
  append_escaped(out, r.detail_json);
  out += std::to_string(r.chain_index);  // the last field: no newline after it
  return out;
}

std::string sha256_hex(const std::string& bytes) {
  std::unique_ptr<EVP_MD_CTX, MdCtxFree> ctx(EVP_MD_CTX_new());
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned n = 0;
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size()) != 1 ||
      EVP_DigestFinal_ex(ctx.get(), md.data(), &n) != 1)
    throw std::runtime_error("SHA-256 (OpenSSL EVP) failed");
  return to_hex(md.data(), n);
}

std::string chain_hash(const std::string& prev_hash, const charging::ChargeRecord& r) {
  return sha256_hex(prev_hash + '\n' + canonical_text(r));
}

ChainVerdict verify_chain_records(const std::string& vehicle,
                                  const std::vector<charging::ChargeRecord>& records) {
  ChainVerdict v;
  v.vehicle = vehicle;
  v.records = records.size();
  const auto fail = [&v](std::uint64_t index, const char* reason) {
    v.intact = false;
    v.first_bad_index = index;
    v.reason = reason;
    return v;
  };
  std::uint64_t expected_index = 1;
  const std::string* prev = &genesis_hash();
  for (const charging::ChargeRecord& r : records) {
    if (r.chain_index != expected_index) return fail(r.chain_index, "index gap");
    if (r.prev_hash != *prev) return fail(r.chain_index, "prev_hash does not link");
    if (chain_hash(r.prev_hash, r) != r.hash) return fail(r.chain_index, "hash mismatch");
    prev = &r.hash;
    ++expected_index;
  }
  return v;
}

}  // namespace urbantoll::store
