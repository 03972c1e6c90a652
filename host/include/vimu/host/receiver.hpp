#pragma once
// The host side in one object, for VIO stacks and `vimu host`: frames in (with their
// receive times), verified samples out through a callback, each with the sensor's time
// (unwrapped), the host receive time and the sensor time mapped onto the host clock, SI
// values and status flags. Counters per node say what was rejected and why (BusDecoder).
//
//   vimu::host::Receiver receiver({}, [](const vimu::host::ImuSample& s) { ... });
//   receiver.push(frame, receive_time_ns);   // for every frame from the link
#include <array>
#include <cstdint>
#include <climits>
#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "vimu/host/bus_decoder.hpp"
#include "vimu/host/clock/clock_aligner.hpp"

namespace vimu::host {

struct ImuSample {
  std::uint8_t node = 0;
  WireResolution resolution = WireResolution::Classic16;
  std::uint32_t counter = 0;           // as on the wire (classic: 8 bits)
  std::int64_t sensor_time_ns = 0;     // the sensor clock, unwrapped (classic wraps every 2^32 us)
  std::int64_t receive_time_ns = 0;    // host clock when the sample's last frame arrived
  std::int64_t host_time_ns = 0;       // sensor time on the host clock (offset and drift removed); increasing
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
  double temperature_degc = 0;
  std::uint8_t status = 0;             // protocol::kStatus* bits
};

class Receiver {
 public:
  struct Options {
    BusDecoder::Options bus;
    std::int64_t clock_window_ns = 1'000'000'000;  // minimum-delay window of the clock fit
  };
  using Callback = std::function<void(const ImuSample&)>;

  Receiver(Options options, Callback on_sample);
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  // One frame and the host time it arrived (CLOCK_REALTIME ns; a kernel timestamp if known).
  protocol::FrameVerdict push(const protocol::CanFrame& frame, std::int64_t receive_time_ns);
  void finish();  // end of stream

  const BusDecoder& decoder() const { return decoder_; }
  clock::ClockEstimate clock_estimate(std::uint8_t node) const { return clocks_[node].estimate(); }
  std::uint64_t samples_delivered() const { return delivered_; }

 private:
  void deliver(const DecodedSample& sample);

  Callback on_sample_;
  BusDecoder decoder_;
  std::array<clock::MicrosecondUnwrapper, protocol::kMaxNodes> unwrappers_{};
  std::array<clock::ClockAligner, protocol::kMaxNodes> clocks_;
  static constexpr std::int64_t kNoTime = INT64_MIN;
  std::array<std::int64_t, protocol::kMaxNodes> last_host_time_ns_{};
  std::array<std::int64_t, protocol::kMaxNodes> last_sensor_time_ns_{};
  std::int64_t receive_time_ns_ = 0;
  std::uint64_t delivered_ = 0;
};

}  // namespace vimu::host
