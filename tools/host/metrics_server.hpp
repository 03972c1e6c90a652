#pragma once
// A Prometheus text-exposition endpoint (GET /metrics) on a background thread, serving
// the latest text given to it. Debian's cpp-httplib, kept out of other translation units
// (its system headers define macros that clash with Eigen's).
#include <memory>
#include <string>

namespace vimu::tools {

class MetricsServer {
 public:
  // Binds address:port at once (throws naming them when it cannot) and serves until destroyed.
  MetricsServer(const std::string& address, int port);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;
  void publish(std::string text);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vimu::tools
