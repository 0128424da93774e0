#include "mortise/meshio/gmsh_text_check.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mortise/base/error.h"

namespace mortise::meshio {

namespace {

/// Gmsh element types (GmshDefines.h): node count, dimension, name.
struct ElementType {
  int nodes;
  int dim;
  const char* name;
};

std::optional<ElementType> element_type(long long type) {
  static const std::unordered_map<long long, ElementType> table = {
      {1, {2, 1, "line2"}},       {2, {3, 2, "tri3"}},        {3, {4, 2, "quad4"}},
      {4, {4, 3, "tet4"}},        {5, {8, 3, "hex8"}},        {6, {6, 3, "prism6"}},
      {7, {5, 3, "pyramid5"}},    {8, {3, 1, "line3"}},       {9, {6, 2, "tri6"}},
      {10, {9, 2, "quad9"}},      {11, {10, 3, "tet10"}},     {12, {27, 3, "hex27"}},
      {13, {18, 3, "prism18"}},   {14, {14, 3, "pyramid14"}}, {15, {1, 0, "point"}},
      {16, {8, 2, "quad8"}},      {17, {20, 3, "hex20"}},     {18, {15, 3, "prism15"}},
      {19, {13, 3, "pyramid13"}}, {20, {9, 2, "tri9"}},       {21, {10, 2, "tri10"}},
      {22, {12, 2, "tri12"}},     {23, {15, 2, "tri15"}},     {24, {15, 2, "tri15i"}},
      {25, {21, 2, "tri21"}},     {26, {4, 1, "line4"}},      {27, {5, 1, "line5"}},
      {28, {6, 1, "line6"}},      {29, {20, 3, "tet20"}},     {30, {35, 3, "tet35"}},
      {31, {56, 3, "tet56"}},     {36, {16, 2, "quad16"}},    {37, {25, 2, "quad25"}},
      {92, {64, 3, "hex64"}},     {93, {125, 3, "hex125"}}};
  const auto it = table.find(type);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

const char* dim_word(long long dim) {
  switch (dim) {
    case 0:
      return "point";
    case 1:
      return "curve";
    case 2:
      return "surface";
    default:
      return "volume";
  }
}

using Tokens = std::vector<std::string_view>;

class Checker {
 public:
  Checker(std::string_view text, std::string file) : file_(std::move(file)) {
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      lines_.push_back(text.substr(start, end - start));
      start = end + 1;
    }
  }

  /// True when the whole file was checked.
  bool run() {
    bool format_seen = false;
    while (next_ < lines_.size()) {
      const std::size_t at = next_;
      const Tokens t = tokens(lines_[next_++]);
      if (t.empty()) continue;
      if (t[0] == "$MeshFormat") {
        if (!read_format(at)) return false;  // a format this check does not cover
        format_seen = true;
      } else if (!format_seen) {
        return false;  // no $MeshFormat first: not a mesh; Gmsh reports it
      } else if (t[0] == "$PhysicalNames") {
        read_physical_names(at);
      } else if (t[0] == "$Entities") {
        v4_ ? read_entities(at) : skip_section(at, "$Entities");
      } else if (t[0] == "$Nodes") {
        v4_ ? read_nodes_4(at) : read_nodes_2(at);
      } else if (t[0] == "$Elements") {
        v4_ ? read_elements_4(at) : read_elements_2(at);
      } else if (t[0].size() > 1 && t[0][0] == '$') {
        // Blocks of a partitioned mesh belong to the entities of $PartitionedEntities.
        if (t[0] == "$PartitionedEntities") partitioned_ = true;
        skip_section(at, std::string(t[0]));
      }  // text outside of sections: Gmsh skips it too
    }
    return format_seen;
  }

 private:
  template <typename... Args>
  [[noreturn]] void fail_at(std::size_t line_index, fmt::format_string<Args...> format,
                            Args&&... args) const {
    throw InputError(SourceLocation{file_, static_cast<int>(line_index + 1), 0}, "",
                     fmt::format(format, std::forward<Args>(args)...));
  }

  static Tokens tokens(std::string_view line) {
    Tokens t;
    std::size_t i = 0;
    const auto space = [](char c) {
      return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
    };
    while (i < line.size()) {
      while (i < line.size() && space(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !space(line[i])) ++i;
      if (i > start) t.push_back(line.substr(start, i - start));
    }
    return t;
  }

  /// The next line of a section, or an error naming the section when the file ends first.
  Tokens section_line(std::size_t section_start, std::string_view section, std::size_t& at) {
    while (next_ < lines_.size()) {
      at = next_;
      Tokens t = tokens(lines_[next_++]);
      if (t.empty()) continue;
      if (t[0].size() > 1 && t[0][0] == '$')
        fail_at(at, "{} section (from line {}) ends early: '{}' where more data was expected",
                section, section_start + 1, t[0]);
      return t;
    }
    fail_at(lines_.empty() ? 0 : lines_.size() - 1,
            "the file ends inside the {} section that starts at line {} (truncated?)", section,
            section_start + 1);
  }

  void expect_end(std::size_t section_start, std::string_view section) {
    const std::string end = "$End" + std::string(section.substr(1));
    while (next_ < lines_.size()) {
      const std::size_t at = next_;
      const Tokens t = tokens(lines_[next_++]);
      if (t.empty()) continue;
      if (t[0] == end && t.size() == 1) return;
      fail_at(at,
              "{} section (from line {}): '{}' where {} was expected (more data than declared?)",
              section, section_start + 1, lines_[at].substr(0, 60), end);
    }
    fail_at(lines_.empty() ? 0 : lines_.size() - 1,
            "the file ends inside the {} section that starts at line {}: no {} (truncated?)",
            section, section_start + 1, end);
  }

  void skip_section(std::size_t section_start, const std::string& section) {
    const std::string end = "$End" + section.substr(1);
    while (next_ < lines_.size()) {
      const Tokens t = tokens(lines_[next_++]);
      if (!t.empty() && t[0] == end) return;
    }
    fail_at(lines_.empty() ? 0 : lines_.size() - 1,
            "the file ends inside the {} section that starts at line {}: no {} (truncated?)",
            section, section_start + 1, end);
  }

  long long integer(std::string_view token, std::size_t at, std::string_view what) const {
    long long value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size())
      fail_at(at, "{}: '{}' is not an integer (or out of range)", what, token);
    return value;
  }

  /// A count or a tag: an integer >= `min`.
  long long at_least(std::string_view token, long long min, std::size_t at,
                     std::string_view what) const {
    const long long value = integer(token, at, what);
    if (value < min) fail_at(at, "{} = {} (must be at least {})", what, value, min);
    return value;
  }

  double number(std::string_view token, std::size_t at, std::string_view what) const {
    double value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size())
      fail_at(at, "{}: '{}' is not a number", what, token);
    if (!std::isfinite(value)) fail_at(at, "{}: '{}' is not finite", what, token);
    return value;
  }

  void need(const Tokens& t, std::size_t n, std::size_t at, std::string_view what) const {
    if (t.size() != n) fail_at(at, "{}: {} value(s) on the line, expected {}", what, t.size(), n);
  }

  /// False for a format this check does not cover (binary, or not 2.x / 4.1).
  bool read_format(std::size_t start) {
    std::size_t at = 0;
    const Tokens t = section_line(start, "$MeshFormat", at);
    if (t.size() < 3) fail_at(at, "$MeshFormat: expected 'version file-type data-size'");
    const long long file_type = integer(t[1], at, "$MeshFormat file-type");
    if (file_type != 0) return false;  // binary: left to Gmsh
    // The version as Gmsh reads it (sscanf "%lf": the longest prefix that is a number), and the
    // reader it picks with it: below 3 (0, 1, -5, ...) the 2.x reader, from 4.1 on the 4.1
    // format. Checking only the strings "2.x" and "4.1" let files saying "4.2" or "0" through:
    // libgmsh crashed on one and allocated 7 GB for another (fuzz_regressions/README.md).
    const std::string token(t[0]);
    char* end = nullptr;
    const double version = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || !std::isfinite(version)) return false;  // Gmsh reports it
    if (version >= 4.1) {
      v4_ = true;
    } else if (version < 3) {
      v4_ = false;  // 1.0 files ($NOD, $ELM) have none of the sections checked
    } else {
      return false;  // 3.0 and 4.0: formats this check does not cover
    }
    expect_end(start, "$MeshFormat");
    return true;
  }

  void read_physical_names(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$PhysicalNames", at);
    need(t, 1, at, "$PhysicalNames count");
    const long long n = at_least(t[0], 0, at, "number of physical names");
    for (long long i = 0; i < n; ++i) {
      t = section_line(start, "$PhysicalNames", at);
      if (t.size() < 3) fail_at(at, "physical name: expected 'dimension tag \"name\"'");
      const long long dim = integer(t[0], at, "physical name dimension");
      if (dim < 0 || dim > 3) fail_at(at, "physical name: dimension {} (must be 0 to 3)", dim);
      const long long tag = integer(t[1], at, "physical tag");
      const std::string_view rest = lines_[at].substr(t[2].data() - lines_[at].data());
      const std::size_t close = rest.find('"', 1);
      if (rest.empty() || rest[0] != '"' || close == std::string_view::npos)
        fail_at(at, "physical name of (dimension {}, tag {}) is not a quoted string", dim, tag);
    }
    expect_end(start, "$PhysicalNames");
  }

  void read_entities(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$Entities", at);
    need(t, 4, at, "$Entities counts (points, curves, surfaces, volumes)");
    std::array<long long, 4> counts{};
    for (int d = 0; d < 4; ++d)
      counts[d] = at_least(t[d], 0, at, fmt::format("number of {} entities", dim_word(d)));
    has_entities_ = true;
    for (int d = 0; d < 4; ++d) {
      for (long long i = 0; i < counts[d]; ++i) {
        t = section_line(start, "$Entities", at);
        // point: tag x y z n_physicals physicals...; others: tag 6 box values n_physicals
        // physicals... n_bounding bounding...
        const std::size_t first_count = d == 0 ? 4 : 7;
        if (t.size() <= first_count)
          fail_at(at, "{} entity: the line ends early ({} values)", dim_word(d), t.size());
        const long long tag = at_least(t[0], 1, at, fmt::format("{} entity tag", dim_word(d)));
        for (std::size_t k = 1; k < first_count; ++k)
          number(t[k], at, fmt::format("{} entity {} coordinates", dim_word(d), tag));
        if (!entities_[d].insert(tag).second)
          fail_at(at, "{} entity {} is declared twice", dim_word(d), tag);
        const long long n_physicals =
            at_least(t[first_count], 0, at,
                     fmt::format("{} entity {}: physical tag count", dim_word(d), tag));
        std::size_t k = first_count + 1;
        if (t.size() < k + static_cast<std::size_t>(n_physicals) + (d > 0 ? 1 : 0))
          fail_at(at, "{} entity {}: the line ends before its {} physical tag(s){}", dim_word(d),
                  tag, n_physicals, d > 0 ? " and bounding entities" : "");
        for (long long p = 0; p < n_physicals; ++p) integer(t[k++], at, "physical tag");
        if (d > 0) {
          const long long n_bounding = at_least(
              t[k++], 0, at, fmt::format("{} entity {}: bounding entity count", dim_word(d), tag));
          if (t.size() != k + static_cast<std::size_t>(n_bounding))
            fail_at(at, "{} entity {}: {} bounding entities declared, {} given", dim_word(d), tag,
                    n_bounding, t.size() - k);
          for (long long b = 0; b < n_bounding; ++b) {
            const long long bounding = integer(t[k++], at, "bounding entity tag");
            if (!entities_[d - 1].count(std::llabs(bounding)))
              fail_at(at, "{} entity {} is bounded by {} {}, which is not declared before it",
                      dim_word(d), tag, dim_word(d - 1), bounding);
          }
        } else if (t.size() != k) {
          fail_at(at, "point entity {}: {} values after its physical tags", tag, t.size() - k);
        }
      }
    }
    expect_end(start, "$Entities");
  }

  void require_entity(long long dim, long long tag, std::size_t at, std::string_view block) const {
    if (dim < 0 || dim > 3)
      fail_at(at, "{} block: entity dimension {} (must be 0 to 3)", block, dim);
    if (has_entities_ && !partitioned_ && !entities_[dim].count(tag))
      fail_at(at, "{} block of {} entity {}, which $Entities does not declare", block,
              dim_word(dim), tag);
  }

  void add_node(long long tag, std::size_t at) {
    const auto [it, inserted] = nodes_.emplace(tag, at);
    if (!inserted) fail_at(at, "node {} is defined twice (first at line {})", tag, it->second + 1);
  }

  void read_nodes_4(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$Nodes", at);
    const std::size_t header = at;
    need(t, 4, at, "$Nodes header (blocks, nodes, min tag, max tag)");
    const long long n_blocks = at_least(t[0], 0, at, "number of node blocks");
    const long long n_nodes = at_least(t[1], 0, at, "number of nodes");
    const long long min_tag = at_least(t[2], 0, at, "smallest node tag");
    const long long max_tag = at_least(t[3], 0, at, "largest node tag");
    long long found = 0;
    for (long long b = 0; b < n_blocks; ++b) {
      t = section_line(start, "$Nodes", at);
      need(t, 4, at, "node block header (entity dimension, entity tag, parametric, nodes)");
      const long long dim = integer(t[0], at, "node block entity dimension");
      const long long entity = integer(t[1], at, "node block entity tag");
      require_entity(dim, entity, at, "node");
      const long long parametric = integer(t[2], at, "node block parametric flag");
      if (parametric != 0 && parametric != 1)
        fail_at(at, "node block: parametric flag {} (must be 0 or 1)", parametric);
      const long long n = at_least(t[3], 0, at, "nodes in the block");
      std::vector<long long> tags;
      for (long long i = 0; i < n; ++i) {
        t = section_line(start, "$Nodes", at);
        need(t, 1, at, "node tag");
        const long long tag = at_least(t[0], 1, at, "node tag");
        if (tag < min_tag || tag > max_tag)
          fail_at(at, "node {} is outside the range {}..{} that $Nodes declares at line {}", tag,
                  min_tag, max_tag, header + 1);
        add_node(tag, at);
        tags.push_back(tag);
      }
      const std::size_t n_values = 3 + (parametric ? static_cast<std::size_t>(dim) : 0);
      for (long long i = 0; i < n; ++i) {
        t = section_line(start, "$Nodes", at);
        need(t, n_values, at, fmt::format("coordinates of node {}", tags[i]));
        for (const std::string_view v : t) number(v, at, fmt::format("node {}", tags[i]));
      }
      found += n;
    }
    if (found != n_nodes)
      fail_at(header, "$Nodes declares {} nodes, its {} block(s) hold {}", n_nodes, n_blocks,
              found);
    expect_end(start, "$Nodes");
  }

  void read_nodes_2(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$Nodes", at);
    need(t, 1, at, "$Nodes count");
    const long long n = at_least(t[0], 0, at, "number of nodes");
    for (long long i = 0; i < n; ++i) {
      t = section_line(start, "$Nodes", at);
      need(t, 4, at, "node (tag x y z)");
      const long long tag = at_least(t[0], 1, at, "node tag");
      for (std::size_t k = 1; k < 4; ++k) number(t[k], at, fmt::format("node {}", tag));
      add_node(tag, at);
    }
    expect_end(start, "$Nodes");
  }

  void add_element(long long tag, std::size_t at) {
    const auto [it, inserted] = elements_.emplace(tag, at);
    if (!inserted)
      fail_at(at, "element {} is defined twice (first at line {})", tag, it->second + 1);
  }

  /// The type `type` of `what` (an element, a block): libgmsh gives up on a type it does not
  /// know and leaves the file open (a descriptor lost per file), so an unknown type is refused.
  /// `what` makes the name (called only on failure: no formatting per element).
  template <typename What>
  ElementType known_type(long long type, std::size_t at, What&& what) const {
    const std::optional<ElementType> info = element_type(type);
    if (!info)
      fail_at(at,
              "{}: element type {} is not a Gmsh type Mortise knows (GmshDefines.h types 1 to 31, "
              "36, 37, 92 and 93)",
              what(), type);
    return *info;
  }

  /// Checks an element's node tags t[first..] against $Nodes and the type's node count.
  void check_element_nodes(const Tokens& t, std::size_t first, long long tag, long long type,
                           std::size_t at) const {
    const std::size_t given = t.size() - first;
    const ElementType info = known_type(type, at, [&] { return fmt::format("element {}", tag); });
    if (given != static_cast<std::size_t>(info.nodes))
      fail_at(at, "element {}: {} node tag(s) given, a {} (Gmsh type {}) has {}", tag, given,
              info.name, type, info.nodes);
    if (given == 0) fail_at(at, "element {}: no node tags", tag);
    for (std::size_t k = first; k < t.size(); ++k) {
      long long node = 0;
      const auto [end, ec] = std::from_chars(t[k].data(), t[k].data() + t[k].size(), node);
      if (ec != std::errc() || end != t[k].data() + t[k].size())
        fail_at(at, "element {}: node tag '{}' is not an integer (or out of range)", tag, t[k]);
      if (!nodes_.count(node))
        fail_at(at, "element {}: node {} is not defined in $Nodes", tag, node);
    }
  }

  void read_elements_4(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$Elements", at);
    const std::size_t header = at;
    need(t, 4, at, "$Elements header (blocks, elements, min tag, max tag)");
    const long long n_blocks = at_least(t[0], 0, at, "number of element blocks");
    const long long n_elements = at_least(t[1], 0, at, "number of elements");
    const long long min_tag = at_least(t[2], 0, at, "smallest element tag");
    const long long max_tag = at_least(t[3], 0, at, "largest element tag");
    long long found = 0;
    for (long long b = 0; b < n_blocks; ++b) {
      t = section_line(start, "$Elements", at);
      need(t, 4, at, "element block header (entity dimension, entity tag, element type, elements)");
      const long long dim = integer(t[0], at, "element block entity dimension");
      const long long entity = integer(t[1], at, "element block entity tag");
      require_entity(dim, entity, at, "element");
      const long long type = integer(t[2], at, "element type");
      const ElementType info = known_type(type, at, [&] {
        return fmt::format("element block of {} entity {}", dim_word(dim), entity);
      });
      if (info.dim != dim)
        fail_at(at, "element block of {} entity {} holds {} elements (dimension {})", dim_word(dim),
                entity, info.name, info.dim);
      const long long n = at_least(t[3], 0, at, "elements in the block");
      for (long long i = 0; i < n; ++i) {
        t = section_line(start, "$Elements", at);
        const long long tag = at_least(t[0], 1, at, "element tag");
        if (tag < min_tag || tag > max_tag)
          fail_at(at, "element {} is outside the range {}..{} that $Elements declares at line {}",
                  tag, min_tag, max_tag, header + 1);
        check_element_nodes(t, 1, tag, type, at);
        add_element(tag, at);
      }
      found += n;
    }
    if (found != n_elements)
      fail_at(header, "$Elements declares {} elements, its {} block(s) hold {}", n_elements,
              n_blocks, found);
    expect_end(start, "$Elements");
  }

  void read_elements_2(std::size_t start) {
    std::size_t at = 0;
    Tokens t = section_line(start, "$Elements", at);
    need(t, 1, at, "$Elements count");
    const long long n = at_least(t[0], 0, at, "number of elements");
    for (long long i = 0; i < n; ++i) {
      t = section_line(start, "$Elements", at);
      if (t.size() < 3) fail_at(at, "element: expected 'tag type n_tags tags... nodes...'");
      const long long tag = at_least(t[0], 1, at, "element tag");
      const long long type = at_least(t[1], 1, at, fmt::format("element {}: type", tag));
      const long long n_tags = at_least(t[2], 0, at, fmt::format("element {}: tag count", tag));
      if (t.size() < 3 + static_cast<std::size_t>(n_tags))
        fail_at(at, "element {}: the line ends before its {} tags", tag, n_tags);
      for (long long k = 0; k < n_tags; ++k) integer(t[3 + k], at, "element tag value");
      check_element_nodes(t, 3 + static_cast<std::size_t>(n_tags), tag, type, at);
      add_element(tag, at);
    }
    expect_end(start, "$Elements");
  }

  std::string file_;
  std::vector<std::string_view> lines_;
  std::size_t next_ = 0;
  bool v4_ = false;
  bool has_entities_ = false;
  bool partitioned_ = false;
  std::array<std::set<long long>, 4> entities_;
  std::unordered_map<long long, std::size_t> nodes_;     // tag -> line index
  std::unordered_map<long long, std::size_t> elements_;  // tag -> line index
};

}  // namespace

bool check_gmsh_text(std::string_view text, const std::string& file) {
  return Checker(text, file).run();
}

}  // namespace mortise::meshio
