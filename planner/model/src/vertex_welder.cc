#include "tendril/model/vertex_welder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace tendril::planner {
namespace {

// A grid cell (or, for exact welding, the coordinates' bit patterns).
struct CellKey {
  std::array<std::int64_t, 3> c;
  bool operator==(const CellKey& o) const { return c == o.c; }
};

struct CellKeyHash {
  std::size_t operator()(const CellKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::int64_t v : k.c) {
      h ^= static_cast<std::uint64_t>(v) + 0x9e3779b97f4a7c15ull + (h << 6) +
           (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

// A set of vertex ids keyed by a CellKey that each id determines
// (key_of(id)), with open addressing (linear probing) in one flat array of
// ids: 4 bytes per slot and no allocation per entry, unlike
// std::unordered_map, whose node per insertion dominated welding large
// meshes. Sized once for `capacity` entries.
template <typename KeyOf>
class IdMap {
 public:
  IdMap(int capacity, KeyOf key_of) : key_of_(key_of) {
    std::size_t size = 16;
    while (size < 2 * static_cast<std::size_t>(capacity) + 1) size *= 2;
    slots_.assign(size, -1);
    mask_ = size - 1;
  }

  // The first slot to probe: the key's hash, its bits mixed (a 64-bit
  // finaliser) so that masking keeps well-spread low bits.
  std::size_t Start(const CellKey& key) const {
    std::uint64_t h = CellKeyHash()(key);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h) & mask_;
  }

  // The slot holding the id with this key, or nullptr.
  int* Find(const CellKey& key) {
    for (std::size_t i = Start(key);; i = (i + 1) & mask_) {
      if (slots_[i] < 0) return nullptr;
      if (key_of_(slots_[i]) == key) return &slots_[i];
    }
  }

  // Inserts `id` (whose key is `key`) unless an id with that key is there;
  // returns the slot and whether it was inserted. The slot may be given
  // another id of the same key.
  std::pair<int*, bool> Emplace(const CellKey& key, int id) {
    for (std::size_t i = Start(key);; i = (i + 1) & mask_) {
      if (slots_[i] < 0) {
        slots_[i] = id;
        return {&slots_[i], true};
      }
      if (key_of_(slots_[i]) == key) return {&slots_[i], false};
    }
  }

 private:
  KeyOf key_of_;
  std::vector<int> slots_;
  std::size_t mask_ = 0;
};

CellKey ExactKey(const Eigen::Vector3d& p) {
  CellKey k;
  for (int i = 0; i < 3; ++i) {
    // +0.0 so that −0.0 and 0.0 weld.
    const double v = p[i] + 0.0;
    std::memcpy(&k.c[i], &v, sizeof(double));
  }
  return k;
}

}  // namespace

std::vector<int> WeldVertices(const std::vector<Eigen::Vector3d>& p,
                              double tolerance) {
  const int n = static_cast<int>(p.size());
  std::vector<int> rep(n);
  double max_abs = 0.0;
  for (const auto& v : p) max_abs = std::max(max_abs, v.cwiseAbs().maxCoeff());
  // Below double resolution a tolerance means bit-identical positions; this
  // also keeps the cell indices far from int64 overflow.
  const bool exact = tolerance == 0.0 || max_abs > 1e15 * tolerance;
  // A position seen before has that vertex's representative: the
  // representatives within reach can only have grown since by ones with
  // larger ids. So repeated corners (unindexed files) cost one look-up.
  auto exact_key = [&](int id) { return ExactKey(p[id]); };
  IdMap<decltype(exact_key)> first_at(n, exact_key);
  std::vector<int> next(exact ? 0 : n, -1);  // Representatives per cell.
  // Cells of size 2·tolerance: a point within tolerance of p lies, along
  // each axis, in p's cell or the one on the side of p's nearer face (both
  // when p sits near the cell's middle, against rounding): at most 8 cells.
  const double cell_size = 2.0 * tolerance;
  auto cell_of = [&](const Eigen::Vector3d& v) {
    CellKey key;
    for (int k = 0; k < 3; ++k) {
      key.c[k] = static_cast<std::int64_t>(std::floor(v[k] / cell_size));
    }
    return key;
  };
  auto cell_key = [&](int id) { return cell_of(p[id]); };
  IdMap<decltype(cell_key)> head(exact ? 0 : n, cell_key);
  for (int i = 0; i < n; ++i) {
    const auto [seen, inserted] = first_at.Emplace(ExactKey(p[i]), i);
    if (!inserted) {
      rep[i] = rep[*seen];
      continue;
    }
    if (exact) {
      rep[i] = i;
      continue;
    }
    std::array<std::int64_t, 3> cell;
    std::array<int, 3> lo, hi;
    for (int k = 0; k < 3; ++k) {
      const double u = p[i][k] / cell_size;
      const double c = std::floor(u);
      cell[k] = static_cast<std::int64_t>(c);
      const double frac = u - c;
      lo[k] = frac < 0.5 + 1e-6 ? -1 : 0;
      hi[k] = frac > 0.5 - 1e-6 ? 1 : 0;
    }
    // The smallest representative within reach, whichever cell holds it.
    int found = -1;
    for (int dx = lo[0]; dx <= hi[0]; ++dx) {
      for (int dy = lo[1]; dy <= hi[1]; ++dy) {
        for (int dz = lo[2]; dz <= hi[2]; ++dz) {
          const int* first =
              head.Find(CellKey{{cell[0] + dx, cell[1] + dy, cell[2] + dz}});
          if (first == nullptr) continue;
          for (int j = *first; j >= 0; j = next[j]) {
            if ((found < 0 || j < found) && (p[j] - p[i]).norm() <= tolerance) {
              found = j;
            }
          }
        }
      }
    }
    if (found >= 0) {
      rep[i] = found;
    } else {
      rep[i] = i;
      auto [first, fresh] = head.Emplace(CellKey{cell}, i);
      if (!fresh) {
        next[i] = *first;
        *first = i;
      }
    }
  }
  return rep;
}

}  // namespace tendril::planner
