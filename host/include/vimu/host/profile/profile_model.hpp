#pragma once
// One mapping between the two views of a sensor's noise: the Allan model (host/allan, what a
// fit finds) and a profile axis (what the firmware emulates).
//
//   Allan term        profile key (firmware)
//   quantization Q    quantization_noise
//   white N, filter L white_noise_density, output_filter_samples
//   random_walk K     bias_random_walk
//   gauss_markov      gauss_markov[] {sigma, time_s}
//   sinusoid          sinusoids[] {amplitude, frequency_hz}
//   rounding lsb      the sensor's output_lsb
// Flicker (bias_instability) and rate ramp have no finite-state form: a profile cannot hold
// them, and profile_axis() refuses a model with them (fit with finite_state_only).
#include <string>

#include "vimu/host/allan/model_fit.hpp"
#include "vimu/host/profile/profile_file.hpp"

namespace vimu::host::profile {

// The Allan model of a profile axis (the output LSB, 0: none, as the rounding term).
allan::Model allan_model(const ProfileAxis& axis, double output_lsb);

// A fitted model as a profile axis; each value's comment says whether the fit identified it
// (an unidentified one is written as the fit's value, marked, with its 95 % upper bound).
// Throws std::runtime_error naming a term a profile cannot hold.
ProfileAxis profile_axis(const allan::ModelFit& fit);

}  // namespace vimu::host::profile
