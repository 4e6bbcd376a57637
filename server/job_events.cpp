#include "job_events.h"

namespace unfold::server {

void JobEvents::publish(const JobStatus&) {
  {
    std::lock_guard lock(mutex_);
    ++sequence_;
  }
  changed_.notify_all();
}

void JobEvents::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool JobEvents::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::uint64_t JobEvents::sequence() const {
  std::lock_guard lock(mutex_);
  return sequence_;
}

std::uint64_t JobEvents::wait(std::uint64_t seen, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return closed_ || sequence_ != seen; });
  return sequence_;
}

}  // namespace unfold::server
