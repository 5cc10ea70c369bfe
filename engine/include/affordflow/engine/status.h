// Status: the per-packet error channel of the engine (no exceptions on the hot path).
#pragma once

#include <string>
#include <utility>

namespace affordflow {

/// Result of a node operation. Ok, or an error with a human-readable message.
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message), true); }

  bool ok() const { return !error_; }
  const std::string& message() const { return message_; }

 private:
  Status(std::string message, bool error) : message_(std::move(message)), error_(error) {}
  std::string message_;
  bool error_ = false;
};

/// Thrown for broken invariants inside the engine (a bug, never bad user input).
class EngineBug : public std::exception {
 public:
  explicit EngineBug(std::string what) : what_(std::move(what)) {}
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};

}  // namespace affordflow
