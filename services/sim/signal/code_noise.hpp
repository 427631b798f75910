// Code and carrier thermal noise of the tracking loops from C/N0: the DLL formula of a
// non-coherent early-minus-late power discriminator (Betz & Kolodziejski 2000) and the PLL's.
#pragma once

#include "gnss/core/sat_id.hpp"

namespace urbantoll::sim {

struct DllOptions {
  double correlator_spacing_chips = 0.5;  // early-late spacing d
  double loop_bandwidth_hz = 0.5;         // B_L, carrier-aided DLL
  double integration_time_s = 0.02;       // T, predetection integration
  double pll_bandwidth_hz = 10.0;         // carrier loop, for the phase noise
};

/// Length of one code chip of the primary signal [m]: GPS/QZSS/SBAS C/A and Galileo E1 at
/// 1.023 Mchip/s, GLONASS 0.511, BeiDou B1I 2.046.
double chip_length_m(gnss::GnssSystem system);

/// DLL thermal noise, chips (infinite front-end bandwidth, BPSK):
///   sigma^2 = B_L d / (2 C/N0) * (1 + 2 / (T C/N0 (2 - d))),  C/N0 in Hz.
double dll_sigma_chips(const DllOptions& o, double cn0_dbhz);
/// The same in metres for a system's chip length.
double dll_sigma_m(const DllOptions& o, double cn0_dbhz, gnss::GnssSystem system);
/// PLL thermal phase noise in metres at wavelength lambda_m:
///   sigma = lambda / (2 pi) * sqrt(B_P / C/N0 * (1 + 1 / (2 T C/N0))).
double pll_sigma_m(const DllOptions& o, double cn0_dbhz, double lambda_m);

}  // namespace urbantoll::sim
