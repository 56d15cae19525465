#include "common/base/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "common/base/error.h"

namespace ca {

int resolve_thread_count(int threads) {
  CA_CHECK_GE(threads, 0);
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t count, int threads, std::size_t chunk,
                  const std::function<void(std::size_t begin, std::size_t end)>& body) {
  CA_CHECK_GT(chunk, 0u);
  const std::size_t chunks = (count + chunk - 1) / chunk;
  const std::size_t workers =
      std::min(static_cast<std::size_t>(resolve_thread_count(threads)), chunks);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&] {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= count) return;
      try {
        body(begin, std::min(begin + chunk, count));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
    work();
  }  // joins
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace ca
