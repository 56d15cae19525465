// A small thread pool loop shared by the precompute (ray casting) and the CPU evaluator.
#pragma once

#include <cstddef>
#include <functional>

namespace ca {

// Calls body(begin, end) on chunks of [0, count) from `threads` std::threads (0: all
// hardware threads); chunks of `chunk` items are claimed in turn as threads get free. The
// body must write only to the items of its range: results then do not depend on the thread
// count. The first exception thrown by a body is rethrown here once all threads stopped.
void parallel_for(std::size_t count, int threads, std::size_t chunk,
                  const std::function<void(std::size_t begin, std::size_t end)>& body);

// Threads parallel_for uses for `threads` (0: hardware concurrency, at least 1).
int resolve_thread_count(int threads);

}  // namespace ca
