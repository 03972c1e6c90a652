#include "metrics_server.hpp"

#include <httplib.h>

#include <mutex>
#include <stdexcept>
#include <thread>

namespace vimu::tools {

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::mutex mutex;
  std::string text = "# vimu host: no samples yet\n";
};

MetricsServer::MetricsServer(const std::string& address, int port) : impl_(std::make_unique<Impl>()) {
  Impl* impl = impl_.get();
  impl->server.Get("/metrics", [impl](const httplib::Request&, httplib::Response& response) {
    std::lock_guard<std::mutex> lock(impl->mutex);
    response.set_content(impl->text, "text/plain; version=0.0.4");
  });
  if (!impl->server.bind_to_port(address.c_str(), port)) {
    throw std::runtime_error("cannot serve metrics on " + address + ":" + std::to_string(port) +
                             " (in use, or not an address of this machine)");
  }
  impl->thread = std::thread([impl] { impl->server.listen_after_bind(); });
}

MetricsServer::~MetricsServer() {
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void MetricsServer::publish(std::string text) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->text = std::move(text);
}

}  // namespace vimu::tools
