#pragma once
// AtomSet: a set of ground atoms stored as a bitset of 64-bit words. A symbolic state is the set of
// atoms that hold (closed world); operator preconditions and effects are AtomSets over the same atoms.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lsp::planner::pddl {

class AtomSet {
 public:
  AtomSet() = default;
  /// The empty set over `num_atoms` atoms.
  explicit AtomSet(std::size_t num_atoms) : num_atoms_(num_atoms), words_((num_atoms + 63) / 64, 0) {}

  std::size_t num_atoms() const { return num_atoms_; }
  bool test(std::size_t atom) const { return (words_[atom / 64] >> (atom % 64)) & 1u; }
  void set(std::size_t atom) { words_[atom / 64] |= std::uint64_t{1} << (atom % 64); }
  void reset(std::size_t atom) { words_[atom / 64] &= ~(std::uint64_t{1} << (atom % 64)); }
  /// Number of atoms in the set.
  std::size_t count() const;
  bool empty() const { return count() == 0; }

  /// Whether every atom of `other` is in this set (both over the same atoms).
  bool contains_all(const AtomSet& other) const;
  /// Whether some atom is in both sets.
  bool intersects(const AtomSet& other) const;
  /// This set minus `removed`, then plus `added`: the STRIPS successor (add wins over delete).
  AtomSet minus_plus(const AtomSet& removed, const AtomSet& added) const;
  /// Indices of the atoms in the set, ascending.
  std::vector<std::size_t> atoms() const;

  const std::vector<std::uint64_t>& words() const { return words_; }
  std::size_t hash() const;
  bool operator==(const AtomSet& o) const { return num_atoms_ == o.num_atoms_ && words_ == o.words_; }
  bool operator!=(const AtomSet& o) const { return !(*this == o); }

 private:
  std::size_t num_atoms_ = 0;
  std::vector<std::uint64_t> words_;
};

/// A symbolic state: the atoms that hold.
using SymbolicState = AtomSet;

/// For std::unordered_map / std::unordered_set keyed by states.
struct AtomSetHash {
  std::size_t operator()(const AtomSet& s) const { return s.hash(); }
};

}  // namespace lsp::planner::pddl
