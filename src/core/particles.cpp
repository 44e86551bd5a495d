#include "core/particles.hpp"

#include "core/reorder.hpp"

namespace pellet {

void ParticleStore::permute(const std::vector<uint32_t>& order) {
  permute_vectors(order, x, v, w, f, t, radius, mass, inv_mass, inv_inertia, liquid, type, id);
}

}  // namespace pellet
