#include "vimu/drivers/gpio/gpiod_lines.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vimu::drivers::gpio {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what + ": " + std::strerror(errno)); }

gpiod_chip* chip_of(void* chip) { return static_cast<gpiod_chip*>(chip); }

#if VIMU_LIBGPIOD_V2

// One requested line (2.x: a line request holding one offset).
gpiod_line_request* request_line(gpiod_chip* chip, unsigned offset, const std::string& consumer, bool output,
                                 const std::string& chip_name) {
  gpiod_line_settings* settings = gpiod_line_settings_new();
  gpiod_line_config* line_config = gpiod_line_config_new();
  gpiod_request_config* request_config = gpiod_request_config_new();
  gpiod_line_request* request = nullptr;
  if (settings != nullptr && line_config != nullptr && request_config != nullptr) {
    if (output) {
      gpiod_line_settings_set_direction(settings, GPIOD_LINE_DIRECTION_OUTPUT);
      gpiod_line_settings_set_output_value(settings, GPIOD_LINE_VALUE_INACTIVE);
    } else {
      gpiod_line_settings_set_direction(settings, GPIOD_LINE_DIRECTION_INPUT);
      gpiod_line_settings_set_edge_detection(settings, GPIOD_LINE_EDGE_RISING);
    }
    const unsigned int offsets[1] = {offset};
    gpiod_request_config_set_consumer(request_config, consumer.c_str());
    if (gpiod_line_config_add_line_settings(line_config, offsets, 1, settings) == 0) {
      request = gpiod_chip_request_lines(chip, request_config, line_config);
    }
  }
  const int error = errno;
  gpiod_request_config_free(request_config);
  gpiod_line_config_free(line_config);
  gpiod_line_settings_free(settings);
  errno = error;
  if (request == nullptr) fail("cannot request line " + std::to_string(offset) + " of " + chip_name);
  return request;
}

class Output final : public OutputLine {
 public:
  Output(gpiod_line_request* request, unsigned offset) : request_(request), offset_(offset) {}
  ~Output() override { gpiod_line_request_release(request_); }
  void set(bool active) override {
    gpiod_line_request_set_value(request_, offset_, active ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE);
  }

 private:
  gpiod_line_request* request_;
  unsigned offset_;
};

class Input final : public InputLine {
 public:
  explicit Input(gpiod_line_request* request) : request_(request), buffer_(gpiod_edge_event_buffer_new(16)) {
    if (buffer_ == nullptr) fail("cannot allocate a GPIO edge-event buffer");
  }
  ~Input() override {
    gpiod_edge_event_buffer_free(buffer_);
    gpiod_line_request_release(request_);
  }
  std::size_t read_pending(EdgeEvent* out, std::size_t capacity) override {
    std::size_t count = 0;
    while (count < capacity && gpiod_line_request_wait_edge_events(request_, 0) == 1) {
      const int read = gpiod_line_request_read_edge_events(request_, buffer_, 16);
      for (int i = 0; i < read && count < capacity; ++i) {
        gpiod_edge_event* event = gpiod_edge_event_buffer_get_event(buffer_, static_cast<unsigned long>(i));
        out[count++] = {static_cast<std::int64_t>(gpiod_edge_event_get_timestamp_ns(event)),
                        gpiod_edge_event_get_event_type(event) == GPIOD_EDGE_EVENT_RISING_EDGE};
      }
      if (read <= 0) break;
    }
    return count;
  }

 private:
  gpiod_line_request* request_;
  gpiod_edge_event_buffer* buffer_;
};

#else  // libgpiod 1.x

gpiod_line* get_line(gpiod_chip* chip, unsigned offset, const std::string& chip_name) {
  gpiod_line* line = gpiod_chip_get_line(chip, offset);
  if (line == nullptr) fail("no line " + std::to_string(offset) + " on " + chip_name);
  return line;
}

class Output final : public OutputLine {
 public:
  explicit Output(gpiod_line* line) : line_(line) {}
  ~Output() override { gpiod_line_release(line_); }
  void set(bool active) override { gpiod_line_set_value(line_, active ? 1 : 0); }

 private:
  gpiod_line* line_;
};

class Input final : public InputLine {
 public:
  explicit Input(gpiod_line* line) : line_(line) {}
  ~Input() override { gpiod_line_release(line_); }
  std::size_t read_pending(EdgeEvent* out, std::size_t capacity) override {
    std::size_t count = 0;
    const timespec no_wait{0, 0};
    while (count < capacity && gpiod_line_event_wait(line_, &no_wait) == 1) {
      gpiod_line_event event{};
      if (gpiod_line_event_read(line_, &event) != 0) break;
      out[count++] = {static_cast<std::int64_t>(event.ts.tv_sec) * 1000000000 + event.ts.tv_nsec,
                      event.event_type == GPIOD_LINE_EVENT_RISING_EDGE};
    }
    return count;
  }

 private:
  gpiod_line* line_;
};

#endif

}  // namespace

const char* libgpiod_api() { return VIMU_LIBGPIOD_V2 ? "2.x" : "1.x"; }

GpiodChip::GpiodChip(const std::string& chip) : name_(chip) {
#if VIMU_LIBGPIOD_V2
  const std::string path = chip.find('/') == std::string::npos ? "/dev/" + chip : chip;
  chip_ = gpiod_chip_open(path.c_str());
#else
  chip_ = gpiod_chip_open_lookup(chip.c_str());
#endif
  if (chip_ == nullptr) {
    if (errno == 0) errno = ENOENT;
    fail("cannot open GPIO chip '" + chip + "' (no gpiochip? this machine's kernel has no GPIO simulator)");
  }
}

GpiodChip::~GpiodChip() {
  if (chip_ != nullptr) gpiod_chip_close(chip_of(chip_));
}

std::unique_ptr<OutputLine> GpiodChip::request_output(unsigned offset, const std::string& consumer) {
#if VIMU_LIBGPIOD_V2
  return std::make_unique<Output>(request_line(chip_of(chip_), offset, consumer, true, name_), offset);
#else
  gpiod_line* line = get_line(chip_of(chip_), offset, name_);
  if (gpiod_line_request_output(line, consumer.c_str(), 0) != 0) {
    fail("cannot request line " + std::to_string(offset) + " of " + name_ + " as output");
  }
  return std::make_unique<Output>(line);
#endif
}

std::unique_ptr<InputLine> GpiodChip::request_rising_edges(unsigned offset, const std::string& consumer) {
#if VIMU_LIBGPIOD_V2
  return std::make_unique<Input>(request_line(chip_of(chip_), offset, consumer, false, name_));
#else
  gpiod_line* line = get_line(chip_of(chip_), offset, name_);
  if (gpiod_line_request_rising_edge_events(line, consumer.c_str()) != 0) {
    fail("cannot request rising edges on line " + std::to_string(offset) + " of " + name_);
  }
  return std::make_unique<Input>(line);
#endif
}

}  // namespace vimu::drivers::gpio
