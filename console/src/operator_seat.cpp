#include "operator_seat.h"

namespace cellplan::console {

bool OperatorSeat::take(const std::string& session) {
  std::lock_guard lock(mutex_);
  if (session.empty()) return false;
  if (holder_ != session && !freeLocked()) return false;
  holder_ = session, last_seen_ = Clock::now();
  return true;
}

void OperatorSeat::leave(const std::string& session) {
  std::lock_guard lock(mutex_);
  if (holder_ == session) holder_.clear();
}

bool OperatorSeat::holds(const std::string& session) {
  std::lock_guard lock(mutex_);
  if (session.empty() || holder_ != session || freeLocked()) return false;
  last_seen_ = Clock::now();
  return true;
}

bool OperatorSeat::held() {
  std::lock_guard lock(mutex_);
  return !freeLocked();
}

}  // namespace cellplan::console
