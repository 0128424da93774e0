#include "mortise/input/input_reader.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "mortise/input/yaml_node.h"
#include "mortise/mechanics/material_registry.h"

namespace mortise::input {

namespace {

namespace fs = std::filesystem;

/// What every section parser may need: where relative paths start, and what was parsed before.
struct Context {
  fs::path base_directory;
  const ProblemConfig* config = nullptr;  ///< sections parsed so far
};

fs::path resolve(const fs::path& base_directory, const std::string& path) {
  const fs::path p(path);
  return fs::absolute(p.is_absolute() ? p : base_directory / p).lexically_normal();
}

Reference to_reference(const YamlNode& node) {
  std::string name = node.as_string();
  if (name.empty()) node.error("expected a name, got an empty string");
  return {std::move(name), node.where(), node.path()};
}

/// A name of an existing config item (material, body), as an index.
template <typename Item>
std::size_t index_of(const Reference& ref, const std::vector<Item>& items, std::string_view what) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == ref.name) return i;
    names.push_back(items[i].name);
  }
  throw InputError(ref.where, ref.key_path,
                   fmt::format("no {} named '{}'{}", what, ref.name, suggestion(ref.name, names)));
}

/// With named mesh parts, block and set names must start with "<part>.".
void check_part_prefix(const Reference& ref, const ProblemConfig& config) {
  const std::vector<MeshPart>& parts = config.mesh;
  if (parts.empty() || (parts.size() == 1 && parts[0].name.empty())) return;
  for (const DerivedSet& d : config.sets)
    if (d.name == ref.name) return;  // a derived set may take any name
  std::vector<std::string> names;
  for (const MeshPart& part : parts) {
    if (ref.name.size() > part.name.size() + 1 && ref.name.starts_with(part.name) &&
        ref.name[part.name.size()] == '.')
      return;
    names.push_back(part.name);
  }
  const std::string prefix = ref.name.substr(0, ref.name.find('.'));
  const auto match = closest_match(prefix, names);
  throw InputError(ref.where, ref.key_path,
                   fmt::format("'{}' names no mesh part: blocks and sets are written "
                               "'<part>.<name>' and the parts are {}{}",
                               ref.name, fmt::join(names, ", "),
                               match ? fmt::format("; did you mean '{}'?", *match) : ""));
}

// ---------------------------------------------------------------------------------------------
// values

ScalarFunction parse_table(const YamlNode& node) {
  const std::vector<YamlNode> rows = node.elements();
  if (rows.empty()) node.error("a table needs at least one [t, value] row");
  std::vector<double> times, values;
  for (const YamlNode& row : rows) {
    if (!row.is_sequence() || row.node().size() != 2)
      row.error(fmt::format("expected a row [t, value], got {}", row.describe()));
    const std::vector<YamlNode> pair = row.elements();
    const double t = pair[0].as_double();
    if (!times.empty() && t <= times.back())
      row.error(fmt::format("table times must be strictly increasing: t = {} follows t = {}", t,
                            times.back()));
    times.push_back(t);
    values.push_back(pair[1].as_double());
  }
  return ScalarFunction::table(std::move(times), std::move(values));
}

/// number | {table: [[t, v], ...]} | {expression: "..."}; ramp (bool) only for numbers.
PrescribedValue parse_value(const YamlNode& node, const std::optional<YamlNode>& ramp) {
  if (node.is_scalar()) {
    double number = 0.0;
    if (!YAML::convert<double>::decode(node.node(), number))
      node.error(
          fmt::format("expected a number, {{table: [[t, value], ...]}} or {{expression: "
                      "\"...\"}}, got {}",
                      node.describe()));
    PrescribedValue v{ScalarFunction::constant(node.as_double()), true};
    if (ramp) v.scaled_by_load_factor = ramp->as_bool();
    return v;
  }
  if (!node.is_map())
    node.error(fmt::format(
        "expected a number, {{table: [[t, value], ...]}} or {{expression: \"...\"}}, got {}",
        node.describe()));
  if (ramp && ramp->as_bool())
    ramp->error("'ramp' applies to plain numbers only: a table or expression is used as given");
  const YamlMap map(node, {"table", "expression"}, "a value");
  if (map.has("table") == map.has("expression"))
    node.error("give exactly one of 'table' or 'expression'");
  if (auto table = map.get("table")) return {parse_table(*table), false};
  const YamlNode text = map.required("expression");
  try {
    return {ScalarFunction::expression(text.as_string()), false};
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    text.error(e.what());
  }
}

std::array<PrescribedValue, 3> parse_vector_value(const YamlNode& node,
                                                  const std::optional<YamlNode>& ramp) {
  if (!node.is_sequence() || node.node().size() != 3)
    node.error(fmt::format("expected a list of 3 values [x, y, z], got {}", node.describe()));
  const std::vector<YamlNode> items = node.elements();
  std::array<PrescribedValue, 3> out;
  for (int i = 0; i < 3; ++i)
    out[i] = parse_value(items[i], items[i].is_scalar() ? ramp : std::nullopt);
  return out;
}

// ---------------------------------------------------------------------------------------------
// mesh

Vec3 parse_factors(const YamlNode& node) {
  const Vec3 f = node.is_scalar() ? Vec3::Constant(node.as_double()) : node.as_vec3();
  if ((f.array() <= 0.0).any()) node.error("scale factors must be positive");
  return f;
}

Transform parse_transform(const YamlNode& node) {
  const YamlMap map(node, {"translate", "rotate", "scale"}, "a transform");
  if (map.has("translate") + map.has("rotate") + map.has("scale") != 1)
    node.error(
        "a transform is exactly one of {translate: [dx, dy, dz]}, {rotate: {...}} or "
        "{scale: ...}");
  if (auto t = map.get("translate")) return Translate{t->as_vec3()};
  if (auto s = map.get("scale")) {
    if (s->is_map()) {
      const YamlMap scale(*s, {"factors", "point"}, "a scale");
      return Scale{parse_factors(scale.required("factors")),
                   scale.has("point") ? scale.get("point")->as_vec3() : Vec3::Zero()};
    }
    return Scale{parse_factors(*s), Vec3::Zero()};
  }
  const YamlMap rotate(map.required("rotate"), {"axis", "angle", "point"}, "a rotation");
  const YamlNode axis_node = rotate.required("axis");
  const Vec3 axis = axis_node.as_vec3();
  if (axis.norm() == 0.0) axis_node.error("the rotation axis must not be zero");
  return Rotate{axis.normalized(), rotate.required("angle").as_double(),
                rotate.has("point") ? rotate.get("point")->as_vec3() : Vec3::Zero()};
}

BoxMesh parse_box(const YamlNode& node) {
  if (node.is_map() && node.node()["transforms"])
    YamlNode(node.node()["transforms"], node.path() + ".transforms", node.file())
        .error("'transforms' belongs to the mesh part (next to 'box'), not inside the box");
  const YamlMap map(node, {"min", "max", "divisions", "element"}, "a box");
  BoxMesh box;
  box.min = map.required("min").as_vec3();
  const YamlNode max_node = map.required("max");
  box.max = max_node.as_vec3();
  if ((box.max.array() <= box.min.array()).any())
    max_node.error(fmt::format("max [{}, {}, {}] must exceed min [{}, {}, {}] in every coordinate",
                               box.max.x(), box.max.y(), box.max.z(), box.min.x(), box.min.y(),
                               box.min.z()));
  if (auto divisions = map.get("divisions")) {
    if (!divisions->is_sequence() || divisions->node().size() != 3)
      divisions->error(
          fmt::format("expected a list of 3 positive integers, got {}", divisions->describe()));
    const std::vector<YamlNode> items = divisions->elements();
    for (int i = 0; i < 3; ++i) {
      box.divisions[i] = items[i].as_int();
      if (box.divisions[i] < 1)
        items[i].error(
            fmt::format("divisions must be positive integers, got {}", box.divisions[i]));
    }
  }
  if (auto element = map.get("element")) {
    const std::string s = element->as_string();
    const auto type = fem::cell_type_from_name(s);
    std::vector<std::string> volume_names;
    for (fem::CellType t : fem::all_cell_types)
      if (fem::dimension(t) == 3) volume_names.emplace_back(fem::name(t));
    if (!type || fem::dimension(*type) != 3)
      element->error(
          fmt::format("unknown volume element type '{}'{}", s, suggestion(s, volume_names)));
    box.element = *type;
  }
  return box;
}

MeshFile parse_mesh_file(const YamlMap& part, const Context& context) {
  const YamlNode file_node = part.required("file");
  MeshFile file;
  file.path = resolve(context.base_directory, file_node.as_string());
  const std::string ext = file.path.extension().string();
  if (ext == ".msh")
    file.format = MeshFileFormat::gmsh_msh;
  else if (ext == ".geo")
    file.format = MeshFileFormat::gmsh_geo;
  else if (ext == ".exo" || ext == ".e" || ext == ".ex2")
    file.format = MeshFileFormat::exodus;
  else
    file_node.error(
        fmt::format("unknown mesh file type '{}' (expected .msh, .geo, .exo or .e)", ext));
  std::error_code ignored;
  if (!fs::is_regular_file(file.path, ignored))
    file_node.error(fmt::format("mesh file '{}' does not exist", file.path.string()));
  for (const char* key : {"order", "size", "size_factor", "elements", "serendipity"})
    if (auto option = part.get(key); option && file.format != MeshFileFormat::gmsh_geo)
      option->error(fmt::format("'{}' applies to .geo files only", key));
  if (auto elements = part.get("elements")) {
    const std::string e = elements->as_string();
    if (e == "as_file")
      file.elements = meshio::GmshVolumeElements::as_file;
    else if (e == "tetrahedra")
      file.elements = meshio::GmshVolumeElements::tetrahedra;
    else if (e == "hexahedra")
      file.elements = meshio::GmshVolumeElements::hexahedra;
    else
      elements->error(fmt::format(
          "unknown volume elements '{}'{}", e,
          suggestion(e, std::vector<std::string>{"as_file", "tetrahedra", "hexahedra"})));
  }
  if (auto order = part.get("order")) {
    file.order = order->as_int();
    if (file.order != 1 && file.order != 2)
      order->error(fmt::format("element order must be 1 or 2, got {}", file.order));
  }
  if (auto serendipity = part.get("serendipity")) {
    file.serendipity = serendipity->as_bool();
    if (file.serendipity && file.order != 2)
      serendipity->error("'serendipity' applies to second-order meshes (order: 2)");
  }
  if (auto size = part.get("size")) {
    file.size = size->as_double();
    if (*file.size <= 0.0)
      size->error(fmt::format("mesh size must be positive, got {}", *file.size));
  }
  if (auto factor = part.get("size_factor")) {
    file.size_factor = factor->as_double();
    if (!(file.size_factor > 0.0))
      factor->error(fmt::format("size_factor must be positive, got {}", file.size_factor));
  }
  return file;
}

MeshPart parse_mesh_part(const YamlNode& node, bool name_required, const Context& context) {
  const YamlMap map(node,
                    {"name", "box", "file", "order", "size", "size_factor", "elements",
                     "serendipity", "transforms", "blocks"},
                    "a mesh part");
  MeshPart part;
  part.where = node.where();
  if (name_required) map.required("name");
  if (auto name = map.get("name")) {
    part.name = name->as_string();
    if (part.name.empty() || part.name.find('.') != std::string::npos)
      name->error(
          fmt::format("a part name must be non-empty and contain no '.', got '{}'", part.name));
  }
  if (map.has("box") == map.has("file")) node.error("give exactly one of 'box' or 'file'");
  if (auto blocks = map.get("blocks")) {
    if (map.has("box")) blocks->error("'blocks' selects blocks of a mesh file; a box has one");
    if (blocks->is_scalar()) {
      part.blocks.push_back(to_reference(*blocks));
    } else {
      for (const YamlNode& b : blocks->elements()) part.blocks.push_back(to_reference(b));
      if (part.blocks.empty()) blocks->error("give at least one block name");
    }
  }
  if (auto box = map.get("box")) {
    for (const char* key : {"order", "size", "size_factor", "elements", "serendipity"})
      if (auto option = map.get(key))
        option->error(fmt::format("'{}' applies to .geo files only", key));
    part.source = parse_box(*box);
  } else {
    part.source = parse_mesh_file(map, context);
  }
  if (auto transforms = map.get("transforms"))
    for (const YamlNode& t : transforms->elements()) part.transforms.push_back(parse_transform(t));
  return part;
}

std::vector<MeshPart> parse_mesh(const YamlNode& node, const Context& context) {
  if (node.is_map()) return {parse_mesh_part(node, false, context)};
  if (!node.is_sequence() || node.node().size() == 0)
    node.error(fmt::format("expected a mesh part (a mapping) or a non-empty list of parts, got {}",
                           node.describe()));
  const std::vector<YamlNode> items = node.elements();
  std::vector<MeshPart> parts;
  for (const YamlNode& item : items) {
    parts.push_back(parse_mesh_part(item, items.size() > 1, context));
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      if (parts[i].name == parts.back().name)
        item.error(fmt::format("mesh part name '{}' is used twice", parts.back().name));
  }
  return parts;
}

std::vector<DerivedSet> parse_sets(const YamlNode& node, const Context& context) {
  std::vector<DerivedSet> sets;
  for (const YamlNode& item : node.elements()) {
    const YamlMap map(item, {"name", "from", "inside", "outside"}, "a derived set");
    DerivedSet d;
    d.where = item.where();
    d.name = map.required("name").as_string();
    if (d.name.empty()) map.get("name")->error("a set name must not be empty");
    for (const DerivedSet& other : sets)
      if (other.name == d.name)
        map.get("name")->error(fmt::format("set '{}' is defined twice", d.name));
    d.from = to_reference(map.required("from"));
    check_part_prefix(d.from, *context.config);
    if (map.has("inside") == map.has("outside"))
      item.error("give exactly one of 'inside' or 'outside' (a box {min: [..], max: [..]})");
    d.inside = map.has("inside");
    const YamlMap box(*map.get(d.inside ? "inside" : "outside"), {"min", "max"}, "a box");
    d.min = box.required("min").as_vec3();
    const YamlNode max_node = box.required("max");
    d.max = max_node.as_vec3();
    if ((d.max.array() < d.min.array()).any())
      max_node.error("max must not be below min in any coordinate");
    sets.push_back(std::move(d));
  }
  return sets;
}

// ---------------------------------------------------------------------------------------------
// materials, bodies

std::vector<NamedMaterial> parse_materials(const YamlNode& node) {
  std::vector<NamedMaterial> materials;
  std::vector<std::string> law_names;
  for (const mechanics::MaterialLaw* law : mechanics::material_laws())
    law_names.emplace_back(law->name());
  for (const auto& [key, value] : named_entries(node, "materials (name: {model, parameters})")) {
    if (!value.is_map())
      value.error(
          fmt::format("expected a material (a mapping with 'model' and its parameters), "
                      "got {}",
                      value.describe()));
    const YAML::Node model_yaml = value.node()["model"];
    if (!model_yaml)
      throw InputError(
          value.where(), value.path() + ".model",
          fmt::format("missing required key 'model' (one of: {})", fmt::join(law_names, ", ")));
    const YamlNode model_node = value.child(model_yaml, "model");
    const std::string model = model_node.as_string();
    const mechanics::MaterialLaw* law = mechanics::find_material_law(model);
    if (!law)
      model_node.error(
          fmt::format("unknown material model '{}'{}", model, suggestion(model, law_names)));
    std::vector<std::string> keys = {"model"};
    for (const mechanics::MaterialParameter& p : law->parameters()) keys.emplace_back(p.key);
    const YamlMap map(value, keys, fmt::format("a {} material", law->name()));
    NamedMaterial m;
    m.name = key.node().Scalar();
    m.where = key.where();
    m.material.law = law;
    const auto params = law->parameters();
    for (std::size_t i = 0; i < params.size(); ++i) {
      const YamlNode v = map.required(params[i].key);
      const double x = v.as_double();
      if (!params[i].admits(x))
        v.error(fmt::format("{} {} {}, got {}", params[i].meaning, params[i].key,
                            params[i].requirement(), x));
      m.material.values[i] = x;
    }
    try {
      law->prepare(m.material);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      value.error(e.what());
    }
    materials.push_back(std::move(m));
  }
  if (materials.empty()) node.error("define at least one material");
  return materials;
}

std::vector<Body> parse_bodies(const YamlNode& node, const Context& context) {
  const ProblemConfig& config = *context.config;
  std::vector<Body> bodies;
  for (const auto& [key, value] : named_entries(node, "bodies (name: {blocks, material})")) {
    const YamlMap map(value, {"blocks", "material"}, "a body");
    Body body;
    body.name = key.node().Scalar();
    body.where = key.where();
    const YamlNode blocks = map.required("blocks");
    if (blocks.is_scalar()) {
      body.blocks.push_back(to_reference(blocks));
    } else {
      for (const YamlNode& b : blocks.elements()) body.blocks.push_back(to_reference(b));
      if (body.blocks.empty()) blocks.error("a body needs at least one block");
    }
    for (const Reference& block : body.blocks) {
      check_part_prefix(block, config);
      for (const Body& other : bodies)
        for (const Reference& taken : other.blocks)
          if (taken.name == block.name)
            throw InputError(
                block.where, block.key_path,
                fmt::format("block '{}' already belongs to body '{}'", block.name, other.name));
    }
    body.material = to_reference(map.required("material"));
    body.material_index = index_of(body.material, config.materials, "material");
    bodies.push_back(std::move(body));
  }
  if (bodies.empty()) node.error("define at least one body");
  return bodies;
}

// ---------------------------------------------------------------------------------------------
// boundary conditions, loads

std::array<bool, 3> parse_components(const YamlNode& node) {
  if (!node.is_sequence() || node.node().size() == 0)
    node.error(fmt::format("expected a non-empty list of x, y, z, got {}", node.describe()));
  std::array<bool, 3> on = {false, false, false};
  for (const YamlNode& item : node.elements()) {
    const std::string c = item.as_string();
    const int axis = c == "x" ? 0 : c == "y" ? 1 : c == "z" ? 2 : -1;
    if (axis < 0) item.error(fmt::format("unknown component '{}'; expected x, y or z", c));
    if (on[axis]) item.error(fmt::format("component '{}' is given twice", c));
    on[axis] = true;
  }
  return on;
}

std::vector<DirichletCondition> parse_boundary_conditions(const YamlNode& node,
                                                          const Context& context) {
  std::vector<DirichletCondition> conditions;
  for (const YamlNode& item : node.elements()) {
    const YamlMap map(item, {"set", "components", "value", "ramp"}, "a boundary condition");
    DirichletCondition bc;
    bc.where = item.where();
    bc.set = to_reference(map.required("set"));
    check_part_prefix(bc.set, *context.config);
    bc.components = parse_components(map.required("components"));
    bc.value = parse_value(map.required("value"), map.get("ramp"));
    conditions.push_back(std::move(bc));
  }
  return conditions;
}

Load parse_load(const YamlNode& node, const Context& context) {
  if (!node.is_map())
    node.error(fmt::format("expected a load (a mapping), got {}", node.describe()));
  const YAML::Node type_yaml = node.node()["type"];
  if (!type_yaml)
    throw InputError(node.where(), node.path() + ".type",
                     "missing required key 'type' (pressure, traction or body_force)");
  const YamlNode type_node = node.child(type_yaml, "type");
  const std::string type = type_node.as_string();
  Load load;
  load.where = node.where();
  if (type == "pressure") {
    const YamlMap map(node, {"type", "side_set", "value", "follower", "ramp"}, "a pressure load");
    PressureLoad p;
    p.side_set = to_reference(map.required("side_set"));
    check_part_prefix(p.side_set, *context.config);
    p.value = parse_value(map.required("value"), map.get("ramp"));
    p.follower = map.get_bool("follower", true);
    load.kind = std::move(p);
  } else if (type == "traction") {
    const YamlMap map(node, {"type", "side_set", "vector", "ramp"}, "a traction load");
    TractionLoad t;
    t.side_set = to_reference(map.required("side_set"));
    check_part_prefix(t.side_set, *context.config);
    t.vector = parse_vector_value(map.required("vector"), map.get("ramp"));
    load.kind = std::move(t);
  } else if (type == "body_force") {
    const YamlMap map(node, {"type", "body", "vector", "ramp"}, "a body force");
    BodyForceLoad b;
    b.body = to_reference(map.required("body"));
    b.body_index = index_of(b.body, context.config->bodies, "body");
    b.vector = parse_vector_value(map.required("vector"), map.get("ramp"));
    load.kind = std::move(b);
  } else {
    const std::vector<std::string> types = {"pressure", "traction", "body_force"};
    type_node.error(fmt::format("unknown load type '{}'{}", type, suggestion(type, types)));
  }
  return load;
}

std::vector<Load> parse_loads(const YamlNode& node, const Context& context) {
  std::vector<Load> loads;
  for (const YamlNode& item : node.elements()) loads.push_back(parse_load(item, context));
  return loads;
}

// ---------------------------------------------------------------------------------------------
// steps, solver, output

StepsConfig parse_steps(const YamlNode& node) {
  const YamlMap map(node, {"end_time", "n_steps", "times", "max_cutbacks", "predictor"}, "steps");
  StepsConfig steps;
  if (auto times = map.get("times")) {
    for (const char* key : {"end_time", "n_steps"})
      if (auto other = map.get(key))
        other->error(fmt::format("give either 'times' or 'end_time'/'n_steps', not both"));
    steps.times.clear();
    for (const YamlNode& item : times->elements()) {
      const double t = item.as_double();
      if (t <= 0.0) item.error(fmt::format("step times must be positive, got {}", t));
      if (!steps.times.empty() && t <= steps.times.back())
        item.error(fmt::format("step times must be strictly increasing: {} follows {}", t,
                               steps.times.back()));
      steps.times.push_back(t);
    }
    if (steps.times.empty()) times->error("give at least one step time");
  } else {
    const double end_time = map.get_double("end_time", 1.0);
    if (end_time <= 0.0)
      map.get("end_time")->error(fmt::format("end_time must be positive, got {}", end_time));
    const int n_steps = map.get_int("n_steps", 1);
    if (n_steps < 1)
      map.get("n_steps")->error(fmt::format("n_steps must be at least 1, got {}", n_steps));
    steps.times.resize(static_cast<std::size_t>(n_steps));
    for (int i = 0; i < n_steps; ++i) steps.times[i] = end_time * (i + 1) / n_steps;
    steps.times.back() = end_time;
  }
  steps.max_cutbacks = map.get_int("max_cutbacks", steps.max_cutbacks);
  if (steps.max_cutbacks < 0)
    map.get("max_cutbacks")
        ->error(fmt::format("max_cutbacks must be >= 0, got {}", steps.max_cutbacks));
  if (auto predictor = map.get("predictor")) {
    const std::string value = map.get_string("predictor", "none");
    if (value == "extrapolate")
      steps.extrapolate = true;
    else if (value != "none")
      predictor->error(
          fmt::format("predictor must be 'none' (start each step from the last converged state) or "
                      "'extrapolate' (from the extrapolation of the last two), got '{}'",
                      value));
  }
  return steps;
}

double non_negative(const YamlMap& map, std::string_view key, double fallback) {
  const double value = map.get_double(key, fallback);
  if (value < 0.0) map.get(key)->error(fmt::format("'{}' must be >= 0, got {}", key, value));
  return value;
}

/// solver.linear: a solver's name, or a mapping {type, rtol, max_iterations, petsc_options}.
solver::LinearSolverSettings parse_linear_solver(const YamlNode& node) {
  solver::LinearSolverSettings settings;
  const auto kind_of = [](const YamlNode& n) {
    const auto kind = n.as_enum(solver::all_linear_solver_kinds, "linear solver");
    if (solver::uses_petsc(kind) && !solver::petsc_available())
      n.error(
          fmt::format("linear solver '{}' needs PETSc, and this build of Mortise has none "
                      "(MORTISE_WITH_PETSC=OFF, or PETSc was not found); use auto, cholmod or "
                      "umfpack",
                      name(kind)));
    return kind;
  };
  if (!node.is_map()) {
    settings.kind = kind_of(node);
    return settings;
  }
  const YamlMap map(node, {"type", "rtol", "max_iterations", "petsc_options"},
                    "linear solver settings");
  settings.kind = kind_of(map.required("type"));
  for (const char* key : {"rtol", "max_iterations"})
    if (map.has(key) && !solver::is_iterative(settings.kind))
      map.get(key)->error(
          fmt::format("'{}' applies to the iterative solvers (gamg, hypre) only, "
                      "not to '{}'",
                      key, name(settings.kind)));
  if (map.has("petsc_options") && !solver::uses_petsc(settings.kind))
    map.get("petsc_options")
        ->error(fmt::format("'petsc_options' applies to the PETSc solvers (mumps, gamg, hypre) "
                            "only, not to '{}'",
                            name(settings.kind)));
  settings.rtol = map.get_double("rtol", settings.rtol);
  if (!(settings.rtol > 0.0 && settings.rtol < 1.0))
    map.get("rtol")->error(fmt::format("rtol must lie in (0, 1), got {}", settings.rtol));
  settings.max_iterations = map.get_int("max_iterations", settings.max_iterations);
  if (settings.max_iterations < 1)
    map.get("max_iterations")
        ->error(fmt::format("max_iterations must be at least 1, got {}", settings.max_iterations));
  settings.petsc_options = map.get_string("petsc_options", "");
  return settings;
}

SolverConfig parse_solver(const YamlNode& node) {
  const YamlMap map(node, {"newton", "linear", "contact_solve", "threads"}, "solver settings");
  SolverConfig solver;
  if (auto newton_node = map.get("newton")) {
    const YamlMap newton(
        *newton_node,
        {"max_iterations", "residual_abs", "residual_rel", "increment_abs", "increment_rel"},
        "Newton settings");
    solver::NewtonSettings& n = solver.newton;
    n.max_iterations = newton.get_int("max_iterations", n.max_iterations);
    if (n.max_iterations < 1)
      newton.get("max_iterations")
          ->error(fmt::format("max_iterations must be at least 1, got {}", n.max_iterations));
    n.residual_abs = non_negative(newton, "residual_abs", n.residual_abs);
    n.residual_rel = non_negative(newton, "residual_rel", n.residual_rel);
    n.increment_abs = non_negative(newton, "increment_abs", n.increment_abs);
    n.increment_rel = non_negative(newton, "increment_rel", n.increment_rel);
    if (n.residual_abs == 0.0 && n.residual_rel == 0.0)
      newton_node->error(
          "give a positive residual_abs or residual_rel: with both 0 no iterate "
          "can converge");
    if (n.increment_rel > 0.0 && n.increment_rel < 1e-12)
      newton.get("increment_rel")
          ->error(fmt::format("increment_rel {} is below what floating-point solves can meet "
                              "(round-off keeps |dx| near 1e-12 |x| or above); use 0 (off) or "
                              "at least 1e-12",
                              n.increment_rel));
  }
  if (auto linear = map.get("linear")) solver.linear = parse_linear_solver(*linear);
  if (auto mode = map.get("contact_solve")) {
    const std::string value = map.get_string("contact_solve", "auto");
    if (value == "auto")
      solver.newton.structured_solve = true;
    else if (value == "direct")
      solver.newton.structured_solve = false;
    else
      mode->error(fmt::format(
          "contact_solve must be 'auto' (FGMRES with the symmetric null-space preconditioner "
          "where it applies) or 'direct' (factorise the condensed system), got '{}'",
          value));
  }
  solver.threads = map.get_int("threads", 0);
  if (solver.threads < 0)
    map.get("threads")->error(
        fmt::format("threads must be >= 0 (0 = all cores), got {}", solver.threads));
  return solver;
}

OutputConfig parse_output(const YamlNode& node) {
  const YamlMap map(node, {"directory", "vtu", "exodus", "every", "fields", "stress_recovery"},
                    "output settings");
  OutputConfig output;
  output.directory = map.get_string("directory", output.directory.string());
  if (output.directory.empty())
    map.get("directory")->error("the output directory must not be empty");
  output.vtu = map.get_bool("vtu", output.vtu);
  output.exodus = map.get_bool("exodus", output.exodus);
  output.every = map.get_int("every", output.every);
  if (output.every < 1)
    map.get("every")->error(fmt::format("'every' must be at least 1, got {}", output.every));
  if (auto fields = map.get("fields")) {
    if (!fields->is_sequence())
      fields->error("'fields' must be a list of field names, got " + fields->describe());
    for (const YamlNode& f : fields->elements()) {
      if (!f.is_scalar()) f.error("a field name must be a string, got " + f.describe());
      for (const Reference& earlier : output.fields)
        if (earlier.name == f.as_string()) f.error("field '" + f.as_string() + "' is listed twice");
      output.fields.push_back({f.as_string(), f.where(), f.path()});
    }
    if (output.fields.empty()) fields->error("'fields' must name at least one field");
  }
  if (auto r = map.get("stress_recovery"))
    output.stress_recovery = r->as_enum(fem::all_nodal_recoveries, "stress recovery");
  return output;
}

// ---------------------------------------------------------------------------------------------
// checks

bool component_fits(CheckQuantity q, CheckComponent c) {
  const int i = static_cast<int>(c);
  if (is_scalar(q)) return c == CheckComponent::value;
  switch (q) {
    case CheckQuantity::displacement:
    case CheckQuantity::interface_jump:
    case CheckQuantity::slave_contact_force:
    case CheckQuantity::master_contact_force:
      return i <= static_cast<int>(CheckComponent::magnitude);
    case CheckQuantity::stress:
      return i >= static_cast<int>(CheckComponent::xx) && c <= CheckComponent::von_mises;
    case CheckQuantity::reaction:
      return i <= static_cast<int>(CheckComponent::z);
    case CheckQuantity::contact_traction:
    case CheckQuantity::line_traction:
      return i <= static_cast<int>(CheckComponent::magnitude) || c == CheckComponent::normal;
    default:
      return false;
  }
}

Check parse_check(const YamlNode& node, std::size_t index, const Context& context) {
  const YamlMap map(node,
                    {"name", "quantity", "component", "body", "block", "set", "interface", "at",
                     "reduction", "expect", "rel_tol", "abs_tol"},
                    "a check");
  Check check;
  check.where = node.where();
  check.name = map.get_string("name", fmt::format("checks[{}]", index));
  check.quantity = map.required("quantity").as_enum(all_check_quantities, "quantity");
  const std::optional<YamlNode> given_component = map.get("component");
  if (!given_component && !is_scalar(check.quantity)) map.required("component");
  const YamlNode component = given_component ? *given_component : node;
  check.component = given_component ? component.as_enum(all_check_components, "component")
                                    : CheckComponent::value;
  if (!component_fits(check.quantity, check.component)) {
    std::vector<std::string> valid;
    for (CheckComponent c : all_check_components)
      if (component_fits(check.quantity, c)) valid.emplace_back(name(c));
    component.error(fmt::format("component '{}' does not apply to {}; expected one of: {}",
                                name(check.component), name(check.quantity),
                                fmt::join(valid, ", ")));
  }

  const int n_targets = map.has("body") + map.has("block") + map.has("set") + map.has("interface");
  if (check.quantity == CheckQuantity::equilibrium) {
    // The balance of the whole model's loads and reactions: one value, no target.
    if (n_targets != 0)
      node.error(
          "equilibrium is a quantity of the whole model: no 'body', 'block', 'set' or "
          "'interface'");
    if (auto reduction = map.get("reduction"))
      reduction->error("equilibrium is already one value: no reduction");
    if (auto at = map.get("at")) at->error("equilibrium is not checked at points");
    check.target_kind = CheckTargetKind::model;
    check.reduction = CheckReduction::max;
    check.expect = map.required("expect").as_double();
    if (!map.has("rel_tol") && !map.has("abs_tol"))
      node.error("give 'rel_tol' or 'abs_tol' (or both)");
    check.rel_tol = non_negative(map, "rel_tol", 0.0);
    check.abs_tol = non_negative(map, "abs_tol", 0.0);
    return check;
  }
  if (n_targets != 1) node.error("give exactly one of 'body', 'block', 'set' or 'interface'");
  const bool interface_quantity =
      check.quantity == CheckQuantity::interface_jump || is_contact_quantity(check.quantity);
  if (interface_quantity && !map.has("interface"))
    node.error(fmt::format("a {} check needs 'interface: <name>'", name(check.quantity)));
  if (auto iface = map.get("interface")) {
    if (!interface_quantity)
      iface->error(
          "only interface_jump and contact checks (contact_traction, line_traction, "
          "slave_contact_force, master_contact_force, normal_gap, mortar_gap, penetration, "
          "active_nodes) refer to an 'interface'");
    check.target_kind = CheckTargetKind::interface;
    check.target = to_reference(*iface);
    check.interface_index = index_of(check.target, context.config->interfaces, "interface");
    const InterfaceKind kind = context.config->interfaces[check.interface_index].kind;
    const InterfaceKind needed =
        is_contact_quantity(check.quantity) ? InterfaceKind::contact : InterfaceKind::tying;
    if (kind != needed)
      iface->error(fmt::format("{} is a quantity of a {} interface; '{}' is a {} interface",
                               name(check.quantity), name(needed), check.target.name, name(kind)));
  } else if (auto body = map.get("body")) {
    check.target_kind = CheckTargetKind::body;
    check.target = to_reference(*body);
    check.body_index = index_of(check.target, context.config->bodies, "body");
  } else if (auto block = map.get("block")) {
    check.target_kind = CheckTargetKind::block;
    check.target = to_reference(*block);
    check_part_prefix(check.target, *context.config);
  } else {
    check.target_kind = CheckTargetKind::set;
    check.target = to_reference(map.required("set"));
    check_part_prefix(check.target, *context.config);
  }
  const YamlNode target_node =
      *map.get(check.target_kind == CheckTargetKind::body        ? "body"
               : check.target_kind == CheckTargetKind::block     ? "block"
               : check.target_kind == CheckTargetKind::interface ? "interface"
                                                                 : "set");
  if (check.quantity == CheckQuantity::stress && check.target_kind == CheckTargetKind::set)
    target_node.error("stress is checked over a 'body' or a 'block', not a set");
  if (check.quantity == CheckQuantity::reaction && check.target_kind != CheckTargetKind::set)
    target_node.error("a reaction is the sum over a node or side 'set'");

  check.at = check.quantity == CheckQuantity::stress ? CheckLocation::quadrature_points
                                                     : CheckLocation::nodes;
  if (auto at = map.get("at")) {
    const CheckLocation given = at->as_enum(all_check_locations, "location");
    // Stress at the nodes is the output's recovered nodal stress; the rest is nodal only.
    if (given != check.at && check.quantity != CheckQuantity::stress)
      at->error(fmt::format("{} is checked at {}", name(check.quantity), name(check.at)));
    check.at = given;
  }
  if (auto reduction = map.get("reduction")) {
    if (check.quantity == CheckQuantity::reaction)
      reduction->error("a reaction is already one value (the sum over the set): no reduction");
    if (check.quantity == CheckQuantity::slave_contact_force ||
        check.quantity == CheckQuantity::master_contact_force ||
        check.quantity == CheckQuantity::active_nodes ||
        check.quantity == CheckQuantity::penetration)
      reduction->error(
          fmt::format("{} is already one value (a total over the interface): no reduction",
                      name(check.quantity)));
    check.reduction = reduction->as_enum(all_check_reductions, "reduction");
  }
  check.expect = map.required("expect").as_double();
  if (!map.has("rel_tol") && !map.has("abs_tol"))
    node.error("give 'rel_tol' or 'abs_tol' (or both)");
  check.rel_tol = non_negative(map, "rel_tol", 0.0);
  check.abs_tol = non_negative(map, "abs_tol", 0.0);
  return check;
}

std::vector<Check> parse_checks(const YamlNode& node, const Context& context) {
  std::vector<Check> checks;
  const std::vector<YamlNode> items = node.elements();
  for (std::size_t i = 0; i < items.size(); ++i) {
    checks.push_back(parse_check(items[i], i, context));
    for (std::size_t j = 0; j < i; ++j)
      if (checks[j].name == checks[i].name)
        items[i].error(fmt::format("check name '{}' is used twice", checks[i].name));
  }
  return checks;
}

// ---------------------------------------------------------------------------------------------
// interfaces

std::vector<Reference> parse_set_list(const YamlNode& node, const Context& context) {
  std::vector<Reference> refs;
  if (node.is_scalar()) {
    refs.push_back(to_reference(node));
  } else {
    for (const YamlNode& item : node.elements()) refs.push_back(to_reference(item));
    if (refs.empty()) node.error("expected a side set name or a non-empty list of them");
  }
  for (const Reference& r : refs) check_part_prefix(r, *context.config);
  return refs;
}

double positive_length(const YamlMap& map, std::string_view key) {
  const double value = map.required(key).as_double();
  if (!(value > 0.0)) map.get(key)->error(fmt::format("'{}' must be positive, got {}", key, value));
  return value;
}

InterfaceConfig parse_interface(const YamlNode& node, std::size_t index, const Context& context) {
  if (!node.is_map())
    node.error(fmt::format("expected an interface (a mapping), got {}", node.describe()));
  const YAML::Node type_yaml = node.node()["type"];
  if (!type_yaml)
    throw InputError(node.where(), node.path() + ".type",
                     "missing required key 'type' (tying or contact)");
  const InterfaceKind kind =
      node.child(type_yaml, "type").as_enum(all_interface_kinds, "interface type");
  const std::vector<std::string> common = {"name",       "type",     "slave",      "master",
                                           "multiplier", "solution", "integration"};
  std::vector<std::string> keys = common;
  if (kind == InterfaceKind::tying) {
    for (const char* k : {"crosspoints", "no_multiplier", "search_margin"}) keys.emplace_back(k);
  } else {
    for (const char* k : {"c_n", "initial_active_gap", "search_radius", "max_initial_penetration",
                          "max_penetration", "penetration_warning", "formulation", "features"})
      keys.emplace_back(k);
  }
  const YamlMap map(node, keys,
                    kind == InterfaceKind::tying ? "a tying interface" : "a contact interface");
  InterfaceConfig iface;
  iface.where = node.where();
  iface.kind = kind;
  iface.name = map.get_string("name", fmt::format("interfaces[{}]", index));
  iface.slave = parse_set_list(map.required("slave"), context);
  iface.master = parse_set_list(map.required("master"), context);
  for (const Reference& s : iface.slave)
    for (const Reference& m : iface.master)
      if (s.name == m.name)
        throw InputError(
            m.where, m.key_path,
            kind == InterfaceKind::contact
                ? fmt::format("contact interface '{}': side set '{}' is both slave and master: "
                              "contact of a surface with itself (self-contact) is not supported; "
                              "slave and master must be surfaces of different bodies",
                              iface.name, m.name)
                : fmt::format("tying interface '{}': side set '{}' is both slave and master",
                              iface.name, m.name));
  if (auto m = map.get("multiplier"))
    iface.multiplier = m->as_enum(mortar::all_multiplier_kinds, "multiplier space");
  if (kind == InterfaceKind::contact)
    if (auto f = map.get("formulation"))
      iface.contact.formulation = f->as_enum(contact::all_formulations, "contact formulation");
  // Dual multipliers are condensed by default, whatever the formulation (point, line and
  // surface multipliers too: docs/contact.md).
  iface.solution = iface.multiplier == mortar::MultiplierKind::dual
                       ? solver::ConstraintSolution::condensation
                       : solver::ConstraintSolution::saddle_point;
  if (auto s = map.get("solution")) {
    iface.solution = s->as_enum(solver::all_constraint_solutions, "solution");
    if (iface.solution == solver::ConstraintSolution::condensation &&
        iface.multiplier == mortar::MultiplierKind::standard)
      s->error(
          "condensation needs dual multipliers (with standard multipliers D^-1 M is "
          "dense); use 'saddle_point' or 'multiplier: dual'");
  }
  if (auto integration = map.get("integration")) {
    const YamlMap im(*integration, {"degree"}, "integration settings");
    iface.integration_degree = im.get_int("degree", iface.integration_degree);
    if (iface.integration_degree < 0 || iface.integration_degree > 12)
      im.get("degree")->error(fmt::format(
          "integration degree must be 1..12 (0 = automatic), got {}", iface.integration_degree));
  }
  if (kind == InterfaceKind::tying) {
    if (auto c = map.get("crosspoints"))
      iface.crosspoints = c->as_enum(tying::all_crosspoint_treatments, "crosspoint treatment");
    if (auto n = map.get("no_multiplier")) iface.no_multiplier = parse_set_list(*n, context);
    iface.search_margin = non_negative(map, "search_margin", iface.search_margin);
  } else {
    contact::ContactSettings& c = iface.contact;
    if (map.has("c_n")) c.c_n = positive_length(map, "c_n");
    if (map.has("initial_active_gap"))
      c.initial_active_gap = non_negative(map, "initial_active_gap", 0.0);
    if (map.has("search_radius")) c.search_radius = positive_length(map, "search_radius");
    if (map.has("max_initial_penetration"))
      c.max_initial_penetration = non_negative(map, "max_initial_penetration", 0.0);
    if (map.has("max_penetration")) c.max_penetration = positive_length(map, "max_penetration");
    if (map.has("penetration_warning"))
      c.penetration_warning = positive_length(map, "penetration_warning");
    if (auto features = map.get("features")) {
      if (c.formulation != contact::Formulation::point_line_surface &&
          c.formulation != contact::Formulation::automatic)
        features->error(
            "'features' applies to 'formulation: point_line_surface' and 'auto' only (this "
            "interface uses "
            "'" +
            std::string(contact::name(c.formulation)) + "')");
      const YamlMap fm(*features, {"angle", "vertex_nodes", "edge_nodes", "surface_nodes"},
                       "feature settings");
      if (fm.has("angle")) {
        c.feature_angle = fm.get_double("angle", c.feature_angle);
        if (!(c.feature_angle > 0.0 && c.feature_angle < 180.0))
          fm.get("angle")->error(
              fmt::format("feature angle must lie in (0, 180) degrees, got {}", c.feature_angle));
      }
      if (auto v = fm.get("vertex_nodes")) iface.vertex_nodes = parse_set_list(*v, context);
      if (auto e = fm.get("edge_nodes")) iface.edge_nodes = parse_set_list(*e, context);
      if (auto sn = fm.get("surface_nodes")) iface.surface_nodes = parse_set_list(*sn, context);
    }
  }
  return iface;
}

std::vector<InterfaceConfig> parse_interfaces(const YamlNode& node, const Context& context) {
  std::vector<InterfaceConfig> interfaces;
  const std::vector<YamlNode> items = node.elements();
  for (std::size_t i = 0; i < items.size(); ++i) {
    interfaces.push_back(parse_interface(items[i], i, context));
    for (std::size_t j = 0; j < i; ++j)
      if (interfaces[j].name == interfaces[i].name)
        items[i].error(fmt::format("interface name '{}' is used twice", interfaces[i].name));
  }
  return interfaces;
}

// ---------------------------------------------------------------------------------------------

ProblemConfig parse_document(const YamlNode& root, const Context& base_context) {
  if (!root.is_map())
    root.error(
        fmt::format("expected the problem description (a mapping with mesh, materials, "
                    "bodies, ...), got {}",
                    root.describe()));
  const YamlMap map(root,
                    {"title", "mesh", "materials", "bodies", "boundary_conditions", "loads",
                     "interfaces", "steps", "solver", "output", "checks", "sets"},
                    "the problem description");
  ProblemConfig config;
  Context context = base_context;
  context.config = &config;
  config.title = map.get_string("title", "");
  // Order matters: later sections refer to earlier ones (parts, materials, bodies).
  config.mesh = parse_mesh(map.required("mesh"), context);
  if (auto sets = map.get("sets")) config.sets = parse_sets(*sets, context);
  config.materials = parse_materials(map.required("materials"));
  config.bodies = parse_bodies(map.required("bodies"), context);
  if (auto bcs = map.get("boundary_conditions"))
    config.boundary_conditions = parse_boundary_conditions(*bcs, context);
  if (auto loads = map.get("loads")) config.loads = parse_loads(*loads, context);
  if (auto interfaces = map.get("interfaces"))
    config.interfaces = parse_interfaces(*interfaces, context);
  if (auto steps = map.get("steps")) config.steps = parse_steps(*steps);
  if (auto solver = map.get("solver")) config.solver = parse_solver(*solver);
  if (auto output = map.get("output")) config.output = parse_output(*output);
  config.output.directory = resolve(context.base_directory, config.output.directory.string());
  if (auto checks = map.get("checks")) config.checks = parse_checks(*checks, context);
  return config;
}

}  // namespace

ProblemConfig parse_problem(std::string_view yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw InputError(to_location(e.mark, source_name), "",
                     fmt::format("malformed YAML: {}", e.msg));
  }
  if (!root.IsDefined() || root.IsNull())
    throw InputError({source_name, 0, 0}, "", "the input is empty");
  Context context;
  context.base_directory = fs::path(source_name).parent_path();
  ProblemConfig config = parse_document(YamlNode(root, "", source_name), context);
  config.source = source_name;
  return config;
}

ProblemConfig read_problem(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({file.string(), 0, 0}, "", "cannot open the input file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_problem(text.str(), file.string());
}

namespace {

std::vector<std::string> names_of(const auto& items) {
  std::vector<std::string> names;
  for (const auto& item : items) names.push_back(item.name);
  return names;
}

[[noreturn]] void missing(const Reference& ref, std::string_view what,
                          const std::vector<std::string>& candidates,
                          std::string_view prefix = "") {
  throw InputError(ref.where, ref.key_path,
                   fmt::format("{}the mesh has no {} named '{}'{}", prefix, what, ref.name,
                               suggestion(ref.name, candidates)));
}

void require_block(const Reference& ref, const mesh::Mesh& mesh) {
  if (!mesh.find_block(ref.name)) missing(ref, "block", names_of(mesh.blocks));
}

/// `user` says what needs the side set: "a surface load", or an interface ("contact interface
/// 'touch'"), which then also prefixes the message.
void require_side_set(const Reference& ref, const mesh::Mesh& mesh,
                      const std::string& user = "a surface load") {
  const bool iface = user.find("interface") != std::string::npos;
  const std::string prefix = iface ? user + ": " : "";
  if (const mesh::SideSet* set = mesh.find_side_set(ref.name)) {
    if (set->sides.empty())
      throw InputError(ref.where, ref.key_path,
                       fmt::format("{}side set '{}' is empty (it has no faces)", prefix, ref.name));
    return;
  }
  if (mesh.find_node_set(ref.name))
    throw InputError(ref.where, ref.key_path,
                     iface
                         ? fmt::format("{}'{}' is a node set; slave and master sides must be "
                                       "side sets (faces of the volume cells)",
                                       prefix, ref.name)
                         : fmt::format("'{}' is a node set; {} needs a side set", ref.name, user));
  missing(ref, "side set", names_of(mesh.side_sets), prefix);
}

void require_node_or_side_set(const Reference& ref, const mesh::Mesh& mesh) {
  const mesh::NodeSet* nodes = mesh.find_node_set(ref.name);
  const mesh::SideSet* sides = mesh.find_side_set(ref.name);
  if (nodes || sides) {
    if ((!nodes || nodes->nodes.empty()) && (!sides || sides->sides.empty()))
      throw InputError(ref.where, ref.key_path,
                       fmt::format("set '{}' is empty (no nodes or faces)", ref.name));
    return;
  }
  std::vector<std::string> names = names_of(mesh.node_sets);
  for (const std::string& s : names_of(mesh.side_sets))
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  missing(ref, "node set or side set", names);
}

}  // namespace

void validate_against_mesh(const ProblemConfig& config, const mesh::Mesh& mesh) {
  for (const Body& body : config.bodies)
    for (const Reference& block : body.blocks) require_block(block, mesh);
  for (const DirichletCondition& bc : config.boundary_conditions)
    require_node_or_side_set(bc.set, mesh);
  for (const Load& load : config.loads) {
    if (const auto* p = std::get_if<PressureLoad>(&load.kind)) require_side_set(p->side_set, mesh);
    if (const auto* t = std::get_if<TractionLoad>(&load.kind)) require_side_set(t->side_set, mesh);
  }
  for (const InterfaceConfig& iface : config.interfaces) {
    const std::string user =
        fmt::format("{} interface '{}'", iface.kind == InterfaceKind::contact ? "contact" : "tying",
                    iface.name);
    for (const Reference& r : iface.slave) require_side_set(r, mesh, user);
    for (const Reference& r : iface.master) require_side_set(r, mesh, user);
    for (const Reference& r : iface.no_multiplier) require_node_or_side_set(r, mesh);
  }
  for (const Check& check : config.checks) {
    if (check.target_kind == CheckTargetKind::block) require_block(check.target, mesh);
    if (check.target_kind == CheckTargetKind::set) require_node_or_side_set(check.target, mesh);
  }
}

}  // namespace mortise::input
