#pragma once
// Which estimate a reported white noise comes from, when the sensor may move: one rule for
// `vimu allan` and the daemon (docs/allan.md, "Noise while moving").
#include <cstdint>

namespace vimu::host::motion {

enum class NoiseSource : std::uint8_t {
  FullFit,      // the full fit over the still segments (or a record taken as still)
  Differences,  // the white noise of the 2nd/3rd differences, valid while moving
  Reference,    // the full fit of the residual measured - ideal IMU of a known motion
  None,         // no estimate identifies it
};

// Short names for JSON and metrics labels: still | moving | reference | none.
const char* noise_source_label(NoiseSource source);
// A sentence for tables.
const char* noise_source_description(NoiseSource source);

// The full fit when it identifies N and the still time is at least the moving time (or it is
// of the residual against a reference), else the differences when they identify N, else the
// full fit if it does, else none. (A short record's full fit may leave N unidentified in an
// extended model whose terms share the short taus; the differences still know it.)
NoiseSource choose_white_source(bool reference, bool fit_identifies, double still_s, double moving_s, bool differences_identify);

}  // namespace vimu::host::motion
