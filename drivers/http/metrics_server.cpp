#include "vimu/drivers/http/metrics_server.hpp"

#include <httplib.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vimu::drivers::http {
namespace {
constexpr std::size_t kWorkers = 32;
}  // namespace

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> listen_returned{false};
  std::mutex mutex;
  std::string text = "# vimu host: no samples yet\n";
  int port = 0;
};

MetricsServer::MetricsServer(const std::string& address, int port) : impl_(std::make_unique<Impl>()) {
  Impl* impl = impl_.get();
  // Idle or slow clients must not hold /metrics: more workers than a scraper and a few stray
  // connections need, and each connection dropped after a second without a request.
  impl->server.new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  impl->server.set_keep_alive_timeout(1);
  // httplib's default adds SO_REUSEPORT: a second host would bind the same port and take half
  // of the scrapes. SO_REUSEADDR alone still lets a restarted host bind past TIME_WAIT.
  impl->server.set_socket_options([](int socket) {
    const int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl->server.set_read_timeout(1, 0);
  impl->server.set_write_timeout(1, 0);
  impl->server.Get("/metrics", [impl](const httplib::Request&, httplib::Response& response) {
    std::lock_guard<std::mutex> lock(impl->mutex);
    response.set_content(impl->text, "text/plain; version=0.0.4");
  });
  const bool bound = port == 0 ? (impl->port = impl->server.bind_to_any_port(address)) > 0 : impl->server.bind_to_port(address, port);
  if (!bound) {
    throw std::runtime_error("cannot serve metrics on " + address + ":" + std::to_string(port) +
                             " (in use, or not an address of this machine)");
  }
  if (port != 0) impl->port = port;
  impl->thread = std::thread([impl] {
    impl->server.listen_after_bind();
    impl->listen_returned = true;
  });
  // httplib's stop() does nothing until the listening loop has started: a server destroyed
  // before that would be joined forever.
  while (!impl->server.is_running() && !impl->listen_returned) std::this_thread::yield();
}

MetricsServer::~MetricsServer() {
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void MetricsServer::publish(std::string text) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->text = std::move(text);
}

int MetricsServer::port() const { return impl_->port; }

}  // namespace vimu::drivers::http
