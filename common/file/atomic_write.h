// Writing an output file so that a failure leaves no partial file: the content goes to a
// temporary name in the same folder, which is renamed into place once complete. The
// temporary name is unique to the process and the call, so concurrent runs writing the same
// output never share one (the last rename wins, each file whole).
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>

namespace ca {

// "DIR/NAME.tmp.PID.RANDOM" beside `path`: unique per process (pid) and per call (random bits
// and a counter). Same folder, so the rename onto `path` is atomic on POSIX.
std::filesystem::path unique_temp_path(const std::filesystem::path& path);

// Calls write(temp) with a unique temporary beside `path`, then renames it onto `path`. If
// `write` throws or the rename fails, the temporary is removed; the rename failure is an
// InputError naming `path`.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp)>& write);

// The same for text or bytes written to a stream. InputError naming `path` when it cannot be
// opened or written.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& body);

}  // namespace ca
