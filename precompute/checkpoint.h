// Stage results kept on disk, so that a run killed at its time limit resumes where it stopped
// (docs/distributed.md, "Checkpoints"). A checkpoint is a folder: checkpoint.json names the
// inputs (the scene files' hash and the settings) and their digest; each block file holds
// the results of a contiguous range of receivers for one stage (direct light, form-factor
// rows, each bounce of the symbolic exchange), with the digest, the range and a checksum. Blocks
// are written atomically (common/file/atomic_write.h) the moment they are complete, so a SIGKILL
// loses at most the blocks being computed; a block that does not match (damaged, other inputs,
// other range) is computed again. Block files are host-endian: a checkpoint is resumed on the
// machine type that wrote it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "precompute/direct_light.h"
#include "precompute/form_factors.h"
#include "precompute/symbolic_exchange.h"

namespace ca {

// What a block read found.
enum class BlockState { Loaded, Missing, Damaged };

class Checkpoint {
 public:
  // No checkpoint: nothing is loaded, saves do nothing.
  Checkpoint() = default;

  // Opens DIR (created if missing) for results that depend on `inputs` only. With
  // `check_marker` (one process per run: rank 0), DIR/checkpoint.json is written if absent
  // and compared if present: a checkpoint of other inputs is an InputError naming DIR and
  // what differs. Other ranks open after rank 0 did (blocks carry the digest anyway).
  // A block holds `block_receivers` receivers (ranges aligned to its multiples, so that runs
  // on other rank counts share most blocks).
  static Checkpoint open(const std::filesystem::path& dir, const nlohmann::json& inputs,
                         bool check_marker, std::size_t block_receivers = kDefaultBlock);
  static constexpr std::size_t kDefaultBlock = 128;

  bool enabled() const { return !dir_.empty(); }
  const std::filesystem::path& dir() const { return dir_; }
  const std::string& digest() const { return digest_; }
  std::size_t block_receivers() const { return block_; }

  // The file of the results of receivers [first, end) of `stage` (e.g. "direct-patches").
  std::filesystem::path block_path(const std::string& stage, std::size_t first,
                                   std::size_t end) const;

  // Reads a block into *out (end - first results). Thread-safe (blocks are separate files).
  BlockState load(const std::string& stage, std::size_t first, std::size_t end,
                  std::vector<ReceiverDirectLight>* out) const;
  BlockState load(const std::string& stage, std::size_t first, std::size_t end,
                  std::vector<FormFactorRow>* out) const;
  // A bounce of the exchange: the sums of patches [first, end) and of `sensors` sensors.
  BlockState load(const std::string& stage, std::size_t first, std::size_t end, std::size_t sensors,
                  ExchangeBounce* out) const;
  // Writes a block atomically. Thread-safe. InputError naming the file when it cannot.
  void save(const std::string& stage, std::size_t first,
            const std::vector<ReceiverDirectLight>& results) const;
  void save(const std::string& stage, std::size_t first,
            const std::vector<FormFactorRow>& results) const;
  void save(const std::string& stage, std::size_t first, const ExchangeBounce& bounce) const;

  // Removes checkpoint.json, every block file and leftover temporary, then DIR if empty: the
  // output file is complete and the checkpoint has served.
  void remove() const;

 private:
  Checkpoint(std::filesystem::path dir, std::string digest, std::size_t block);
  BlockState load_bytes(const std::string& stage, std::size_t first, std::size_t end,
                        std::string* payload) const;
  void save_bytes(const std::string& stage, std::size_t first, std::size_t end,
                  const std::string& payload) const;

  std::filesystem::path dir_;
  std::string digest_;
  std::size_t block_ = kDefaultBlock;
};

// A 64-bit FNV-1a digest of `text`, as 16 hex digits.
std::string digest_hex(const std::string& text);

}  // namespace ca
