#include "vimu/host/motion/noise_source.hpp"

namespace vimu::host::motion {

const char* noise_source_label(NoiseSource source) {
  switch (source) {
    case NoiseSource::FullFit:
      return "still";
    case NoiseSource::Differences:
      return "moving";
    case NoiseSource::Reference:
      return "reference";
    case NoiseSource::None:
      return "none";
  }
  return "none";
}

const char* noise_source_description(NoiseSource source) {
  switch (source) {
    case NoiseSource::FullFit:
      return "the full fit (still data)";
    case NoiseSource::Differences:
      return "the 2nd/3rd differences (valid while moving)";
    case NoiseSource::Reference:
      return "the full fit of the residual against the reference";
    case NoiseSource::None:
      return "no estimate identifies it";
  }
  return "?";
}

NoiseSource choose_white_source(bool reference, bool fit_identifies, double still_s, double moving_s, bool differences_identify) {
  if (reference && fit_identifies) return NoiseSource::Reference;
  if (reference) return differences_identify ? NoiseSource::Differences : NoiseSource::None;
  if (fit_identifies && still_s >= moving_s) return NoiseSource::FullFit;
  if (differences_identify) return NoiseSource::Differences;
  return fit_identifies ? NoiseSource::FullFit : NoiseSource::None;
}

}  // namespace vimu::host::motion
