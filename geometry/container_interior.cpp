#include "geometry/container_interior.hpp"

#include <algorithm>
#include <random>

#include "geometry/mesh_topology.hpp"

namespace pellet {
namespace {
// Three directions within about 8 degrees of straight down, in unrelated azimuths.
constexpr Vec3 kDown[3] = {
    {0.1213, 0.0717, -0.9900}, {-0.0931, 0.1102, -0.9895}, {0.0517, -0.1307, -0.9901}};
}  // namespace

ContainerInterior::ContainerInterior(const WallMesh& mesh, bool closed, int samples)
    : mesh_(mesh), box_(mesh.bounds()), top_(box_.hi.z) {
  if (!closed) {
    const TriangleMesh& m = mesh.mesh();
    const MeshTopology topo = build_topology(m);
    double mouth = box_.hi.z;
    for (size_t e = 0; e < topo.edges.size(); ++e)
      if (topo.edge_valence(uint32_t(e)) == 1)
        for (uint32_t v : topo.edges[e]) mouth = std::min(mouth, m.vertices[v].z);
    top_ = mouth;
  }
  const Vec3 size{box_.hi.x - box_.lo.x, box_.hi.y - box_.lo.y, top_ - box_.lo.z};
  sample_volume_ = size.x * size.y * size.z / std::max(samples, 1);
  std::mt19937_64 rng(0x5eed1e55);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int k = 0; k < samples; ++k) {
    const Vec3 x{box_.lo.x + size.x * u01(rng), box_.lo.y + size.y * u01(rng),
                 box_.lo.z + size.z * u01(rng)};
    if (contains(x)) inside_z_.push_back(x.z);
  }
  std::sort(inside_z_.begin(), inside_z_.end());
}

bool ContainerInterior::contains(const Vec3& x) const {
  if (!(x.z < top_)) return false;
  int odd = 0;
  for (const Vec3& d : kDown) odd += int(mesh_.crossings(x, d) % 2);
  return odd >= 2;
}

bool ContainerInterior::holds(const Vec3& x, double clearance) const {
  return x.z + clearance <= top_ && mesh_.distance(x) >= clearance && contains(x);
}

double ContainerInterior::volume() const { return sample_volume_ * double(inside_z_.size()); }

double ContainerInterior::height_holding(double volume) const {
  const double n = volume / sample_volume_;
  if (!(n < double(inside_z_.size()))) return top_;
  return n <= 0 ? box_.lo.z : inside_z_[size_t(n)];
}

}  // namespace pellet
