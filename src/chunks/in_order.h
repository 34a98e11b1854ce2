// Parts coded on several threads, taken into the stream in their order: what the encoder of a
// whole mesh cut into regions (chunked_encoder.cpp) and the one fed part by part
// (quadzip::PartEncoder) share. Each coded part is handed in with ready(); the thread that
// finds no other taking parts takes every part next in line that is in, outside the lock, so
// that the taking overlaps the coding of later parts and no thread waits for another (after
// all the parts, the taking was 9 ms of one thread at 1M quads, the others idle).
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <utility>

namespace quadzip::chunks {

template <class Part>
class InOrder {
 public:
  // open: whether parts may be taken from the start; else from open() on (the chunked encoder
  // waits for its whole-mesh check, whose memory goes first).
  explicit InOrder(bool open = true) : open_(open) {}

  // Part `index` is coded. Then, unless another thread is taking parts (which takes this one
  // too) or the parts may not be taken yet, take(q, part) for every part q next in line that
  // is in, in order, without the lock; take returns false to stop for good (part q failed:
  // it and every later part stay untaken).
  template <class Take>
  void ready(uint32_t index, Part part, Take&& take) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (stopped_) return;  // (dropped: nothing after the failed part is needed)
    in_.emplace(index, std::move(part));
    take_next(lock, take);
  }

  // Parts may be taken from now on: those in now are taken here.
  template <class Take>
  void open(Take&& take) {
    std::unique_lock<std::mutex> lock(mutex_);
    open_ = true;
    take_next(lock, take);
  }

  // How many parts were taken: all of them once every ready() has returned, unless a take
  // stopped or the parts were never opened.
  uint32_t taken() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return next_;
  }
  bool stopped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stopped_;
  }

 private:
  template <class Take>
  void take_next(std::unique_lock<std::mutex>& lock, Take& take) {
    if (taking_ || !open_ || stopped_) return;
    taking_ = true;
    for (auto at = in_.find(next_); at != in_.end(); at = in_.find(next_)) {
      const uint32_t q = next_;
      Part part = std::move(at->second);
      in_.erase(at);
      lock.unlock();
      const bool go_on = take(q, part);
      lock.lock();
      if (!go_on) {
        stopped_ = true;
        in_.clear();
        break;
      }
      ++next_;
    }
    taking_ = false;
  }

  mutable std::mutex mutex_;
  std::map<uint32_t, Part> in_;  // coded, not yet taken
  uint32_t next_ = 0;            // the next part to take
  bool open_, taking_ = false, stopped_ = false;
};

}  // namespace quadzip::chunks
