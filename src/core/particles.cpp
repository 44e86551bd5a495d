#include "core/particles.hpp"

namespace pellet {

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<uint32_t>& order) {
  std::vector<T> out(a.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

void ParticleStore::permute(const std::vector<uint32_t>& order) {
  apply_order(x, order);
  apply_order(v, order);
  apply_order(w, order);
  apply_order(f, order);
  apply_order(t, order);
  apply_order(radius, order);
  apply_order(mass, order);
  apply_order(inv_mass, order);
  apply_order(inv_inertia, order);
  apply_order(liquid, order);
  apply_order(type, order);
  apply_order(id, order);
}

}  // namespace pellet
