#include "metrics_server.hpp"

#include <httplib.h>

#include <mutex>
#include <stdexcept>
#include <thread>

namespace vimu::tools {
namespace {
constexpr std::size_t kWorkers = 32;
}  // namespace

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::mutex mutex;
  std::string text = "# vimu host: no samples yet\n";
};

MetricsServer::MetricsServer(const std::string& address, int port) : impl_(std::make_unique<Impl>()) {
  Impl* impl = impl_.get();
  // Idle or slow clients must not hold /metrics: more workers than a scraper and a few stray
  // connections need, and each connection dropped after a second without a request.
  impl->server.new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  impl->server.set_keep_alive_timeout(1);
  impl->server.set_read_timeout(1, 0);
  impl->server.set_write_timeout(1, 0);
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
