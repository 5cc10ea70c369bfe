// Node types used only by the engine tests, and a recorder the tests read back.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "affordflow/engine/port_type_names.h"

namespace affordflow::test {

struct TestInt {
  int64_t value = 0;
};

struct Received {
  int64_t value;
  int64_t timestamp_ns;
  uint64_t sequence;
};

/// What every test_sink saw, by node name.
class Recorder {
 public:
  static Recorder& instance();
  void clear();
  void add(const std::string& sink, Received r);
  std::vector<Received> get(const std::string& sink);
  /// Highest number of packets that were queued-but-unconsumed between two nodes (set by tests).
  std::atomic<int64_t> produced{0}, consumed{0}, max_in_flight{0};
  /// Set by a test once its progress callback saw test_progress's report (the node waits for it).
  std::atomic<bool> progress_seen{false};

 private:
  std::mutex mu_;
  std::map<std::string, std::vector<Received>> data_;
};

}  // namespace affordflow::test

namespace affordflow {
AFFORDFLOW_PORT_TYPE_NAME(test::TestInt, "TestInt");
}  // namespace affordflow
