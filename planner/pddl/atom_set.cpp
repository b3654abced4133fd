#include "planner/pddl/atom_set.hpp"

#include <bitset>
#include <cassert>

namespace lsp::planner::pddl {

std::size_t AtomSet::count() const {
  std::size_t n = 0;
  for (std::uint64_t w : words_) n += std::bitset<64>(w).count();
  return n;
}

bool AtomSet::contains_all(const AtomSet& other) const {
  assert(other.num_atoms_ == num_atoms_);
  for (std::size_t i = 0; i < words_.size(); ++i)
    if ((words_[i] & other.words_[i]) != other.words_[i]) return false;
  return true;
}

bool AtomSet::intersects(const AtomSet& other) const {
  assert(other.num_atoms_ == num_atoms_);
  for (std::size_t i = 0; i < words_.size(); ++i)
    if (words_[i] & other.words_[i]) return true;
  return false;
}

AtomSet AtomSet::minus_plus(const AtomSet& removed, const AtomSet& added) const {
  assert(removed.num_atoms_ == num_atoms_ && added.num_atoms_ == num_atoms_);
  AtomSet out = *this;
  for (std::size_t i = 0; i < words_.size(); ++i) out.words_[i] = (words_[i] & ~removed.words_[i]) | added.words_[i];
  return out;
}

std::vector<std::size_t> AtomSet::atoms() const {
  std::vector<std::size_t> out;
  for (std::size_t a = 0; a < num_atoms_; ++a)
    if (test(a)) out.push_back(a);
  return out;
}

std::size_t AtomSet::hash() const {
  // splitmix64 finaliser per word, combined order-dependently: cheap and well mixed for search tables.
  std::uint64_t h = 0x9e3779b97f4a7c15ull ^ num_atoms_;
  for (std::uint64_t w : words_) {
    std::uint64_t z = w + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    h ^= z ^ (z >> 31);
  }
  return static_cast<std::size_t>(h);
}

}  // namespace lsp::planner::pddl
