// vimu::host_status alone (this program links only it): the JSON status lines parse as JSON (by
// nlohmann-json's parser), carry each counter, and say "unidentified" as null, never as 0: an
// invalid clock's drift, an infinite half width, an unfitted node's noise, an unidentified term.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "vimu/host/status/status_sinks.hpp"

#include "temp_dir.hpp"

namespace {

namespace daemon = vimu::host::daemon;
using nlohmann::json;

daemon::HostStatus one_node(bool fitted) {
  daemon::HostStatus status;
  status.time_ns = 1'766'000'000'000'000'000;
  daemon::NodeStatus node;
  node.node = 3;
  node.samples = 1200;
  node.lost = 2;
  node.corrupted = 5;
  node.clock_valid = false;
  node.drift_ppm = 0;
  node.drift_half_width_ppm = std::numeric_limits<double>::infinity();
  node.noise_fitted = fitted;
  node.noise[0].white = {true, 1.5e-4, 1.4e-4, 1.6e-4, "still"};
  node.noise[0].random_walk.high = 2e-5;  // a bound, not an estimate
  status.nodes.push_back(node);
  return status;
}

TEST(HostStatus, AStatusLineParsesAndSaysUnknownAsNull) {
  const daemon::HostStatus status = one_node(false);
  const json line = json::parse(vimu::host::status::node_status_json(status, status.nodes[0]));
  EXPECT_EQ(line["node"], 3);
  EXPECT_EQ(line["samples"], 1200);
  EXPECT_EQ(line["lost"], 2);
  EXPECT_EQ(line["corrupted"], 5);
  EXPECT_TRUE(line["drift_ppm"].is_null());  // the clock is not valid yet
  EXPECT_TRUE(line["drift_half_width_ppm"].is_null());
  EXPECT_TRUE(line["noise"].is_object() && line["noise"].empty());  // no fit yet: nothing, not zeros
}

TEST(HostStatus, AnUnidentifiedTermHasNoEstimateButKeepsItsBound) {
  const daemon::HostStatus status = one_node(true);
  const json noise = json::parse(vimu::host::status::node_status_json(status, status.nodes[0]))["noise"];
  ASSERT_TRUE(noise.is_object() && !noise.empty());
  const json& channel = noise[daemon::kChannelNames[0]];
  EXPECT_DOUBLE_EQ(channel["N"]["estimate"].get<double>(), 1.5e-4);
  EXPECT_EQ(channel["N"]["source"], "still");
  EXPECT_TRUE(channel["K"]["estimate"].is_null());
  EXPECT_FALSE(channel["K"]["identified"].get<bool>());
  EXPECT_DOUBLE_EQ(channel["K"]["high"].get<double>(), 2e-5);
  EXPECT_TRUE(channel["B"]["high"].is_null());  // no bound either
}

TEST(HostStatus, TheJsonLinesFileHoldsALinePerNodeAndEvent) {
  vimu::test::TempDir dir("vimu-host-status");
  daemon::HostStatus status = one_node(false);
  status.nodes.push_back(status.nodes[0]);
  status.nodes[1].node = 4;
  status.events.push_back({status.time_ns, 4, true, "lost>1", 2, 1});
  const std::string path = (dir.path / "status.jsonl").string();
  vimu::host::status::JsonLinesSink sink(path);
  sink.publish(status);
  sink.publish(status);
  sink.close();
  std::ifstream in(path);
  std::string text;
  int lines = 0, events = 0;
  while (std::getline(in, text)) {
    const json line = json::parse(text);
    ++lines;
    if (line.contains("event")) {
      ++events;
      EXPECT_EQ(line["event"], "alarm");
      EXPECT_EQ(line["alarm"], "lost>1");
    }
  }
  EXPECT_EQ(lines, 6);
  EXPECT_EQ(events, 2);
}

}  // namespace
