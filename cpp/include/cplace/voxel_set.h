#pragma once
/// A hash set of integer voxel keys: the storage of the object model's observed (S) and unobserved
/// (U) voxels. Open addressing with linear probing and backward-shift deletion over packed 64-bit
/// keys; iteration order depends only on the sequence of insertions and erasures (deterministic).

#include <Eigen/Core>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <utility>
#include <vector>

namespace cplace {

/// Integer coordinates (i, j, k) of a voxel; the voxel spans [i, i + 1) · resolution along x, etc.
using VoxelKey = Eigen::Vector3i;

/// Voxel keys are packed into 21 bits per axis; each coordinate must satisfy |c| < kVoxelKeyLimit.
inline constexpr int kVoxelKeyLimit = 1 << 20;

/// Packs a key (each coordinate in (-kVoxelKeyLimit, kVoxelKeyLimit)) into a non-zero integer.
inline std::uint64_t pack_voxel_key(int i, int j, int k) {
  assert(i > -kVoxelKeyLimit && i < kVoxelKeyLimit);
  assert(j > -kVoxelKeyLimit && j < kVoxelKeyLimit);
  assert(k > -kVoxelKeyLimit && k < kVoxelKeyLimit);
  return (static_cast<std::uint64_t>(i + kVoxelKeyLimit) << 42) |
         (static_cast<std::uint64_t>(j + kVoxelKeyLimit) << 21) |
         static_cast<std::uint64_t>(k + kVoxelKeyLimit);
}
inline std::uint64_t pack_voxel_key(const VoxelKey& key) {
  return pack_voxel_key(key.x(), key.y(), key.z());
}

/// Inverse of pack_voxel_key.
inline VoxelKey unpack_voxel_key(std::uint64_t packed) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  return {static_cast<int>((packed >> 42) & kMask) - kVoxelKeyLimit,
          static_cast<int>((packed >> 21) & kMask) - kVoxelKeyLimit,
          static_cast<int>(packed & kMask) - kVoxelKeyLimit};
}

/// Set of packed voxel keys (see pack_voxel_key). Capacity is a power of two, load factor <= 1/2.
class VoxelSet {
 public:
  /// A forward iterator over the packed keys of the set, in no particular order.
  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = std::uint64_t;
    using difference_type = std::ptrdiff_t;
    using pointer = const std::uint64_t*;
    using reference = const std::uint64_t&;

    const_iterator() = default;
    reference operator*() const { return *slot_; }
    const_iterator& operator++() {
      ++slot_;
      skip_empty();
      return *this;
    }
    const_iterator operator++(int) {
      const_iterator copy = *this;
      ++*this;
      return copy;
    }
    bool operator==(const const_iterator& other) const { return slot_ == other.slot_; }
    bool operator!=(const const_iterator& other) const { return slot_ != other.slot_; }

   private:
    friend class VoxelSet;
    const_iterator(const std::uint64_t* slot, const std::uint64_t* end) : slot_(slot), end_(end) {
      skip_empty();
    }
    void skip_empty() {
      while (slot_ != end_ && *slot_ == kEmpty) ++slot_;
    }
    const std::uint64_t* slot_ = nullptr;
    const std::uint64_t* end_ = nullptr;
  };

  VoxelSet() = default;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  /// Makes room for `count` keys without rehashing.
  void reserve(std::size_t count) {
    std::size_t capacity = kMinCapacity;
    while (capacity < 2 * count) capacity *= 2;
    if (capacity > slots_.size()) rehash(capacity);
  }

  void clear() {
    slots_.clear();
    size_ = 0;
    shift_ = 64;
  }

  bool contains(std::uint64_t key) const {
    if (slots_.empty()) return false;
    for (std::size_t i = home(key);; i = next(i)) {
      const std::uint64_t slot = slots_[i];
      if (slot == key) return true;
      if (slot == kEmpty) return false;
    }
  }

  /// Inserts `key`; returns false when it was already present.
  bool insert(std::uint64_t key) {
    assert(key != kEmpty);
    if (2 * (size_ + 1) > slots_.size()) rehash(slots_.empty() ? kMinCapacity : 2 * slots_.size());
    std::size_t i = home(key);
    while (slots_[i] != kEmpty) {
      if (slots_[i] == key) return false;
      i = next(i);
    }
    slots_[i] = key;
    ++size_;
    return true;
  }

  /// Removes `key`; returns false when it was not present.
  bool erase(std::uint64_t key) {
    if (slots_.empty()) return false;
    std::size_t i = home(key);
    while (slots_[i] != key) {
      if (slots_[i] == kEmpty) return false;
      i = next(i);
    }
    // Backward-shift deletion: pull later members of the probe run into the hole.
    std::size_t hole = i;
    for (std::size_t j = next(hole);; j = next(j)) {
      const std::uint64_t slot = slots_[j];
      if (slot == kEmpty) break;
      const std::size_t wanted = home(slot);
      // Move `slot` into the hole unless its home lies cyclically in (hole, j].
      const bool home_after_hole =
          hole <= j ? (wanted > hole && wanted <= j) : (wanted > hole || wanted <= j);
      if (!home_after_hole) {
        slots_[hole] = slot;
        hole = j;
      }
    }
    slots_[hole] = kEmpty;
    --size_;
    return true;
  }

  const_iterator begin() const {
    return const_iterator(slots_.data(), slots_.data() + slots_.size());
  }
  const_iterator end() const {
    return const_iterator(slots_.data() + slots_.size(), slots_.data() + slots_.size());
  }

  /// The keys, in iteration order.
  std::vector<std::uint64_t> keys() const { return {begin(), end()}; }

 private:
  static constexpr std::uint64_t kEmpty = 0;  // no valid packed key is 0
  static constexpr std::size_t kMinCapacity = 64;

  std::size_t home(std::uint64_t key) const {
    // Fibonacci hashing: the top bits of key · 2^64/φ.
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::size_t next(std::size_t i) const { return (i + 1) & (slots_.size() - 1); }

  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> old = std::move(slots_);
    slots_.assign(capacity, kEmpty);
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    size_ = 0;
    for (const std::uint64_t key : old) {
      if (key == kEmpty) continue;
      std::size_t i = home(key);
      while (slots_[i] != kEmpty) i = next(i);
      slots_[i] = key;
      ++size_;
    }
  }

  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
  int shift_ = 64;
};

}  // namespace cplace
