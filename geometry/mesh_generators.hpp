// Generated wall meshes (metres), all in the pan body frame: axis +z, bottom at z = 0, opening
// towards +z, normals towards the particle side (see stl.hpp). Every generator welds, validates
// and orients its result (validate_and_orient), and throws MeshError for bad parameters.
#pragma once
#include "geometry/stl.hpp"

namespace pellet {

// Flat-bottomed open pan of inner `diameter`, rim height `rim_height`.
// Bottom: `rings` concentric rings; ring k (radius k D / (2 rings)) has
// max(6, round(segments k / rings)) vertices (the outer ring has `segments`), adjacent rings are
// zipped by angle, the first ring is fanned to the centre, so the bottom has no slivers.
// Rim: a cylinder of `segments` facets and `rim_rows` rows (0: rows about as tall as a facet is
// wide). The only open boundary is the rim top circle. The inscribed polygon deviates from the
// circle by at most the sagitta R (1 - cos(pi / segments)).
TriangleMesh make_pan(double diameter, double rim_height, int segments, int rings,
                      int rim_rows = 0);

// Pan whose rim ends in a conical lip flaring outwards: from z = rim_height to
// rim_height + lip_height the radius grows from D/2 by lip_height tan(lip_angle_deg)
// (lip_angle_deg in [0, 80), 0 = straight continuation of the rim).
TriangleMesh make_flared_pan(double diameter, double rim_height, double lip_height,
                             double lip_angle_deg, int segments, int rings, int rim_rows = 0,
                             int lip_rows = 0);

// A deep pan is a pan with a taller rim (the default 280 x 120 mm).
inline TriangleMesh make_deep_pan(double diameter, double rim_height, int segments, int rings,
                                  int rim_rows = 0) {
  return make_pan(diameter, rim_height, segments, rings, rim_rows);
}

// Open bucket: a flat bottom of `bottom_diameter` (rings as make_pan) and a conical wall up to a
// mouth of `top_diameter` at `height` (a frustum; equal diameters give a pan).
TriangleMesh make_bucket(double bottom_diameter, double top_diameter, double height, int segments,
                         int rings);

// Closed sphere of `diameter` resting on z = 0 (centre at z = diameter / 2): `segments` facets
// around, segments / 2 layers from pole to pole, fanned at the poles.
TriangleMesh make_sphere(double diameter, int segments);

// Flat square [-size/2, size/2]^2 in z = 0, normal +z, divisions x divisions squares, each split
// along the same diagonal: divisions = 1 gives 2 triangles; every interior vertex is shared by 6.
TriangleMesh make_plate(double size, int divisions);

// Closed box [-lx/2, lx/2] x [-ly/2, ly/2] x [0, lz], each face divisions x divisions squares,
// normals inwards (particles live inside).
TriangleMesh make_box(double lx, double ly, double lz, int divisions);

}  // namespace pellet
