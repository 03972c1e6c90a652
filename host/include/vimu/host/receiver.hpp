#pragma once
// The host side in one object, for VIO stacks and `vimu host`: frames in (with their
// receive times), verified samples out through a callback, each with the sensor's time
// (unwrapped, per epoch), the host receive time and the sensor time mapped onto the host
// clock, SI values and status flags. Counters per node say what was rejected and why.
//
//   vimu::host::Receiver receiver({}, [](const vimu::host::ImuSample& s) { ... });
//   receiver.push(frame, receive_time_ns);   // for every frame from the link
//
// Samples come out in order per node, with host times that increase. At start-up and after
// a sender restart a node's samples are held until its clock sees one sample arrive in real
// time (normally the next sample; after a backlog burst, its end; at most max_held_samples),
// so that a burst gets host times from its newest sample, not from its arrival.
#include <array>
#include <climits>
#include <cstdint>
#include <deque>
#include <functional>

#include <Eigen/Core>

#include "vimu/host/bus_decoder.hpp"
#include "vimu/host/clock/clock_aligner.hpp"

namespace vimu::host {

struct ImuSample {
  std::uint8_t node = 0;
  WireResolution resolution = WireResolution::Classic16;
  std::uint32_t counter = 0;         // as on the wire (classic: 8 bits)
  std::uint32_t epoch = 0;           // sender restarts before this sample
  std::int64_t sensor_time_ns = 0;   // the sensor clock, unwrapped (classic wraps every 2^32 us); restarts per epoch
  std::int64_t receive_time_ns = 0;  // host clock when the sample's last frame arrived
  std::int64_t host_time_ns = 0;     // sensor time on the host clock (offset and drift removed); increasing
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
  double temperature_degc = 0;
  std::uint8_t status = 0;  // protocol::kStatus* bits
};

class Receiver {
 public:
  struct Options {
    BusDecoder::Options bus;
    clock::ClockAligner::Options clock;
    std::size_t max_held_samples = 8192;  // per node while its clock settles
  };
  using Callback = std::function<void(const ImuSample&)>;

  /// A receiver for every node of one bus. `on_sample` is called from push() and finish(), on
  /// the caller's thread, once per verified sample; it may not call back into the receiver.
  /// Memory: fixed per node (decoder state, clock window) plus at most
  /// `options.max_held_samples` held samples per node. Throws only std::bad_alloc.
  Receiver(Options options, Callback on_sample);
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  /// One frame and the host time it arrived: CLOCK_REALTIME in ns, a kernel timestamp where the
  /// link has one. Returns the frame's verdict (a rejected frame is counted in decoder(), never
  /// fatal). Calls on_sample for every sample the frame completes or releases (zero or more).
  /// Cost: O(1) per frame, amortised; a clock update per completed sample.
  protocol::FrameVerdict push(const protocol::CanFrame& frame, std::int64_t receive_time_ns);
  /// End of stream: every partial sample is counted (incomplete or unverified) and every held
  /// sample comes out. Push no frame after it.
  void finish();

  /// Per node and encoding: every frame's verdict, lost and incomplete samples, restarts.
  const BusDecoder& decoder() const { return decoder_; }
  /// The node's sensor-to-host clock: offset, drift in ppm with its 95 % interval, whether it
  /// is valid yet. `node` below protocol::kMaxNodes.
  clock::ClockEstimate clock_estimate(std::uint8_t node) const;
  /// Samples given to on_sample so far, all nodes.
  std::uint64_t samples_delivered() const { return delivered_; }
  /// Samples of `node` (below protocol::kMaxNodes) waiting for its clock to settle.
  std::size_t samples_held(std::uint8_t node) const { return nodes_[node].held.size(); }

 private:
  struct NodeClock {
    clock::ClockAligner aligner;
    bool any = false;
    std::uint32_t epoch = 0;
    bool epoch_start = false;  // the next host time opens an epoch
    std::deque<ImuSample> held;
    std::int64_t last_host_ns = INT64_MIN;
    std::int64_t last_sensor_ns = 0;
    std::int64_t epoch_shift_ns = 0;  // keeps host times increasing when receive times went back across a restart
    std::uint64_t restart_steps = 0;
  };
  void deliver(const DecodedSample& sample);
  void flush(NodeClock& node);

  Options options_;
  Callback on_sample_;
  std::array<NodeClock, protocol::kMaxNodes> nodes_;
  BusDecoder decoder_;
  std::uint64_t delivered_ = 0;
};

}  // namespace vimu::host
