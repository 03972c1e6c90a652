// The Prometheus endpoint: serves what was published, and ends when destroyed at any moment.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "vimu/drivers/http/metrics_server.hpp"

namespace {

using vimu::drivers::http::MetricsServer;

// One HTTP/1.0 GET over a plain socket: the whole response, headers included.
std::string http_get(int port, const char* path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
    const std::string request = std::string("GET ") + path + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
      char buffer[4096];
      for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) response.append(buffer, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  return response;
}

TEST(MetricsServer, ServesTheLatestPublishedText) {
  MetricsServer server("127.0.0.1", 0);
  ASSERT_GT(server.port(), 0);
  EXPECT_NE(http_get(server.port(), "/metrics").find("no samples yet"), std::string::npos);
  server.publish("vimu_samples_total 7\n");
  const std::string response = http_get(server.port(), "/metrics");
  EXPECT_NE(response.find("200 OK"), std::string::npos) << response;
  EXPECT_NE(response.find("text/plain; version=0.0.4"), std::string::npos) << response;
  EXPECT_NE(response.find("\r\n\r\nvimu_samples_total 7\n"), std::string::npos) << response;
  EXPECT_NE(http_get(server.port(), "/other").find("404"), std::string::npos);
}

TEST(MetricsServer, APortInUseIsRefusedByName) {
  MetricsServer first("127.0.0.1", 0);
  try {
    MetricsServer second("127.0.0.1", first.port());
    FAIL() << "a second server bound port " << first.port();
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << error.what();
  }
}

// A host whose input ends at once destroys its server straight after making it. Done in a
// child process: a server that never ends would otherwise hang the test program.
TEST(MetricsServer, ADestroyedServerEndsEvenBeforeItsThreadRan) {
  constexpr int kServers = 200;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    for (int i = 0; i < kServers; ++i) MetricsServer server("127.0.0.1", 0);
    ::_exit(0);
  }
  int status = 0;
  pid_t ended = 0;
  // Generous: 200 servers end in well under a second even on a loaded machine.
  for (int waited_ms = 0; waited_ms < 120000 && (ended = ::waitpid(child, &status, WNOHANG)) == 0; waited_ms += 10) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (ended == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
    FAIL() << "a server destroyed right after it was made never ended (httplib's stop() before listen)";
  }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

}  // namespace
