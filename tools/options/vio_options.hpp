#pragma once
// --vio-walk and --vio-noise: what the VIO files' random walk and noise density are
// (allan_report.hpp's VioOptions), for every command that writes them (allan, calibrate, host).
#include <string>

#include "../allan_report.hpp"
#include "cli.hpp"

namespace vimu::tools {

struct VioChoice {
  std::string walk = "fitted";
  std::string noise = "white";
  host::analysis::VioOptions options() const {
    host::analysis::VioOptions o;
    o.covering_walk = walk == "covering";
    o.density_with_fast_terms = noise == "with-fast";
    return o;
  }
};

inline void add_vio_options(cli::App& command, VioChoice& choice) {
  command
      .add_option("--vio-walk", choice.walk,
                  "the VIO files' random walk: fitted (the model's K, its other bias terms in the comment: what the sensor's "
                  "random walk is) or covering (one walk that covers every slow term over 1-100 s: a VIO then trusts the IMU less)")
      ->check(cli::IsMember({"fitted", "covering"}))
      ->capture_default_str();
  command
      .add_option("--vio-noise", choice.noise,
                  "the VIO files' noise density: white (N, the fast terms in the comment) or with-fast (N with the fast terms: "
                  "rounding, Gauss-Markov under 1 s, sinusoids from 1 Hz)")
      ->check(cli::IsMember({"white", "with-fast"}))
      ->capture_default_str();
}

}  // namespace vimu::tools
