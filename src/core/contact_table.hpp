// Contact parameters per pair of particle types and per (wall material, particle type), in flat
// symmetric tables (model.md section 2). Built once from the scene; read in the force loops.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/contact_laws.hpp"

namespace pellet {

class ContactTable {
 public:
  ContactTable() = default;
  ContactTable(int n_types, int n_wall_materials, const law::PairMaterial& dflt)
      : n_types_(n_types),
        n_walls_(n_wall_materials),
        pp_(size_t(n_types) * n_types, dflt),
        pw_(size_t(n_wall_materials) * n_types, dflt) {}

  int n_types() const { return n_types_; }
  int n_wall_materials() const { return n_walls_; }

  const law::PairMaterial& pair(int a, int b) const { return pp_[size_t(a) * n_types_ + b]; }
  // The pair table as one array, row-major (pair(a, b) is [a * n_types() + b]); null if empty.
  const law::PairMaterial* pair_materials() const { return pp_.empty() ? nullptr : pp_.data(); }
  const law::PairMaterial& wall(int wall_material, int type) const {
    return pw_[size_t(wall_material) * n_types_ + type];
  }
  void set_pair(int a, int b, const law::PairMaterial& m) {
    check(a, n_types_, "particle type");
    check(b, n_types_, "particle type");
    pp_[size_t(a) * n_types_ + b] = m;
    pp_[size_t(b) * n_types_ + a] = m;
  }
  void set_wall(int wall_material, int type, const law::PairMaterial& m) {
    check(wall_material, n_walls_, "wall material");
    check(type, n_types_, "particle type");
    pw_[size_t(wall_material) * n_types_ + type] = m;
  }
  int add_wall_material(const law::PairMaterial& m) {
    pw_.insert(pw_.end(), n_types_, m);
    return n_walls_++;
  }

 private:
  static void check(int v, int n, const char* what) {
    if (v < 0 || v >= n)
      throw std::out_of_range(std::string(what) + " index " + std::to_string(v) + " out of range");
  }
  int n_types_ = 0, n_walls_ = 0;
  std::vector<law::PairMaterial> pp_, pw_;
};

}  // namespace pellet
