#pragma once
// Stream integrity beyond the CRC: per node and encoding, an explicit state machine (after
// AUTOSAR E2E's) that judges every event of the assembler (protocol/*_assembler) against the
// stream it belongs to. A frame is not believed because its CRC passes: an 8-bit CRC passes
// 1 in 256 random corruptions (docs/host.md, "What a CRC catches").
//
// A *chain* is a run of samples each of which follows the previous: the counter advanced by
// n >= 1 and the sensor time by n sample periods (within a tolerance). The guard delivers
// the samples of its main chain at once. A sample that does not follow starts (or extends)
// a candidate chain, held back: if the main chain goes on, the candidate was a reordered or
// implausible frame; if the candidate reaches confirm_samples first, the sender restarted
// (time went back, or a new INFO came with it: a new epoch) or jumped (a resync), and the
// held samples are delivered. At start-up the first chain is confirmed the same way. So a
// restart keeps every sample, a lone corrupted frame never moves the stream, and sensor
// times of delivered samples always increase within an epoch.
//
// Checks per sample: counter and sensor time against the chain (both encodings); the
// temperature within a device's range; saturation flags only with a value at full scale;
// and, while the node's link shows CRC failures (so that chance passes are possible), value
// steps against the last delivered sample (a step of more than value_step_factor typical
// steps is held as a suspect: the next sample says whether it was a level change or a
// corruption). INFO: a changed INFO is adopted only when repeated or with a restart.
#include <array>
#include <cstdint>
#include <functional>

#include "vimu/protocol/counters.hpp"
#include "vimu/protocol/frame_check.hpp"
#include "vimu/protocol/sample.hpp"
#include "vimu/protocol/stream_event.hpp"

namespace vimu::host::stream {

struct GuardOptions {
  std::uint8_t confirm_samples = 3;                 // consistent samples that make a new chain believed (<= kMaxChain)
  std::uint32_t time_tolerance_permille = 20;       // sensor-time tolerance per comparison, of the sample period
  double rate_tolerance_ppm = 100;                  // ... plus this much of the elapsed sensor time
  double value_step_factor = 8;                     // a step above this many mean steps is suspect ...
  std::uint64_t corruption_memory_frames = 100000;  // ... within this many frames after a CRC failure
  bool value_checks_on_fd = false;                  // CRC-32C passes a random corruption with probability 2^-32
  std::uint16_t fallback_rate_hz = 0;               // sample rate before an INFO (0: learned from the samples)
};

struct AcceptedSample {
  protocol::SampleRecord raw;       // as on the wire (classic: sensor_time_ns wraps every 2^32 us)
  std::int64_t sensor_time_ns = 0;  // unwrapped; increasing within an epoch
  std::int64_t receive_time_ns = 0;
  std::uint32_t epoch = 0;  // restarts of the sender before this sample
};

enum class GuardState : std::uint8_t {
  Searching,   // no stream yet: a candidate chain grows until confirm_samples agree
  Locked,      // following the main chain
  Confirming,  // following the main chain while a candidate chain gathers evidence
};
const char* guard_state_name(GuardState state);

// Why a frame was called implausible (counts per reason; their sum is the Implausible verdict).
enum class ImplausibleReason : std::uint8_t { Sequence, Time, Values, Flags, Temperature, Info };
inline constexpr std::size_t kImplausibleReasonCount = 6;
const char* implausible_reason_name(ImplausibleReason reason);

class StreamGuard {
 public:
  static constexpr std::size_t kMaxChain = 8;
  static constexpr std::size_t kMaxFragments = 8;
  using Output = std::function<void(const AcceptedSample&)>;

  StreamGuard(protocol::FrameFormat format, GuardOptions options, Output output);

  void push(const protocol::StreamEvent& event, std::int64_t receive_time_ns);
  // A frame rejected by the frame checks (CRC, length, layout, repeat): counted with the rest.
  void reject_frame(protocol::FrameVerdict verdict);
  void finish();  // end of stream: decide what is held

  GuardState state() const { return state_; }
  const protocol::ReceiverCounters& counters() const { return counters_; }
  const std::array<std::uint64_t, kImplausibleReasonCount>& implausible_reasons() const { return reasons_; }
  const protocol::DeviceInfo* info() const { return info_.adopted_valid ? &info_.adopted : nullptr; }
  std::uint32_t epoch() const { return epoch_; }
  std::int64_t period_ns() const;  // the sample period in use (0: unknown yet)
  bool value_checks_active() const;

 private:
  struct Point {
    std::uint32_t counter = 0;
    std::uint64_t wire_time_ns = 0;
    std::int64_t time_ns = 0;  // unwrapped
  };
  struct Held {
    AcceptedSample sample;
    Point point;
    std::uint64_t steps = 0;  // counter steps from the sample before it in its chain
  };
  struct Chain {
    std::array<Held, kMaxChain> items{};
    std::size_t size = 0;
    const Held& back() const { return items[size - 1]; }
  };
  struct Fragment {
    std::uint32_t counter = 0;
    std::uint8_t frames = 0;
  };
  struct Info {
    bool adopted_valid = false;
    protocol::DeviceInfo adopted{};
    protocol::DeviceInfo building{};
    std::uint8_t building_pages = 0;
    bool has_proposal = false;
    protocol::DeviceInfo proposal{};
    std::uint8_t proposal_pages = 0;
    std::uint64_t proposal_frames = 0;
  };

  // How far `counter` / `wire_time` follow `from` (false: they do not).
  bool follows(const Point& from, std::uint32_t counter, std::uint64_t wire_time_ns, std::uint64_t& steps, std::int64_t& time_ns) const;
  std::int64_t tolerance_ns(std::uint64_t steps, std::int64_t period) const;
  bool basic_checks(const protocol::StreamEvent& event);
  bool value_check(const protocol::SampleRecord& from, const protocol::SampleRecord& to, std::uint8_t& bad_kinds) const;
  void on_sample(const protocol::StreamEvent& event, std::int64_t receive_time_ns);
  void on_info(const protocol::StreamEvent& event);
  void on_fragment(const protocol::StreamEvent& event);
  void follow_main(const Held& held, std::uint64_t steps);
  void deliver(const Held& held, std::uint64_t steps);
  void promote_candidate();
  void discard_candidate();
  void reject_suspect();
  void resolve_fragments(std::uint32_t from_counter, std::uint64_t steps);
  void count_implausible(ImplausibleReason reason, std::uint64_t frames);
  void adopt_proposal();
  std::uint64_t counter_modulus() const;

  protocol::FrameFormat format_;
  GuardOptions options_;
  Output output_;
  GuardState state_ = GuardState::Searching;
  protocol::ReceiverCounters counters_{};
  std::array<std::uint64_t, kImplausibleReasonCount> reasons_{};

  bool have_main_ = false;
  Point main_{};  // the last delivered sample
  protocol::SampleRecord main_raw_{};
  Point epoch_first_{};
  std::uint64_t epoch_steps_ = 0;  // counter steps from epoch_first_ to main_
  std::uint32_t epoch_ = 0;
  Chain candidate_{};
  std::int64_t learned_period_ns_ = 0;  // from the first samples when no rate is known
  bool have_suspect_ = false;
  Held suspect_{};
  std::uint64_t suspect_steps_ = 0;
  std::uint8_t suspect_bad_kinds_ = 0;
  std::array<Fragment, kMaxFragments> fragments_{};
  std::size_t fragment_count_ = 0;
  std::array<double, 6> mean_step_q31_{};  // running mean |step| per axis (value checks)
  std::uint64_t steps_seen_ = 0;
  std::uint64_t frames_since_crc_failure_ = UINT64_MAX;
  Info info_{};
};

}  // namespace vimu::host::stream
