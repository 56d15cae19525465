#include "common/file/atomic_write.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/base/error.h"
#include "tests/temp_files.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

class AtomicWriteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ca-atomic-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string read(const fs::path& p) const {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  fs::path dir_;
};

// The file is whole: `size` copies of one of the writers' letters.
void expect_whole(const std::string& text, std::size_t size, const std::string& letters) {
  ASSERT_EQ(text.size(), size);
  ASSERT_NE(letters.find(text[0]), std::string::npos) << text[0];
  EXPECT_EQ(text.find_first_not_of(text[0]), std::string::npos) << "two writers' bytes mixed";
}

TEST_F(AtomicWriteTest, TemporaryNamesAreUniqueAndBesideTheOutput) {
  const fs::path out = dir_ / "p.csv";
  std::set<fs::path> seen;
  for (int i = 0; i < 1000; ++i) {
    const fs::path t = unique_temp_path(out);
    EXPECT_EQ(t.parent_path(), dir_);
    EXPECT_EQ(t.filename().string().rfind("p.csv.tmp." + std::to_string(::getpid()) + ".", 0), 0u)
        << t;
    EXPECT_TRUE(seen.insert(t).second) << "repeated " << t;
  }
}

TEST_F(AtomicWriteTest, FailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path out = dir_ / "v.json";
  write_file_atomically(out, [](std::ostream& o) { o << "old"; });
  EXPECT_THROW(write_file_atomically(out,
                                     [](std::ostream& o) {
                                       o << "half of the new";
                                       throw InputError("stopped");
                                     }),
               InputError);
  EXPECT_EQ(read(out), "old");
  EXPECT_TRUE(test::leftover_temps(out).empty());
}

TEST_F(AtomicWriteTest, TwoConcurrentThreadsEachLeaveAWholeFile) {
  const fs::path out = dir_ / "p.csv";
  for (const std::size_t size : {std::size_t(1), std::size_t(4096), std::size_t(1) << 18}) {
    auto writer = [&](char letter) {
      for (int i = 0; i < 40; ++i)
        write_file_atomically(out, [&](std::ostream& o) { o << std::string(size, letter); });
    };
    std::thread a(writer, 'a'), b(writer, 'b');
    a.join();
    b.join();
    expect_whole(read(out), size, "ab");
    EXPECT_TRUE(test::leftover_temps(out).empty());
  }
}

TEST_F(AtomicWriteTest, TwoConcurrentProcessesEachLeaveAWholeFile) {
  const fs::path out = dir_ / "room.h5";
  const std::size_t size = 100000;
  auto write_many = [&](char letter) {
    for (int i = 0; i < 50; ++i)
      write_file_atomically(out, [&](std::ostream& o) { o << std::string(size, letter); });
  };
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      write_many('c');
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  write_many('p');
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child's writes failed";
  expect_whole(read(out), size, "cp");
  EXPECT_TRUE(test::leftover_temps(out).empty());
}

}  // namespace
}  // namespace ca
