#include "common/file/atomic_write.h"

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <system_error>

#include "common/base/error.h"

namespace ca {

std::filesystem::path unique_temp_path(const std::filesystem::path& path) {
  static std::atomic<std::uint64_t> counter{0};
  std::random_device device;
  const std::uint64_t bits = (std::uint64_t(device()) << 32) ^ device() ^ counter.fetch_add(1);
  char suffix[64];
  std::snprintf(suffix, sizeof suffix, ".tmp.%ld.%016llx", static_cast<long>(::getpid()),
                static_cast<unsigned long long>(bits));
  std::filesystem::path temp = path;
  temp += suffix;
  return temp;
}

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp)>& write) {
  const std::filesystem::path temp = unique_temp_path(path);
  try {
    write(temp);
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec)
      throw InputError(path.string() +
                       ": cannot rename the finished file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw;
  }
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& body) {
  write_atomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) throw InputError(path.string() + ": cannot open for writing");
    body(out);
    out.flush();
    if (!out) throw InputError(path.string() + ": writing failed");
  });
}

}  // namespace ca
