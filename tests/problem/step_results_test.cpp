// The force balance of a step: sums of loads, reactions and interface forces, the scales and the
// relative error against the run's reference.
#include "mortise/problem/step_results.h"

#include <gtest/gtest.h>

namespace mortise::problem {
namespace {

TEST(StepResults, BalanceSumsTheNodalForcesAndMeasuresAgainstTheLargerScale) {
  // Three nodes: a load of (0, 0, -2) + (0, 0, -1), reactions (0, 0, 3) minus a round-off.
  fem::Vector applied = fem::Vector::Zero(9), reactions = fem::Vector::Zero(9),
              interfaces = fem::Vector::Zero(9);
  applied[2] = -2.0;
  applied[5] = -1.0;
  reactions[8] = 3.0 - 3e-12;
  interfaces[3] = 4.0;  // an interface's pair of forces: sums to zero
  interfaces[6] = -4.0;
  const Equilibrium e = balance(reactions, applied, interfaces);
  EXPECT_EQ(e.applied, Vec3(0, 0, -3));
  EXPECT_NEAR(e.reactions.z(), 3.0, 1e-11);
  EXPECT_EQ(e.interfaces, Vec3::Zero());
  EXPECT_DOUBLE_EQ(e.force_scale, 3.0);  // max(|2| + |1|, |3|)
  EXPECT_NEAR(e.imbalance, 3e-12, 1e-15);
  EXPECT_NEAR(e.error, 1e-12, 1e-15);
  // A step whose forces are smaller than the run's earlier ones is measured against those.
  const Equilibrium later = balance(reactions, applied, interfaces, 300.0);
  EXPECT_DOUBLE_EQ(later.reference_scale, 300.0);
  EXPECT_NEAR(later.error, 1e-14, 1e-17);
  // Nothing loaded or held: no error.
  const fem::Vector zero = fem::Vector::Zero(9);
  EXPECT_EQ(balance(zero, zero, zero).error, 0.0);
}

}  // namespace
}  // namespace mortise::problem
