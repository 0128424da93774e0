#pragma once
// The fields of the results (the volume mesh's VTU and Exodus output), each computed by a
// producer that owns its values: one place per field. `output.fields` in the input selects
// among them; the default is all.
//
// To add a field: give a producer its name in `names()` and compute it in `produce()` (or add a
// producer to make_field_producers()); document it in docs/output.md.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/fem/sparsity.h"
#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/output/field.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

/// What the producers read at one output time (a converged step, or the reference frame t = 0
/// with zero displacement).
struct FieldContext {
  double time = 0;
  const fem::Vector& u;
  const fem::Vector& reactions;
  std::span<const double> multipliers;  ///< 3 per node; empty without tied interfaces
};

class FieldProducer {
 public:
  virtual ~FieldProducer() = default;
  /// The fields it writes, in output order.
  virtual std::vector<std::string_view> names() const = 0;
  /// Computes the fields named in `wanted` (a subset of names()) at `ctx` and appends them to
  /// `out`. The fields view storage of the producer, valid until its next produce().
  virtual void produce(const FieldContext& ctx, std::span<const std::string_view> wanted,
                       std::vector<output::Field>& out) = 0;
};

/// The producers of a problem, in output order: displacement, stresses and strains, reactions,
/// block and body ids, interface multipliers (when the problem has tied interfaces).
std::vector<std::unique_ptr<FieldProducer>> make_field_producers(const input::ProblemConfig& config,
                                                                 const mesh::Mesh& mesh,
                                                                 const SolidModel& model,
                                                                 bool has_multipliers);

/// Every field name a producer can write (the vocabulary of `output.fields`).
std::vector<std::string_view> output_field_names();

/// Throws InputError (at the entry of `output.fields`) for a name that no producer writes, with
/// a suggestion.
void validate_output_fields(const input::OutputConfig& output);

/// Every field of `producers` selected by `output.fields` (all when it is empty), at ctx.
class FieldSet {
 public:
  FieldSet(std::vector<std::unique_ptr<FieldProducer>> producers,
           const input::OutputConfig& output);
  /// The fields at ctx (views valid until the next call).
  const std::vector<output::Field>& produce(const FieldContext& ctx);

 private:
  std::vector<std::unique_ptr<FieldProducer>> producers_;
  std::vector<std::vector<std::string_view>> wanted_;  ///< per producer
  std::vector<output::Field> fields_;
};

}  // namespace mortise::problem
