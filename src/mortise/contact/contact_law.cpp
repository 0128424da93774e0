#include "mortise/contact/contact_law.h"

namespace mortise::contact {

void FrictionlessLaw::rows(const ContactGeometry& g, Index j, const Vec3& z, double c, bool active,
                           NodeRows& out) {
  for (LawRow& r : out.row) {
    r.b.clear();
    r.a.setZero();
  }
  if (!active) {
    // z = 0, one row per component.
    for (int k = 0; k < 3; ++k) {
      LawRow& r = out.row[k];
      r.kind = LawRow::Kind::multiplier;
      r.a[k] = 1.0;
      r.R = z[k];
    }
    return;
  }
  // Normal: c g = 0.
  LawRow& normal = out.row[0];
  normal.kind = LawRow::Kind::gap;
  normal.R = c * g.gap[j];
  const SparseRow& dg = g.dgap[j];
  for (std::size_t k = 0; k < dg.dof.size(); ++k) normal.b.add(dg.dof[k], c * dg.value[k]);
  // Tangential: t_k . z = 0, through the frame's derivatives.
  for (int k = 1; k <= 2; ++k) {
    LawRow& r = out.row[k];
    r.kind = LawRow::Kind::multiplier;
    const Vec3& t = k == 1 ? g.frame[j].t1 : g.frame[j].t2;
    r.a = t;
    r.R = t.dot(z);
    for (const ContactGeometry::FrameDerivative& d : g.dframe[j]) {
      const Mat3& dt = k == 1 ? d.dt1 : d.dt2;
      const Eigen::RowVector3d zdt = z.transpose() * dt;
      for (int b = 0; b < 3; ++b)
        if (zdt[b] != 0.0) r.b.add(3 * d.node + b, zdt[b]);
    }
  }
}

}  // namespace mortise::contact
