#include "mortise/problem/restart.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mortise/base/error.h"
#include "mortise/base/log.h"
#include "mortise/output/atomic_file.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

constexpr std::string_view magic = "MORTISE-RESTART 1\n";
constexpr int format_version = 1;

std::string hex(std::uint64_t h) {
  return fmt::format("{:016x}", h);
}

template <typename T>
const char* type_name() {
  if constexpr (std::is_same_v<T, double>)
    return "f64";
  else if constexpr (std::is_same_v<T, int>)
    return "i32";
  else
    return "u8";
}

/// The binary arrays of a restart file, one after the other, listed in the header. The arrays
/// are viewed where they are (add() keeps no copy: they must outlive the Payload), and owned only
/// when converted (add_owned()).
class Payload {
 public:
  template <typename T>
  void add(nlohmann::json& list, const std::string& name, const std::vector<T>& values) {
    list.push_back(
        {{"name", name}, {"type", type_name<T>()}, {"count", values.size()}, {"offset", size_}});
    const std::size_t bytes = values.size() * sizeof(T);
    parts_.push_back({reinterpret_cast<const char*>(values.data()), bytes});
    size_ += bytes;
  }
  template <typename T>
  void add_owned(nlohmann::json& list, const std::string& name, const std::vector<T>& values) {
    add(list, name, values);
    // A copy of the bytes, viewed instead (moving a vector keeps its buffer where it is).
    const char* p = parts_.back().data;
    owned_.emplace_back(p, p + parts_.back().bytes);
    parts_.back().data = owned_.back().data();
  }
  std::size_t size() const { return size_; }
  std::uint64_t hash() const {
    std::uint64_t h = fnv1a(nullptr, 0);
    for (const Part& p : parts_) h = fnv1a(p.data, p.bytes, h);
    return h;
  }
  void write(std::ostream& out) const {
    for (const Part& p : parts_) out.write(p.data, static_cast<std::streamsize>(p.bytes));
  }

 private:
  struct Part {
    const char* data;
    std::size_t bytes;
  };
  std::vector<Part> parts_;
  std::vector<std::vector<char>> owned_;
  std::size_t size_ = 0;
};

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = v[i][c];
  return out;
}

std::vector<Vec3> unflatten(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return out;
}

template <typename T>
std::vector<T> array_of(const nlohmann::json& entry, const std::vector<char>& payload,
                        const std::string& where) {
  const std::size_t count = entry.at("count").get<std::size_t>();
  const std::size_t offset = entry.at("offset").get<std::size_t>();
  const std::string type = entry.at("type").get<std::string>();
  if (type != type_name<T>() || offset > payload.size() ||
      count > (payload.size() - offset) / sizeof(T))
    fail("{}: array '{}' does not fit the file (damaged?)", where,
         entry.at("name").get<std::string>());
  std::vector<T> out(count);
  if (count > 0) std::memcpy(out.data(), payload.data() + offset, count * sizeof(T));
  return out;
}

const nlohmann::json& find_array(const nlohmann::json& list, const std::string& name,
                                 const std::string& where) {
  for (const nlohmann::json& e : list)
    if (e.at("name").get<std::string>() == name) return e;
  fail("{}: no array '{}' (damaged?)", where, name);
}

/// Top-level sections of a YAML text, each as its canonical dump (comments and layout gone).
std::vector<std::pair<std::string, std::string>> sections(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  const YAML::Node root = YAML::Load(text);
  if (!root.IsMap()) return out;
  for (const auto& kv : root) out.emplace_back(kv.first.as<std::string>(), YAML::Dump(kv.second));
  return out;
}

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + ("`" + names[i] + "`");
  return s;
}

}  // namespace

std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t hash) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= p[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

MeshFingerprint fingerprint(const mesh::Mesh& mesh) {
  MeshFingerprint f;
  f.nodes = mesh.n_nodes();
  f.cells = mesh.n_cells();
  f.coordinates = fnv1a(mesh.coordinates.data(), mesh.coordinates.size() * sizeof(double));
  std::uint64_t h = fnv1a(nullptr, 0);
  for (const mesh::Block& b : mesh.blocks) {
    h = fnv1a(b.name.data(), b.name.size() + 1 /* the terminating 0 separates names */, h);
    const int type = static_cast<int>(b.type);
    h = fnv1a(&type, sizeof type, h);
    h = fnv1a(b.connectivity.data(), b.connectivity.size() * sizeof(Index), h);
  }
  f.connectivity = h;
  return f;
}

void write_restart(const std::filesystem::path& path, const RestartPoint& p,
                   const InterfaceSystem::PatternSnapshot& pattern) {
  nlohmann::json arrays = nlohmann::json::array();
  Payload payload;
  payload.add(arrays, "state", p.state);
  payload.add(arrays, "times", p.times);
  nlohmann::json contacts = nlohmann::json::array();
  for (const RestartPoint::Contact& c : p.contacts) {
    contacts.push_back({{"name", c.name},
                        {"slave_nodes", c.snapshot.active.size()},
                        {"evaluated", c.snapshot.evaluated}});
    payload.add_owned(arrays, "contact." + c.name + ".z", flatten(c.snapshot.z));
    payload.add_owned(arrays, "contact." + c.name + ".axes", flatten(c.snapshot.axes));
    payload.add_owned(
        arrays, "contact." + c.name + ".active",
        std::vector<unsigned char>(c.snapshot.active.begin(), c.snapshot.active.end()));
  }
  payload.add(arrays, "pattern.outer", pattern.outer);
  payload.add(arrays, "pattern.inner", pattern.inner);
  payload.add_owned(arrays, "input_text",
                    std::vector<unsigned char>(p.input_text.begin(), p.input_text.end()));
  const nlohmann::json header = {
      {"format", format_version},
      {"mortise_version", MORTISE_VERSION},
      {"byte_order", std::endian::native == std::endian::little ? "little" : "big"},
      {"step", p.step},
      {"time", p.time},
      {"next_target", p.next_target},
      {"increment", p.increment},
      {"target_cutbacks", p.target_cutbacks},
      {"max_cutbacks_used", p.max_cutbacks_used},
      {"max_cutbacks", p.max_cutbacks},
      {"processes", p.processes},
      {"input_hash", hex(fnv1a(p.input_text.data(), p.input_text.size()))},
      {"mesh",
       {{"nodes", p.mesh.nodes},
        {"cells", p.mesh.cells},
        {"coordinates_hash", hex(p.mesh.coordinates)},
        {"connectivity_hash", hex(p.mesh.connectivity)}}},
      {"contacts", contacts},
      {"pattern", {{"rows", pattern.rows}, {"cols", pattern.cols}}},
      {"arrays", arrays},
      {"payload_bytes", payload.size()},
      {"payload_hash", hex(payload.hash())}};
  // Doubles in the header (time, increment) are printed to round-trip exactly; the arrays are
  // binary.
  const std::string text = header.dump(1);
  const std::uint64_t length = text.size();
  unsigned char length_bytes[8];
  for (int i = 0; i < 8; ++i) length_bytes[i] = static_cast<unsigned char>(length >> (8 * i));

  try {
    output::write_file_atomically(
        path,
        [&](std::ostream& out) {
          out.write(magic.data(), static_cast<std::streamsize>(magic.size()));
          out.write(reinterpret_cast<const char*>(length_bytes), 8);
          out.write(text.data(), static_cast<std::streamsize>(text.size()));
          payload.write(out);
        },
        "restart");
  } catch (const OutputError&) {
    throw;
  } catch (const Error& e) {
    throw OutputError(e.what());
  }
}

RestartPoint read_restart(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    fail(
        "cannot restart: there is no restart file '{}' (a run writes it after every converged "
        "step; run without --restart to start from t = 0)",
        where);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot restart: cannot open '{}'", where);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  if (bytes.compare(0, magic.size(), magic) != 0)
    fail("cannot restart: '{}' is not a Mortise restart file (format {})", where, format_version);
  if (bytes.size() < magic.size() + 8) fail("cannot restart: '{}' is truncated", where);
  std::uint64_t length = 0;
  for (int i = 0; i < 8; ++i)
    length |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[magic.size() + i]))
              << (8 * i);
  const std::size_t begin = magic.size() + 8;
  if (length > bytes.size() - begin) fail("cannot restart: '{}' is truncated", where);
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(bytes.substr(begin, length));
  } catch (const nlohmann::json::exception& e) {
    fail("cannot restart: the header of '{}' is damaged: {}", where, e.what());
  }
  const std::vector<char> payload(bytes.begin() + static_cast<std::ptrdiff_t>(begin + length),
                                  bytes.end());
  RestartPoint p;
  try {
    if (h.at("format").get<int>() != format_version)
      fail("cannot restart: '{}' has format {}, this Mortise reads format {}", where,
           h.at("format").get<int>(), format_version);
    const std::string order = std::endian::native == std::endian::little ? "little" : "big";
    if (h.at("byte_order").get<std::string>() != order)
      fail("cannot restart: '{}' was written on a {}-endian machine", where,
           h.at("byte_order").get<std::string>());
    if (h.at("payload_bytes").get<std::size_t>() != payload.size() ||
        h.at("payload_hash").get<std::string>() != hex(fnv1a(payload.data(), payload.size())))
      fail("cannot restart: the data of '{}' is damaged (size or hash differs from its header)",
           where);
    p.step = h.at("step").get<int>();
    p.time = h.at("time").get<double>();
    p.next_target = h.at("next_target").get<std::size_t>();
    p.increment = h.at("increment").get<double>();
    p.target_cutbacks = h.at("target_cutbacks").get<int>();
    p.max_cutbacks_used = h.at("max_cutbacks_used").get<int>();
    p.processes = h.value("processes", 1);  // absent in files of before pieces: one process
    p.max_cutbacks = h.at("max_cutbacks").get<int>();
    const nlohmann::json& m = h.at("mesh");
    p.mesh.nodes = m.at("nodes").get<Index>();
    p.mesh.cells = m.at("cells").get<Index>();
    p.mesh.coordinates = std::stoull(m.at("coordinates_hash").get<std::string>(), nullptr, 16);
    p.mesh.connectivity = std::stoull(m.at("connectivity_hash").get<std::string>(), nullptr, 16);
    const nlohmann::json& arrays = h.at("arrays");
    p.state = array_of<double>(find_array(arrays, "state", where), payload, where);
    p.times = array_of<double>(find_array(arrays, "times", where), payload, where);
    const auto text =
        array_of<unsigned char>(find_array(arrays, "input_text", where), payload, where);
    p.input_text.assign(text.begin(), text.end());
    p.pattern.rows = h.at("pattern").at("rows").get<Index>();
    p.pattern.cols = h.at("pattern").at("cols").get<Index>();
    p.pattern.outer = array_of<int>(find_array(arrays, "pattern.outer", where), payload, where);
    p.pattern.inner = array_of<int>(find_array(arrays, "pattern.inner", where), payload, where);
    for (const nlohmann::json& c : h.at("contacts")) {
      RestartPoint::Contact contact;
      contact.name = c.at("name").get<std::string>();
      const std::string prefix = "contact." + contact.name + ".";
      contact.snapshot.evaluated = c.at("evaluated").get<bool>();
      contact.snapshot.z =
          unflatten(array_of<double>(find_array(arrays, prefix + "z", where), payload, where));
      contact.snapshot.axes =
          unflatten(array_of<double>(find_array(arrays, prefix + "axes", where), payload, where));
      const auto active =
          array_of<unsigned char>(find_array(arrays, prefix + "active", where), payload, where);
      contact.snapshot.active.assign(active.begin(), active.end());
      p.contacts.push_back(std::move(contact));
    }
  } catch (const nlohmann::json::exception& e) {
    fail("cannot restart: the header of '{}' is damaged: {}", where, e.what());
  } catch (const std::logic_error& e) {  // stoull
    fail("cannot restart: the header of '{}' is damaged: {}", where, e.what());
  }
  return p;
}

RestartComparison compare_with_restart(const RestartPoint& p, const std::string& text,
                                       const input::ProblemConfig& config,
                                       const MeshFingerprint& mesh) {
  RestartComparison out;
  const std::uint64_t old_hash = fnv1a(p.input_text.data(), p.input_text.size());
  const std::uint64_t new_hash = fnv1a(text.data(), text.size());
  if (old_hash != new_hash) {
    std::vector<std::pair<std::string, std::string>> before, now;
    try {
      before = sections(p.input_text);
      now = sections(text);
    } catch (const YAML::Exception& e) {
      out.refused.push_back(
          fmt::format("the input file changed (hash {} -> {}) and cannot be compared: {}",
                      hex(old_hash), hex(new_hash), e.what()));
    }
    std::vector<std::string> changed;
    const auto find = [](const auto& list, const std::string& key) -> const std::string* {
      for (const auto& [k, v] : list)
        if (k == key) return &v;
      return nullptr;
    };
    for (const auto& [key, value] : now) {
      const std::string* old = find(before, key);
      if (!old || *old != value) changed.push_back(key);
    }
    for (const auto& [key, value] : before)
      if (!find(now, key)) changed.push_back(key);
    if (out.refused.empty() && changed.empty())
      out.notes.push_back(
          fmt::format("the input file changed (hash {} -> {}), but only in comments or layout",
                      hex(old_hash), hex(new_hash)));
    std::vector<std::string> allowed, refused;
    for (const std::string& key : changed) {
      if (key == "title" || key == "output" || key == "checks")
        allowed.push_back(key);
      else if (key != "steps")
        refused.push_back(key);
    }
    if (!allowed.empty())
      out.notes.push_back(fmt::format(
          "the input file changed (hash {} -> {}): section(s) {} differ; they do not change the "
          "solution and take effect from step {}",
          hex(old_hash), hex(new_hash), list(allowed), p.step + 1));
    if (!refused.empty())
      out.refused.push_back(fmt::format(
          "the input file changed (hash {} -> {}): section(s) {} differ from the run stored in "
          "the restart file; only `title`, `output`, `checks` and later `steps` may change",
          hex(old_hash), hex(new_hash), list(refused)));
  }
  // Steps: compared on the expanded times (a changed `steps` section or a changed
  // end_time/n_steps both show here).
  const std::vector<double>& times = config.steps.times;
  const std::size_t fixed = std::min(p.next_target + (p.increment > 0 ? 1 : 0), p.times.size());
  bool prefix_same = times.size() >= fixed;
  for (std::size_t i = 0; prefix_same && i < fixed; ++i) prefix_same = times[i] == p.times[i];
  if (!prefix_same)
    out.refused.push_back(fmt::format(
        "`steps`: the step times up to the restart point (step {}, t = {}) differ from the "
        "stored run's ({} of them must stay as they were)",
        p.step, p.time, fixed));
  else if (!times.empty() && !p.times.empty() && times.back() != p.times.back())
    out.refused.push_back(fmt::format(
        "`steps`: the end time changed ({} -> {}); loads ramp with t / end_time, so the steps "
        "already done would differ",
        p.times.back(), times.back()));
  else if (times != p.times)
    out.notes.push_back(fmt::format("`steps`: the times after t = {} changed ({} -> {} targets)",
                                    p.time, p.times.size(), times.size()));
  if (config.steps.max_cutbacks < p.max_cutbacks_used)
    out.refused.push_back(
        fmt::format("`steps.max_cutbacks`: {} is fewer than a completed step needed ({})",
                    config.steps.max_cutbacks, p.max_cutbacks_used));
  else if (config.steps.max_cutbacks != p.max_cutbacks)
    out.notes.push_back(
        fmt::format("`steps.max_cutbacks`: {} -> {}", p.max_cutbacks, config.steps.max_cutbacks));
  // The mesh (also when the input file is the same: a mesh file it names may have changed).
  if (mesh.nodes != p.mesh.nodes || mesh.cells != p.mesh.cells)
    out.refused.push_back(
        fmt::format("the mesh changed: {} nodes and {} cells now, {} and {} in the stored run",
                    mesh.nodes, mesh.cells, p.mesh.nodes, p.mesh.cells));
  else if (mesh.coordinates != p.mesh.coordinates)
    out.refused.push_back(
        fmt::format("the mesh changed: the node coordinates differ (hash {} -> {})",
                    hex(p.mesh.coordinates), hex(mesh.coordinates)));
  else if (mesh.connectivity != p.mesh.connectivity)
    out.refused.push_back(
        fmt::format("the mesh changed: its blocks or connectivity differ (hash {} -> {})",
                    hex(p.mesh.connectivity), hex(mesh.connectivity)));
  return out;
}

std::string input_text(const input::ProblemConfig& config) {
  if (config.source.empty()) return {};
  std::ifstream in(config.source, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void check_restart(const RestartPoint& point, const std::filesystem::path& file,
                   const std::string& text, const input::ProblemConfig& config,
                   const mesh::Mesh& mesh, const InterfaceSystem& tied) {
  const RestartComparison comparison = compare_with_restart(point, text, config, fingerprint(mesh));
  std::vector<std::string> refused = comparison.refused;
  if (refused.empty()) {
    if (static_cast<Index>(point.state.size()) != tied.n_dofs())
      refused.push_back(fmt::format("the stored state has {} unknowns, this problem {}",
                                    point.state.size(), tied.n_dofs()));
    const auto& contacts = tied.contact_interfaces();
    if (point.contacts.size() != contacts.size())
      refused.push_back(fmt::format("the stored run has {} contact interface(s), this one {}",
                                    point.contacts.size(), contacts.size()));
    for (std::size_t c = 0; c < contacts.size() && c < point.contacts.size(); ++c)
      if (point.contacts[c].name != contacts[c]->name() ||
          static_cast<Index>(point.contacts[c].snapshot.active.size()) != contacts[c]->n_slave())
        refused.push_back(fmt::format(
            "contact interface '{}' ({} slave nodes) is '{}' ({} slave nodes) in the stored run",
            contacts[c]->name(), contacts[c]->n_slave(), point.contacts[c].name,
            point.contacts[c].snapshot.active.size()));
  }
  if (refused.empty() && point.processes != solver::process_count() && config.output.vtu)
    refused.push_back(fmt::format(
        "the stored run's VTU results are in {0} piece(s), one per process: restart it on {0} "
        "process(es){1}, or without --restart to start over",
        point.processes,
        point.processes > 1 ? fmt::format(" (mpirun -np {})", point.processes)
                            : std::string(" (without mpirun)")));
  if (refused.empty() && point.next_target >= config.steps.times.size())
    refused.push_back(fmt::format(
        "nothing to continue: the stored run completed all its steps (step {}, t = {}); run "
        "without --restart to start over, or add later step times",
        point.step, point.time));
  for (const std::string& note : comparison.notes) log::info("restart: {}", note);
  if (!refused.empty()) {
    std::string message = fmt::format("cannot restart from '{}':", file.string());
    for (const std::string& r : refused) message += "\n  - " + r;
    fail("{}", message);
  }
}

}  // namespace mortise::problem
