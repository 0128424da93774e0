#include "mortise/problem/output_fields.h"

#include <algorithm>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "mortise/base/suggest.h"
#include "mortise/mechanics/material.h"
#include "mortise/problem/stress_strain.h"

namespace mortise::problem {

namespace {

std::span<const double> view(const fem::Vector& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

bool contains(std::span<const std::string_view> names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// displacement (point, 3) and reaction_force (point, 3: nonzero at prescribed dofs only).
class KinematicFields final : public FieldProducer {
 public:
  static std::vector<std::string_view> field_names() { return {"displacement", "reaction_force"}; }
  std::vector<std::string_view> names() const override { return field_names(); }
  void produce(const FieldContext& ctx, std::span<const std::string_view> wanted,
               std::vector<output::Field>& out) override {
    if (contains(wanted, "displacement"))
      out.push_back(output::point_field("displacement", 3, view(ctx.u)));
    if (contains(wanted, "reaction_force"))
      out.push_back(output::point_field("reaction_force", 3, view(ctx.reactions)));
  }
};

/// Stresses and strains: at the nodes (recovered, StressStrainRecovery) cauchy_stress,
/// principal_stress (largest first), von_mises_stress, strain; per cell (volume averages)
/// cell_cauchy_stress, von_mises, cell_strain. "cell_": Exodus shares one name space between
/// nodal and element variables, and both formats use the same names.
class StressStrainFieldsProducer final : public FieldProducer {
 public:
  StressStrainFieldsProducer(const SolidModel& model, fem::NodalRecovery method)
      : model_(model), method_(method) {}
  static std::vector<std::string_view> field_names() {
    return {"cauchy_stress",      "principal_stress", "von_mises_stress", "strain",
            "cell_cauchy_stress", "von_mises",        "cell_strain"};
  }
  std::vector<std::string_view> names() const override { return field_names(); }
  void produce(const FieldContext& ctx, std::span<const std::string_view> wanted,
               std::vector<output::Field>& out) override {
    if (wanted.empty()) return;
    // The mass matrix is built at the first output, not when the run is set up.
    if (!recovery_) recovery_ = std::make_unique<StressStrainRecovery>(model_, method_);
    const bool strain = contains(wanted, "strain") || contains(wanted, "cell_strain");
    recovery_->compute(ctx.u, fields_, strain);
    const std::size_t n_nodes = fields_.nodal_stress.size() / 6;
    const std::size_t n_cells = fields_.cell_stress.size() / 6;
    principal_.resize(3 * n_nodes);
    nodal_vm_.resize(n_nodes);
    for (std::size_t n = 0; n < n_nodes; ++n) {
      const double* v = &fields_.nodal_stress[6 * n];
      Mat3 sigma;
      sigma << v[0], v[3], v[5], v[3], v[1], v[4], v[5], v[4], v[2];
      const Vec3 ev =
          Eigen::SelfAdjointEigenSolver<Mat3>(sigma, Eigen::EigenvaluesOnly).eigenvalues();
      for (int k = 0; k < 3; ++k) principal_[3 * n + k] = ev[2 - k];
      nodal_vm_[n] = mechanics::von_mises(Eigen::Map<const Voigt6>(v));
    }
    cell_vm_.resize(n_cells);
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_vm_[c] = mechanics::von_mises(Eigen::Map<const Voigt6>(&fields_.cell_stress[6 * c]));
    for (std::string_view name : names()) {
      if (!contains(wanted, name)) continue;
      if (name == "cauchy_stress")
        out.push_back(output::point_field("cauchy_stress", 6, fields_.nodal_stress));
      if (name == "principal_stress") {
        out.push_back(output::point_field("principal_stress", 3, principal_));
        out.back().components = {"1", "2", "3"};
      }
      if (name == "von_mises_stress")
        out.push_back(output::point_field("von_mises_stress", 1, nodal_vm_));
      if (name == "strain") out.push_back(output::point_field("strain", 6, fields_.nodal_strain));
      if (name == "cell_cauchy_stress")
        out.push_back(output::cell_field("cell_cauchy_stress", 6, fields_.cell_stress));
      if (name == "von_mises") out.push_back(output::cell_field("von_mises", 1, cell_vm_));
      if (name == "cell_strain")
        out.push_back(output::cell_field("cell_strain", 6, fields_.cell_strain));
    }
  }

 private:
  const SolidModel& model_;
  fem::NodalRecovery method_;
  std::unique_ptr<StressStrainRecovery> recovery_;
  StressStrainFields fields_;
  std::vector<double> principal_, nodal_vm_, cell_vm_;
};

/// block (the block id) and body (1-based index of the body), per cell; their names are written
/// as field data (ResultWriter: "block <id>: <name>", "body <k>: <name>").
class IdFields final : public FieldProducer {
 public:
  IdFields(const input::ProblemConfig& config, const mesh::Mesh& mesh) {
    std::vector<std::int32_t> body_of_block(mesh.blocks.size(), 0);
    for (std::size_t k = 0; k < config.bodies.size(); ++k)
      for (const input::Reference& ref : config.bodies[k].blocks)
        if (const mesh::Block* block = mesh.find_block(ref.name))
          body_of_block[block - mesh.blocks.data()] = static_cast<std::int32_t>(k + 1);
    for (std::size_t b = 0; b < mesh.blocks.size(); ++b)
      for (Index c = 0; c < mesh.blocks[b].n_cells(); ++c) {
        block_ids_.push_back(mesh.blocks[b].id);
        body_ids_.push_back(body_of_block[b]);
      }
  }
  static std::vector<std::string_view> field_names() { return {"block", "body"}; }
  std::vector<std::string_view> names() const override { return field_names(); }
  void produce(const FieldContext&, std::span<const std::string_view> wanted,
               std::vector<output::Field>& out) override {
    if (contains(wanted, "block"))
      out.push_back(output::cell_field("block", 1, std::span<const std::int32_t>(block_ids_)));
    if (contains(wanted, "body"))
      out.push_back(output::cell_field("body", 1, std::span<const std::int32_t>(body_ids_)));
  }

 private:
  std::vector<std::int32_t> block_ids_, body_ids_;
};

/// lagrange_multiplier (point, 3): the tied interfaces' multipliers at their slave nodes (each
/// interface also writes its own surface output, interface_output.h).
class MultiplierFields final : public FieldProducer {
 public:
  explicit MultiplierFields(bool enabled) : enabled_(enabled) {}
  static std::vector<std::string_view> field_names() { return {"lagrange_multiplier"}; }
  std::vector<std::string_view> names() const override { return field_names(); }
  void produce(const FieldContext& ctx, std::span<const std::string_view> wanted,
               std::vector<output::Field>& out) override {
    if (!enabled_ || !contains(wanted, "lagrange_multiplier")) return;
    if (ctx.multipliers.empty()) {
      zero_.assign(static_cast<std::size_t>(ctx.u.size()), 0.0);
      out.push_back(output::point_field("lagrange_multiplier", 3, zero_));
    } else {
      out.push_back(output::point_field("lagrange_multiplier", 3, ctx.multipliers));
    }
  }

 private:
  bool enabled_;
  std::vector<double> zero_;
};

}  // namespace

std::vector<std::unique_ptr<FieldProducer>> make_field_producers(const input::ProblemConfig& config,
                                                                 const mesh::Mesh& mesh,
                                                                 const SolidModel& model,
                                                                 bool has_multipliers) {
  std::vector<std::unique_ptr<FieldProducer>> producers;
  producers.push_back(std::make_unique<KinematicFields>());
  producers.push_back(
      std::make_unique<StressStrainFieldsProducer>(model, config.output.stress_recovery));
  producers.push_back(std::make_unique<IdFields>(config, mesh));
  producers.push_back(std::make_unique<MultiplierFields>(has_multipliers));
  return producers;
}

std::vector<std::string_view> output_field_names() {
  // In the order of make_field_producers.
  std::vector<std::string_view> names;
  for (const auto& p : {KinematicFields::field_names(), StressStrainFieldsProducer::field_names(),
                        IdFields::field_names(), MultiplierFields::field_names()})
    names.insert(names.end(), p.begin(), p.end());
  return names;
}

void validate_output_fields(const input::OutputConfig& output) {
  const std::vector<std::string_view> known = output_field_names();
  for (const input::Reference& f : output.fields)
    if (!contains(known, f.name)) {
      const std::vector<std::string> candidates(known.begin(), known.end());
      throw InputError(
          f.where, f.key_path,
          fmt::format("unknown output field '{}'{}", f.name, suggestion(f.name, candidates)));
    }
}

FieldSet::FieldSet(std::vector<std::unique_ptr<FieldProducer>> producers,
                   const input::OutputConfig& output)
    : producers_(std::move(producers)) {
  validate_output_fields(output);
  for (const auto& p : producers_) {
    std::vector<std::string_view> wanted;
    for (std::string_view name : p->names())
      if (output.fields.empty() ||
          std::any_of(output.fields.begin(), output.fields.end(),
                      [&](const input::Reference& f) { return f.name == name; }))
        wanted.push_back(name);
    wanted_.push_back(std::move(wanted));
  }
}

const std::vector<output::Field>& FieldSet::produce(const FieldContext& ctx) {
  fields_.clear();
  for (std::size_t p = 0; p < producers_.size(); ++p)
    producers_[p]->produce(ctx, wanted_[p], fields_);
  return fields_;
}

}  // namespace mortise::problem
