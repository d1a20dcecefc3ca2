#pragma once
// One operator at a time holds the controls (perceive, plan, execute); everyone else watches.
// A holder whose page has not been heard from for `timeout` (the tab was closed) loses the seat,
// so a closed browser cannot lock the cell.
#include <chrono>
#include <mutex>
#include <string>

namespace cellplan::console {

class OperatorSeat {
 public:
  using Clock = std::chrono::steady_clock;
  explicit OperatorSeat(Clock::duration timeout = std::chrono::seconds(10)) : timeout_(timeout) {}

  // Takes the seat when it is free (or already this session's). False when another holds it.
  bool take(const std::string& session);
  void leave(const std::string& session);
  // Whether this session holds the seat; hearing from the holder keeps it held.
  bool holds(const std::string& session);
  bool held();

 private:
  bool freeLocked() const { return holder_.empty() || Clock::now() - last_seen_ > timeout_; }
  std::mutex mutex_;
  Clock::duration timeout_;
  std::string holder_;
  Clock::time_point last_seen_;
};

}  // namespace cellplan::console
