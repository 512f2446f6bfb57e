// Incremental BDM for search: extends a prefix one symbol at a time.
//
// BdmPrefix is a 32-byte trivially copyable value describing one prefix; a
// search keeps one per node. IncrementalBdm (one per search) turns a prefix
// and a symbol into the child prefix in O(1) amortized time without
// allocating: completed blocks are kept in a shared append-only chain
// (24 bytes per completed block, shared by all prefixes that extend it, in
// ChunkPool blocks: growing never copies), and counting a block's earlier
// copies walks that chain (at most length / block entries).
//
// For every prefix it reports
//  * Cost(): the BDM of the prefix itself (the paper's COPS node cost), and
//  * LowerBound(): a value <= the BDM of every extension of the prefix
//    (completed blocks only ever gain terms and counts), optionally sharpened
//    by the final length the extension will have.
// Cost() equals BdmEstimator::EstimateUnchecked on the same symbols up to
// floating-point rounding (< 1e-9).
//
// Extend() completes at most one block; a search that must not allocate on
// its hot path calls ReserveBlocks() first. Without room Extend() grows the
// chain itself and, like a std::vector, throws std::bad_alloc when out of
// memory.
//
// Not thread-safe: Extend() appends to the chain. Use one per search thread.
#ifndef KPLAN_CORE_COMPLEXITY_INCREMENTAL_BDM_H_
#define KPLAN_CORE_COMPLEXITY_INCREMENTAL_BDM_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"
#include "core/complexity/symbols.h"
#include "core/memory/chunk_pool.h"
#include "core/memory/chunked_array.h"

namespace kplan {

struct BdmPrefix {
  double full_bits = 0;  // sum over distinct completed blocks
  // kIgnore/kRecursive: symbol -> label map of the open block, 4 bits per
  // symbol (0xF = not seen). kCorrelated: the last 16 symbols, 4 bits each.
  uint64_t code = 0;
  uint32_t index = 0;         // open block's NormalizedIndex (not kCorrelated)
  uint32_t chain = 0;         // 1 + chain entry of the last completed block
  uint32_t length = 0;        // symbols in the prefix
  uint8_t open_length = 0;    // symbols in the open block (not kCorrelated)
  uint8_t open_distinct = 0;  // labels used in the open block
};
static_assert(sizeof(BdmPrefix) == 32);

class IncrementalBdm {
 public:
  // pool: where the chain's blocks come from (nullptr: own mappings); must
  // outlive the IncrementalBdm.
  static absl::StatusOr<IncrementalBdm> Create(
      std::shared_ptr<const CtmTable> table, BdmConfig config,
      ChunkPool* pool = nullptr);

  const BdmConfig& config() const { return config_; }
  const CtmTable& table() const { return *table_; }

  BdmPrefix Empty() const;
  // REQUIRES: symbol < table().alphabet().
  BdmPrefix Extend(const BdmPrefix& prefix, Symbol symbol) {
    BdmPrefix p = prefix;
    ExtendInPlace(p, symbol);
    return p;
  }
  // Extend() over `prefix` itself: a search copies the parent's prefix to
  // where the node it expands is stored (or to a child's local copy) and
  // extends it there, so no returned temporary's narrow stores are read
  // back as one wide load (a store-forwarding stall). Inline: it runs for
  // every child a search scores and every node it expands.
  void ExtendInPlace(BdmPrefix& prefix, Symbol symbol) {
    if (config_.partition == Partition::kCorrelated) {
      ExtendCorrelated(prefix, symbol);
      return;
    }
    ++prefix.length;
    const int shift_bits = 4 * symbol;
    uint32_t label = static_cast<uint32_t>((prefix.code >> shift_bits) & 0xF);
    if (label == 0xF) {
      label = prefix.open_distinct++;
      prefix.code = (prefix.code & ~(uint64_t{0xF} << shift_bits)) |
                    (uint64_t{label} << shift_bits);
    }
    prefix.index = prefix.open_length == 0
                       ? 0
                       : table_->index().Child(prefix.open_length, prefix.index,
                                               static_cast<int>(label));
    if (++prefix.open_length == config_.block) CloseBlock(prefix);
  }

  // Cost(Extend(prefix, symbol)), the same double. While the open block
  // stays open it reads the prefix's fields one by one and makes no child,
  // so a search scoring children right after writing the parent's prefix
  // never reads those narrow stores back as one wide copy (a
  // store-forwarding stall) and stores nothing; a symbol that completes a
  // block extends a copy (adding the block to the chain, as Extend() does).
  double ExtensionCost(const BdmPrefix& prefix, Symbol symbol) {
    const uint32_t open = prefix.open_length;
    if (config_.partition == Partition::kCorrelated ||
        open + 1 == static_cast<uint32_t>(config_.block)) {
      BdmPrefix child = prefix;
      ExtendInPlace(child, symbol);
      return Cost(child);
    }
    if (config_.partition != Partition::kRecursive ||
        open + 1 < static_cast<uint32_t>(config_.min_length)) {
      return prefix.full_bits;
    }
    uint32_t label = static_cast<uint32_t>((prefix.code >> (4 * symbol)) & 0xF);
    if (label == 0xF) label = prefix.open_distinct;
    const uint32_t index =
        open == 0 ? 0
                  : table_->index().Child(static_cast<int>(open), prefix.index,
                                          static_cast<int>(label));
    return prefix.full_bits +
           table_->ValueAt(static_cast<int>(open + 1), index);
  }

  // BDM of the prefix itself (0 for a prefix with no block yet).
  double Cost(const BdmPrefix& prefix) const {
    if (config_.partition == Partition::kRecursive &&
        prefix.open_length >= config_.min_length) {
      return prefix.full_bits +
             table_->ValueAt(prefix.open_length, prefix.index);
    }
    return prefix.full_bits;
  }
  // <= BDM of every extension of the prefix, including itself.
  double LowerBound(const BdmPrefix& prefix) const { return prefix.full_bits; }
  // <= BDM of every extension to exactly `final_length` symbols: adds the
  // least the blocks still to complete and the final tail can contribute.
  // REQUIRES: final_length >= prefix.length.
  double LowerBound(const BdmPrefix& prefix, uint32_t final_length) const;

  // Largest multiplicity of any completed block of the prefix (0: none).
  uint32_t MaxCount(const BdmPrefix& prefix) const {
    return prefix.chain == 0 ? 0 : chain_[prefix.chain - 1].max_count;
  }
  // Whether some completed block of the prefix begins with the open block's
  // symbols (kIgnore/kRecursive, open_length > 0). [first, end) are the
  // indices, at the block length, of the normalized strings that extend the
  // open block's normalized string (lexicographic numbering keeps them
  // contiguous). Walks the prefix's chain: at most length / block entries.
  bool OpenBlockMayRepeat(const BdmPrefix& prefix, uint32_t first,
                          uint32_t end) const;

  // Whether `blocks` more completed blocks fit without growing the chain.
  bool HasRoom(size_t blocks) const { return chain_.HasRoom(blocks); }
  // Grows the chain until `blocks` more fit; false when out of memory.
  bool ReserveBlocks(size_t blocks) { return chain_.Reserve(blocks); }
  size_t chain_size() const { return chain_.size(); }
  size_t chain_bytes() const { return chain_.bytes(); }
  // Bytes one more ReserveBlocks() of a few blocks costs at most.
  static constexpr size_t kChainGrowthBytes = ChunkPool::kChunkBytes;
  // Forgets all completed blocks (keeping the chain's memory); every
  // BdmPrefix made so far is invalid.
  void Clear() { chain_.Clear(); }

 private:
  struct ChainEntry {
    uint64_t code;       // block identity: label map (or raw symbols)
    uint32_t index;      // NormalizedIndex of the block at length `block`
    uint32_t prev;       // 1 + previous entry, 0 at the chain's start
    uint32_t max_count;  // largest multiplicity of any block in the chain
    uint32_t count;      // copies of this block up to and including it
  };
  static_assert(sizeof(ChainEntry) == 24);

  IncrementalBdm(std::shared_ptr<const CtmTable> table, BdmConfig config,
                 ChunkPool* pool);
  // Adds the completed block (code, index) to the chain of `prefix`.
  void CompleteBlock(BdmPrefix& prefix, uint64_t code, uint32_t index);
  // The open block is complete (kIgnore, kRecursive): adds it and opens an
  // empty one.
  void CloseBlock(BdmPrefix& prefix);
  // ExtendInPlace for kCorrelated.
  void ExtendCorrelated(BdmPrefix& prefix, Symbol symbol);

  std::shared_ptr<const CtmTable> table_;
  BdmConfig config_;
  ChunkedArray<ChainEntry> chain_;
  std::vector<double> log2_step_;  // log2(c + 1) - log2(c), c >= 1
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_INCREMENTAL_BDM_H_
