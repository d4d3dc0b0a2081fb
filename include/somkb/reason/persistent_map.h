// SPDX-License-Identifier: BSD-3-Clause
//
// PersistentMap<V>: a map from 64-bit keys to values whose copies share
// structure (a radix trie of 32-way nodes). Copying one is O(1); changing a
// copy copies only the path to the changed key (O(log32 key) nodes), so a
// new version of a large map costs what the change costs, and every older
// version stays valid and unchanged. Reason's derived state (the perception
// timeline, object dimensions) keeps one version per store snapshot this way.
//
// Thread safety: a version may be read from many threads at once; Set/Erase
// change only the instance they are called on (not its copies), and must not
// run concurrently with other uses of that same instance.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>

namespace somkb::reason {

template <class V>
class PersistentMap {
 public:
  // The value at `key`, or nullptr.
  const V* Find(std::uint64_t key) const {
    if (!root_ || !Fits(key, levels_)) return nullptr;
    const Node* node = Root();
    for (int level = levels_ - 1; level > 0; --level) {
      node = static_cast<const Node*>(node->slot[Digit(key, level)].get());
      if (node == nullptr) return nullptr;
    }
    return static_cast<const V*>(node->slot[Digit(key, 0)].get());
  }

  // Sets the value at `key` (inserting or replacing).
  void Set(std::uint64_t key, V value) {
    auto leaf = std::make_shared<const V>(std::move(value));
    while (!Fits(key, levels_)) Grow();
    bool inserted = false;
    root_ = SetIn(std::move(root_), levels_ - 1, key, std::move(leaf), &inserted);
    if (inserted) ++size_;
  }

  // Removes `key`; returns whether it was there.
  bool Erase(std::uint64_t key) {
    if (!root_ || !Fits(key, levels_)) return false;
    bool erased = false;
    root_ = EraseIn(root_, levels_ - 1, key, &erased);
    if (erased) --size_;
    return erased;
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  // Calls fn(key, value) for every entry in ascending key order.
  template <class Fn>
  void ForEach(Fn&& fn) const {
    if (root_) Walk(Root(), levels_ - 1, 0, fn);
  }

  // The entry with the greatest key <= `key`, if any.
  std::optional<std::pair<std::uint64_t, const V*>> Floor(std::uint64_t key) const {
    if (!root_) return std::nullopt;
    if (!Fits(key, levels_)) return Max(Root(), levels_ - 1, 0);
    return FloorIn(Root(), levels_ - 1, 0, key);
  }

 private:
  static constexpr int kBits = 5;
  static constexpr std::size_t kFan = std::size_t{1} << kBits;
  // Inner levels point to Nodes, level 0 to values.
  struct Node {
    std::array<std::shared_ptr<const void>, kFan> slot;
  };

  const Node* Root() const { return static_cast<const Node*>(root_.get()); }

  static bool Fits(std::uint64_t key, int levels) {
    return levels * kBits >= 64 || (key >> (levels * kBits)) == 0;
  }
  static std::size_t Digit(std::uint64_t key, int level) {
    return static_cast<std::size_t>((key >> (level * kBits)) & (kFan - 1));
  }

  void Grow() {
    if (root_) {
      auto top = std::make_shared<Node>();
      top->slot[0] = std::move(root_);
      root_ = std::move(top);
    }
    ++levels_;
  }

  // A node this version owns alone is changed in place (no other version
  // can see it); a shared one is copied first.
  static std::shared_ptr<const Node> Own(std::shared_ptr<const Node> node) {
    if (!node) return std::make_shared<Node>();
    if (node.use_count() == 1) return node;
    return std::make_shared<Node>(*node);
  }

  static std::shared_ptr<const void> SetIn(std::shared_ptr<const void> at,
                                           int level,
                                           std::uint64_t key,
                                           std::shared_ptr<const V> leaf,
                                           bool* inserted) {
    std::shared_ptr<const Node> node = Own(std::static_pointer_cast<const Node>(std::move(at)));
    Node& n = const_cast<Node&>(*node);
    auto& slot = n.slot[Digit(key, level)];
    if (level == 0) {
      *inserted = slot == nullptr;
      slot = std::move(leaf);
    } else {
      slot = SetIn(std::move(slot), level - 1, key, std::move(leaf), inserted);
    }
    return node;
  }

  static std::shared_ptr<const void> EraseIn(const std::shared_ptr<const void>& at,
                                             int level,
                                             std::uint64_t key,
                                             bool* erased) {
    const Node* cur = static_cast<const Node*>(at.get());
    const auto& old = cur->slot[Digit(key, level)];
    if (old == nullptr) return at;
    std::shared_ptr<const void> replacement;
    if (level > 0) {
      replacement = EraseIn(old, level - 1, key, erased);
      if (!*erased) return at;
    } else {
      *erased = true;
    }
    auto copy = std::make_shared<Node>(*cur);
    copy->slot[Digit(key, level)] = std::move(replacement);
    for (const auto& s : copy->slot) {
      if (s != nullptr) return copy;
    }
    return nullptr;  // empty nodes are dropped, so Floor never descends in vain
  }

  template <class Fn>
  static void Walk(const Node* node, int level, std::uint64_t prefix, Fn& fn) {
    for (std::size_t i = 0; i < kFan; ++i) {
      const void* s = node->slot[i].get();
      if (s == nullptr) continue;
      const std::uint64_t key = prefix | (static_cast<std::uint64_t>(i) << (level * kBits));
      if (level == 0) {
        fn(key, *static_cast<const V*>(s));
      } else {
        Walk(static_cast<const Node*>(s), level - 1, key, fn);
      }
    }
  }

  static std::optional<std::pair<std::uint64_t, const V*>> Max(const Node* node,
                                                               int level,
                                                               std::uint64_t prefix) {
    for (std::size_t i = kFan; i-- > 0;) {
      const void* s = node->slot[i].get();
      if (s == nullptr) continue;
      const std::uint64_t key = prefix | (static_cast<std::uint64_t>(i) << (level * kBits));
      if (level == 0) return std::make_pair(key, static_cast<const V*>(s));
      return Max(static_cast<const Node*>(s), level - 1, key);
    }
    return std::nullopt;
  }

  static std::optional<std::pair<std::uint64_t, const V*>> FloorIn(const Node* node,
                                                                   int level,
                                                                   std::uint64_t prefix,
                                                                   std::uint64_t key) {
    const std::size_t d = Digit(key, level);
    const void* s = node->slot[d].get();
    const std::uint64_t here = prefix | (static_cast<std::uint64_t>(d) << (level * kBits));
    if (s != nullptr) {
      if (level == 0) return std::make_pair(here, static_cast<const V*>(s));
      if (auto r = FloorIn(static_cast<const Node*>(s), level - 1, here, key)) return r;
    }
    for (std::size_t i = d; i-- > 0;) {
      const void* left = node->slot[i].get();
      if (left == nullptr) continue;
      const std::uint64_t k = prefix | (static_cast<std::uint64_t>(i) << (level * kBits));
      if (level == 0) return std::make_pair(k, static_cast<const V*>(left));
      return Max(static_cast<const Node*>(left), level - 1, k);
    }
    return std::nullopt;
  }

  std::shared_ptr<const void> root_;
  int levels_ = 1;
  std::size_t size_ = 0;
};

// Maps doubles onto 64-bit keys in the same order (for PersistentMap::Floor).
inline std::uint64_t OrderedKey(double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return (bits >> 63) != 0 ? ~bits : bits | (std::uint64_t{1} << 63);
}
inline double FromOrderedKey(std::uint64_t key) {
  return std::bit_cast<double>((key >> 63) != 0 ? key & ~(std::uint64_t{1} << 63) : ~key);
}

}  // namespace somkb::reason
