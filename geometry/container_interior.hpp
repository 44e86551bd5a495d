// The interior of a container as its wall mesh defines it, in the pan's body frame (axis +z from
// the bottom towards the mouth): the region a charge is placed in. A point is inside when it lies
// below the mouth and a ray from it straight down crosses the wall an odd number of times. That
// one rule serves a closed mesh (any ray's parity says inside) and an open pan (inside the cup a
// ray down meets the wall once, beside it twice or not at all; the mouth caps it).
#pragma once
#include <vector>

#include "geometry/wall_mesh.hpp"

namespace pellet {

class ContainerInterior {
 public:
  // `closed`: the mesh has no open edge, and its top is its highest vertex; otherwise the mouth
  // is the lowest vertex on an open edge. Samples the interior's volume at `samples` fixed
  // pseudo-random points of the bounding box below the top (3 ray casts each).
  ContainerInterior(const WallMesh& mesh, bool closed, int samples = 20000);

  // Inside: below the top, and the majority of three near-vertical rays down from x cross the
  // wall an odd number of times (a ray through an edge or a vertex miscounts; three do not all).
  bool contains(const Vec3& x) const;
  // Inside and at least `clearance` (m) from the wall: a sphere of that radius fits there.
  bool holds(const Vec3& x, double clearance) const;

  double bottom() const { return box_.lo.z; }  // lowest vertex (m)
  double top() const { return top_; }          // mouth (open) or highest vertex (closed) (m)
  const Aabb& bounds() const { return box_; }
  double volume() const;  // interior volume below the top (m^3), from the samples
  // Lowest height z (m) with at least `volume` (m^3) of interior below it; top() when the whole
  // interior holds less.
  double height_holding(double volume) const;

 private:
  const WallMesh& mesh_;
  Aabb box_;
  double top_ = 0;
  double sample_volume_ = 0;      // box volume below the top per sample (m^3)
  std::vector<double> inside_z_;  // heights of the samples inside, ascending
};

}  // namespace pellet
