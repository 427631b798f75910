// Code multipath error of a DLL: the lock point of a non-coherent early-minus-late power
// discriminator when delayed, attenuated, phase-shifted copies arrive with the reference path.
#pragma once

#include <span>

namespace urbantoll::sim {

/// A copy of the signal relative to the reference (first-arriving) path.
struct PathCopy {
  double delay_chips = 0.0;  // > 0, later than the reference
  double amplitude = 0.0;    // relative to the reference's
  double phase_rad = 0.0;    // carrier phase relative to the reference's
};

/// Tracking error [chips] (positive = the pseudorange is too long): the zero of
///   D(e) = |C(e - d/2)|^2 - |C(e + d/2)|^2,  C(x) = R(x) + sum_k a_k exp(j phi_k) R(x - tau_k),
/// R the triangular BPSK autocorrelation, nearest the no-multipath lock point, found by
/// bisection. Bounded: |error| <= d/2 + the largest delay within reach (copies later than
/// 1 + d/2 chips do not touch the correlators and are ignored).
double dll_multipath_error_chips(std::span<const PathCopy> copies, double spacing_chips);

/// Amplitude factor of the prompt correlator, |C(0)|: the fading that the copies cause on C/N0.
double prompt_amplitude(std::span<const PathCopy> copies);

}  // namespace urbantoll::sim
