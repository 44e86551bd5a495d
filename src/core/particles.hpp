// Particle state as a structure of arrays (SI units). The step touches only the hot arrays;
// ids and size classes are cold metadata used by output. Indices are stable between
// reorderings; `id` is the user-facing particle number that survives reordering.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet {

struct ParticleStore {
  // Hot: read or written every step.
  std::vector<Vec3> x;              // centre position (m), world frame
  std::vector<Vec3> v;              // velocity (m/s)
  std::vector<Vec3> w;              // angular velocity (rad/s)
  std::vector<Vec3> f;              // force (N), valid after the force stage
  std::vector<Vec3> t;              // torque (N m)
  std::vector<double> radius;       // (m)
  std::vector<double> mass;         // (kg)
  std::vector<double> inv_mass;     // 1/m (1/kg)
  std::vector<double> inv_inertia;  // 1/I, I = 2/5 m R^2 for a solid sphere (1/(kg m^2))
  std::vector<double> liquid;       // liquid volume carried (m^3); w m / rho_l (model.md sec. 3)
  std::vector<uint16_t> type;       // material / size-class index into the contact tables
  // Cold.
  std::vector<int64_t> id;

  size_t size() const { return x.size(); }

  // Adds a solid sphere of the given density (kg/m^3); returns its index.
  size_t add(const Vec3& pos, double r, double density, uint16_t type_index, const Vec3& vel = {},
             const Vec3& spin = {}) {
    const double pi = 3.14159265358979323846;
    const double m = density * 4.0 / 3.0 * pi * r * r * r;
    x.push_back(pos);
    v.push_back(vel);
    w.push_back(spin);
    f.push_back({});
    t.push_back({});
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    liquid.push_back(0.0);
    type.push_back(type_index);
    id.push_back(static_cast<int64_t>(id.size()));
    return x.size() - 1;
  }

  // Parked: taken out of the run (it went over the pan's rim) but kept, so that ids and the
  // arrays stay as they were. Its state is mass = inv_mass = 0, which only park() sets: no force
  // moves it, it adds no energy, and the force stages leave it out of their type tables.
  bool parked(size_t i) const { return mass[i] == 0 && inv_mass[i] == 0; }
  // Parks particle i at `where` (m; far from everything, so it has no contact), at rest.
  void park(size_t i, const Vec3& where) {
    x[i] = where;
    v[i] = w[i] = f[i] = t[i] = Vec3{};
    mass[i] = inv_mass[i] = inv_inertia[i] = 0;
  }

  // Reorders every array so that new index k holds old particle order[k].
  void permute(const std::vector<uint32_t>& order);
};

}  // namespace pellet
