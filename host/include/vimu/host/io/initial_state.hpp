#pragma once
// Where `vimu host` starts its integration and which gravity it uses for a node:
// --initial-state FILE (the first row of an EuRoC state CSV, e.g. `vimu emulate --truth`;
// its "# gravity_m_s2:" comment names the world's gravity), --initial-pose from the
// configuration, or a static alignment; --gravity G | measured, else the file's, else the
// gravity of the profile the node's INFO names (the caller looks it up), else the standard
// 9.80665.
#include <optional>
#include <string>
#include <vector>

#include "vimu/host/daemon/node_pipeline.hpp"
#include "vimu/host/integration/strapdown.hpp"

namespace vimu::host::io {

struct InitialState {
  integration::NavState state;
  std::optional<double> gravity_m_s2;  // from the file's comment
};

// Throws naming the file and line. Cost: reads up to the first state row.
InitialState read_initial_state(const std::string& path);
// x,y,z,qw,qx,qy,qz[,vx,vy,vz]; throws naming the problem (count, NaN, non-unit quaternion).
integration::NavState initial_pose(const std::vector<double>& values);

struct GravityChoice {
  std::string option;               // --gravity: "" (automatic), "measured", or a number
  std::optional<double> from_file;  // --initial-state's comment
  std::string file;
};
// The world gravity of the profile a node's INFO names, when it names a known one.
struct ProfileGravity {
  double m_s2 = 0;
  std::string profile_name;
};
// The gravity of one node, by the rules above; throws if --gravity is not a number in (0, 100).
daemon::Gravity choose_gravity(const GravityChoice& choice, const ProfileGravity* profile);

}  // namespace vimu::host::io
