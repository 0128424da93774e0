#include "mortise/contact/geometric_gap.h"

#include <algorithm>
#include <cmath>

#include "mortise/contact/feature_coupling.h"
#include "mortise/mortar/interface_points.h"
#include "mortise/mortar/nodal_normals.h"
#include "mortise/mortar/search.h"

namespace mortise::contact {

std::vector<GeometricGap> geometric_gaps(const ContactSurfaces& surfaces,
                                         std::span<const double> coordinates) {
  const Index ns = surfaces.n_slave();
  std::vector<GeometricGap> out(static_cast<std::size_t>(ns));
  if (surfaces.master_faces.empty()) return out;
  const mortar::NearestFaces nearest(surfaces.master_faces, coordinates);
  const mortar::NodalNormals normals = mortar::nodal_normals(surfaces.master_faces, coordinates);
  for (Index j = 0; j < ns; ++j) {
    const Vec3 x = Eigen::Map<const Vec3>(&coordinates[3 * surfaces.slave_nodes[j]]);
    // Faces nearest first: the closest projection inside a face among those whose box is nearer
    // than the best such projection so far, or, while none is found, nearer than the nearest
    // master node seen (the surface passes there, so its closest point is no farther away).
    MasterPoint best;
    double reach = INFINITY;
    nearest.visit(x.data(), [&](Index m, double box_distance) {
      if (box_distance > reach) return false;
      const mortar::FaceNodes& mf = surfaces.master_faces[m];
      for (int l = 0; l < mf.n_nodes(); ++l)
        reach = std::min(reach, (Eigen::Map<const Vec3>(&coordinates[3 * mf.nodes[l]]) - x).norm());
      const Index candidate[1] = {m};
      const MasterPoint mp = nearest_master_point(surfaces.master_faces, candidate, coordinates, x);
      if (mp.face >= 0 && mp.inside && (best.face < 0 || mp.distance < best.distance)) {
        best = mp;
        reach = std::min(reach, mp.distance);
      }
      return true;
    });
    if (best.face < 0) continue;
    const mortar::FaceNodes& mf = surfaces.master_faces[best.face];
    const mortar::Face<double> face = mortar::gather_face(mf, coordinates);
    std::array<double, fem::max_face_nodes> N{};
    fem::shape_values(mf.type, best.xi, N.data());
    Vec3 n = Vec3::Zero();
    for (int l = 0; l < mf.n_nodes(); ++l) n += N[l] * normals.normals[normals.find(mf.nodes[l])];
    GeometricGap& g = out[static_cast<std::size_t>(j)];
    g.face = best.face;
    g.point = mortar::face_point(face, best.xi);
    g.normal = n.normalized();
    g.distance = g.normal.dot(x - g.point);
  }
  return out;
}

bool sides_face_each_other(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           double tolerance, int nearest) {
  if (surfaces.master_faces.empty()) return false;
  const mortar::NearestFaces tree(surfaces.master_faces, coordinates);
  const auto centre = [&](const mortar::FaceNodes& f, Vec3& c, Vec3& n) {
    const mortar::Face<double> face = mortar::gather_face(f, coordinates);
    double xi[2] = {0.0, 0.0};
    if (fem::shape(f.type) == fem::Shape::triangle) xi[0] = xi[1] = 1.0 / 3.0;
    c = mortar::face_point(face, xi);
    n = mortar::face_centre_normal(face);
  };
  for (const mortar::FaceNodes& sf : surfaces.slave_faces) {
    Vec3 cs, ns;
    centre(sf, cs, ns);
    bool facing = false;
    int visited = 0;
    tree.visit(cs.data(), [&](Index m, double) {
      Vec3 cm, nm;
      centre(surfaces.master_faces[m], cm, nm);
      facing = ns.dot(nm) < 0.0 && (cm - cs).dot(ns) > -tolerance && (cs - cm).dot(nm) > -tolerance;
      return !facing && ++visited < nearest;
    });
    if (facing) return true;
  }
  return false;
}

}  // namespace mortise::contact
