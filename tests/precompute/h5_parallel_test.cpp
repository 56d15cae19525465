// MPI test (own main): run as `mpirun -n 2 h5_parallel_mpi_test`. Every rank runs every
// test; collective steps come first, checks after, so a failed check cannot strand the
// other rank inside a collective call.
#include "precompute/h5_parallel.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/file/atomic_write.h"
#include "precompute/distribution.h"
#include "tests/temp_files.h"

namespace ca::h5 {
namespace {

namespace fs = std::filesystem;

int rank() { return rank_of(MPI_COMM_WORLD); }
int ranks() {
  int n = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}
void barrier() { MPI_Barrier(MPI_COMM_WORLD); }

// One directory shared by all ranks: rank 0 names it, the others learn the name.
class H5Parallel : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name;
    if (rank() == 0) {
      name = (fs::temp_directory_path() /
              ("ca_h5p_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                 .string();
      fs::remove_all(name);
      fs::create_directories(name);
    }
    int size = static_cast<int>(name.size());
    MPI_Bcast(&size, 1, MPI_INT, 0, MPI_COMM_WORLD);
    name.resize(static_cast<std::size_t>(size));
    MPI_Bcast(name.data(), size, MPI_CHAR, 0, MPI_COMM_WORLD);
    dir_ = name;
    barrier();
  }
  void TearDown() override {
    barrier();
    if (rank() == 0) fs::remove_all(dir_);
  }

  fs::path dir_;
};

// Rank r holds rows of global index [first, first + count): value = f(global index).
std::uint64_t value_at(hsize_t i) { return i * 7 + 1; }
hsize_t rows_of_rank(int r) { return r == 0 ? 1000 : 2345 + static_cast<hsize_t>(r); }

template <class T>
std::vector<T> local_block(hsize_t width) {
  hsize_t first = 0;
  for (int r = 0; r < rank(); ++r) first += rows_of_rank(r);
  std::vector<T> v;
  for (hsize_t i = first * width; i < (first + rows_of_rank(rank())) * width; ++i)
    v.push_back(static_cast<T>(value_at(i)));
  return v;
}

template <class T>
std::vector<T> concatenation(hsize_t width) {
  hsize_t total = 0;
  for (int r = 0; r < ranks(); ++r) total += rows_of_rank(r);
  std::vector<T> v;
  for (hsize_t i = 0; i < total * width; ++i) v.push_back(static_cast<T>(value_at(i)));
  return v;
}

// One temporary for every rank (AtomicFile's unique default differs between processes).
fs::path shared_temp(const fs::path& out) {
  return fs::path(broadcast(MPI_COMM_WORLD, rank() == 0 ? unique_temp_path(out).string() : ""));
}

TEST_F(H5Parallel, BlockLayoutIsExclusivePrefixSum) {
  const Block b = block_layout(MPI_COMM_WORLD, static_cast<hsize_t>(3 + 5 * rank()));
  hsize_t before = 0;
  hsize_t total = 0;
  for (int r = 0; r < ranks(); ++r) {
    if (r < rank()) before += static_cast<hsize_t>(3 + 5 * r);
    total += static_cast<hsize_t>(3 + 5 * r);
  }
  EXPECT_EQ(b.first, before);
  EXPECT_EQ(b.count, static_cast<hsize_t>(3 + 5 * rank()));
  EXPECT_EQ(b.total, total);
}

// Without a shared temporary every rank would create a different file (and hang): refused.
TEST_F(H5Parallel, AtomicFileNeedsASharedTemporary) {
  const fs::path out = dir_ / "no-temp.h5";
  EXPECT_THROW(AtomicFile(out, mpio_file_access(MPI_COMM_WORLD), rank() == 0), Error);
  barrier();
  EXPECT_TRUE(test::leftover_temps(out).empty());
}

TEST_F(H5Parallel, BlocksOfDifferentSizesConcatenateInRankOrder) {
  const fs::path out = dir_ / "blocks.h5";
  {
    AtomicFile writer(out, mpio_file_access(MPI_COMM_WORLD), rank() == 0, shared_temp(out));
    write_blocks(writer.file(), "terms/coefficients", local_block<std::uint64_t>(1),
                 MPI_COMM_WORLD);
    write_row_blocks(writer.file(), "geometry/vertices", local_block<double>(3), 3, MPI_COMM_WORLD);
    // One rank with nothing to contribute still takes part.
    const std::vector<float> some =
        rank() == 0 ? std::vector<float>{1.5f, 2.5f} : std::vector<float>{};
    write_blocks(writer.file(), "sparse", some, MPI_COMM_WORLD);
    writer.file().set_attribute("format_version", std::int32_t{1});
    writer.close();
    barrier();
    writer.commit();
  }
  barrier();
  EXPECT_TRUE(test::leftover_temps(out).empty());
  File f = File::open(out);
  EXPECT_EQ(f.read<std::uint64_t>("terms/coefficients"), concatenation<std::uint64_t>(1));
  EXPECT_EQ(f.read<double>("geometry/vertices"), concatenation<double>(3));
  EXPECT_EQ(f.open_dataset("geometry/vertices").row_width(), 3u);
  EXPECT_EQ(f.read<float>("sparse"), (std::vector<float>{1.5f, 2.5f}));
  EXPECT_EQ(f.attribute<std::int32_t>("format_version"), 1);
}

TEST_F(H5Parallel, CompressedBlocksWriteCollectively) {
  const fs::path out = dir_ / "compressed.h5";
  H5D_mpio_actual_io_mode_t mode = H5D_MPIO_NO_COLLECTIVE;
  hsize_t raw_bytes = 0;
  hsize_t stored_bytes = 0;
  bool compressed = false;
  {
    File f = File::create(out, mpio_file_access(MPI_COMM_WORLD));
    const std::vector<std::uint64_t> local = local_block<std::uint64_t>(1);
    const Block b = block_layout(MPI_COMM_WORLD, local.size());
    // 256-row chunks: rank 0's 1000 rows end inside a chunk that rank 1 also writes.
    Dataset d = f.create_dataset<std::uint64_t>("terms", {b.total},
                                                {.chunk_rows = 256, .deflate_level = 4});
    const PropertyList xfer = collective_transfer();
    d.write_rows(b.first, local, xfer);
    H5Pget_mpio_actual_io_mode(xfer.id(), &mode);
    raw_bytes = b.total * sizeof(std::uint64_t);
    stored_bytes = d.storage_bytes();
    compressed = d.is_compressed();
  }
  barrier();
  EXPECT_NE(mode, H5D_MPIO_NO_COLLECTIVE);
  EXPECT_TRUE(compressed);
  EXPECT_LT(stored_bytes, raw_bytes / 2);
  EXPECT_EQ(File::open(out).read<std::uint64_t>("terms"), concatenation<std::uint64_t>(1));
}

TEST_F(H5Parallel, ReplicatedStringsAndTextAreWrittenOnce) {
  const fs::path out = dir_ / "replicated.h5";
  const std::vector<std::string> names = {"jamb", "B\xc3\xa9ton", "glass"};
  const std::string report = R"({"patches": 1234, "ranks": 2})";
  {
    File f = File::create(out, mpio_file_access(MPI_COMM_WORLD));
    write_replicated_strings(f, "materials/names", names, MPI_COMM_WORLD);
    write_replicated_text(f, "report", report, MPI_COMM_WORLD);
    write_replicated(f, "materials/ids", std::vector<std::uint32_t>{4, 5, 6}, MPI_COMM_WORLD,
                     {.chunk_rows = 2, .deflate_level = 1});
  }
  barrier();
  File f = File::open(out);
  EXPECT_EQ(f.read_strings("materials/names"), names);
  EXPECT_EQ(f.read_text("report"), report);
  EXPECT_EQ(f.read<std::uint32_t>("materials/ids"), (std::vector<std::uint32_t>{4, 5, 6}));
}

TEST_F(H5Parallel, ReplicatedSizesThatDifferAreRefusedOnEveryRank) {
  const fs::path out = dir_ / "differ.h5";
  File f = File::create(out, mpio_file_access(MPI_COMM_WORLD));
  const std::vector<double> data(static_cast<std::size_t>(2 + rank()), 1.0);
  if (ranks() > 1) {
    EXPECT_THROW(write_replicated(f, "x", data, MPI_COMM_WORLD), Error);
  }
}

}  // namespace
}  // namespace ca::h5

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  int worst = 0;
  MPI_Allreduce(&result, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}
