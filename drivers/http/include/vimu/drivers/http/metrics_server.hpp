#pragma once
// A Prometheus text-exposition endpoint (GET /metrics) on a background thread, serving the
// latest text given to it. Debian's cpp-httplib, kept out of other translation units (its
// system headers define macros that clash with Eigen's).
#include <memory>
#include <string>

namespace vimu::drivers::http {

class MetricsServer {
 public:
  // Binds address:port (port 0: any free port) and serves until destroyed. Throws
  // std::runtime_error naming address and port when it cannot bind. Returns once the server
  // accepts connections, so that destroying it at once ends it too. One thread, up to 32
  // workers while clients are connected.
  MetricsServer(const std::string& address, int port);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;
  // Copies `text` under a lock; the next GET /metrics returns it.
  void publish(std::string text);
  // The port bound (the one chosen when 0 was asked for).
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vimu::drivers::http
