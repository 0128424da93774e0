// The text check of Gmsh .msh files (meshio/gmsh_text_check.h) and the netCDF header check of
// Exodus files (meshio/netcdf_header_check.h): each kind of damage gives an InputError naming the
// file and the line (byte), and read_gmsh / read_exodus refuse the files that crashed or stalled
// libgmsh / libnetcdf (tests/data/fuzz_regressions) instead of crashing.
#include "mortise/meshio/gmsh_text_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/meshio/exodus_reader.h"
#include "mortise/meshio/gmsh_reader.h"
#include "mortise/meshio/netcdf_header_check.h"
#include "support/descriptors.h"
#include "support/mesh_fixtures.h"

namespace mortise::meshio {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path data_dir = fs::path(MORTISE_SOURCE_DIR) / "tests" / "data";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string cube_41 = read(data_dir / "gmsh" / "cube_41.msh");
const std::string cube_22 = read(data_dir / "gmsh" / "cube_22.msh");

/// `text` with the first occurrence of the line `from` replaced by `to` (which may be several
/// lines, or empty to delete it).
std::string replace_line(const std::string& text, const std::string& from, const std::string& to) {
  const std::string needle = "\n" + from + "\n";
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "no line '" << from << "'";
  if (at == std::string::npos) return text;
  return text.substr(0, at + 1) + to + (to.empty() ? "" : "\n") + text.substr(at + needle.size());
}

/// The message of the InputError check_gmsh_text throws, "" when it accepts the text.
std::string message_of(const std::string& text) {
  try {
    check_gmsh_text(text, "m.msh");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GmshTextCheck, FilesGmshWroteAreAccepted) {
  EXPECT_EQ(message_of(cube_41), "");
  EXPECT_EQ(message_of(cube_22), "");
  // Binary files and other versions are left to Gmsh.
  EXPECT_EQ(message_of("$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n\x7f\x7f"), "");
  EXPECT_EQ(message_of("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n"), "");
  // CRLF line ends.
  std::string crlf;
  for (char c : cube_41) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(message_of(crlf), "");
}

TEST(GmshTextCheck, UnknownNodeTagsNameTheElementAndLine) {
  // The crash of issue 13: element 10 names a node that does not exist.
  for (const std::string tag : {"-1", "-5", "99", "2147483648", "0"}) {
    const std::string bad = replace_line(cube_41, "10 13 9 14 10 ", "10 13 9 " + tag + " 10 ");
    EXPECT_THAT(message_of(bad),
                HasSubstr("m.msh:102: element 10: node " + tag + " is not defined in $Nodes"));
  }
  EXPECT_THAT(
      message_of(replace_line(cube_41, "10 13 9 14 10 ", "10 13 9 99999999999999999999 10")),
      HasSubstr("m.msh:102: element 10: node tag '99999999999999999999' is not an integer"));
  const std::string bad_22 =
      replace_line(cube_22, "10 4 2 1 1 13 9 14 10", "10 4 2 1 1 13 9 15 10");
  EXPECT_THAT(message_of(bad_22), HasSubstr("element 10: node 15 is not defined in $Nodes"));
}

TEST(GmshTextCheck, WrongNodeCountForTheElementType) {
  EXPECT_THAT(message_of(replace_line(cube_41, "10 13 9 14 10 ", "10 13 9 14")),
              HasSubstr("m.msh:102: element 10: 3 node tag(s) given, a tet4 (Gmsh type 4) has 4"));
  EXPECT_THAT(message_of(replace_line(cube_22, "10 4 2 1 1 13 9 14 10", "10 4 2 1 1 13 9 14 10 1")),
              HasSubstr("element 10: 5 node tag(s) given, a tet4 (Gmsh type 4) has 4"));
  // A surface element type in a volume entity's block.
  EXPECT_THAT(message_of(replace_line(cube_41, "3 1 4 24", "3 1 2 24")),
              HasSubstr("element block of volume entity 1 holds tri3 elements (dimension 2)"));
}

TEST(GmshTextCheck, TruncatedSections) {
  // The file ends inside $Elements.
  const std::string cut = cube_41.substr(0, cube_41.find("20 6 11 14 7"));
  EXPECT_THAT(message_of(cut), HasSubstr("the file ends inside the $Elements section"));
  // A node block loses a line: the next line is read as its coordinates.
  EXPECT_THAT(message_of(replace_line(cube_41, "0.5 0.5 1", "")),
              HasSubstr("m.msh:84: coordinates of node 14: 4 value(s) on the line, expected 3"));
  EXPECT_THAT(
      message_of(replace_line(cube_22, "14", "15")),
      HasSubstr("m.msh:27: $Nodes section (from line 11) ends early: '$EndNodes' where more "
                "data was expected"));
  // More elements than declared.
  EXPECT_THAT(message_of(replace_line(cube_22, "33", "32")),
              HasSubstr("where $EndElements was expected (more data than declared?)"));
  // No $EndNodes at all.
  EXPECT_THAT(
      message_of(replace_line(cube_22, "$EndNodes", "")),
      HasSubstr(
          "m.msh:27: $Nodes section (from line 11): '$Elements' where $EndNodes was expected"));
  // The declared total against the blocks.
  EXPECT_THAT(message_of(replace_line(cube_41, "4 33 1 33", "4 34 1 34")),
              HasSubstr("$Elements declares 34 elements, its 4 block(s) hold 33"));
}

TEST(GmshTextCheck, DuplicateTags) {
  EXPECT_THAT(message_of(replace_line(cube_41, "11 13 9 12 14 ", "10 13 9 12 14 ")),
              HasSubstr("m.msh:103: element 10 is defined twice (first at line 102)"));
  EXPECT_THAT(message_of(replace_line(cube_22, "2 1 0 0", "1 1 0 0")),
              HasSubstr("m.msh:14: node 1 is defined twice (first at line 13)"));
  EXPECT_THAT(message_of(replace_line(cube_41, "2", "1")), HasSubstr("node 1 is defined twice"));
}

TEST(GmshTextCheck, TagsOutsideTheDeclaredRange) {
  EXPECT_THAT(message_of(replace_line(cube_41, "15 14 1 14", "15 14 1 13")),
              HasSubstr("node 14 is outside the range 1..13 that $Nodes declares at line 42"));
  EXPECT_THAT(message_of(replace_line(cube_41, "4 33 1 33", "4 33 2 33")),
              HasSubstr("element 1 is outside the range 2..33"));
}

TEST(GmshTextCheck, PhysicalGroupsAndEntitiesThatDoNotExist) {
  // A physical name no entity (4.1) or element (2.2) belongs to is harmless: the input reader
  // reports the empty set where the YAML uses it (integration/bad_input_test.cpp).
  EXPECT_THAT(message_of(replace_line(cube_41, "3 1 \"solid\"", "3 7 \"solid\"")),
              ::testing::IsEmpty());
  EXPECT_THAT(message_of(replace_line(cube_22, "2 3 \"zmax\"", "2 5 \"zmax\"")),
              ::testing::IsEmpty());
  // A surface bounded by a curve $Entities does not declare.
  EXPECT_THAT(
      message_of(
          replace_line(cube_41, "1 0 0 0 1 1 0 1 2 4 1 2 3 4 ", "1 0 0 0 1 1 0 1 2 4 1 2 3 99")),
      HasSubstr("surface entity 1 is bounded by curve 99, which is not declared before it"));
  // Elements of an entity $Entities does not declare.
  EXPECT_THAT(message_of(replace_line(cube_41, "3 1 4 24", "3 2 4 24")),
              HasSubstr("element block of volume entity 2, which $Entities does not declare"));
  EXPECT_THAT(message_of(replace_line(cube_41, "3 1 \"solid\"", "3 1 solid")),
              HasSubstr("physical name of (dimension 3, tag 1) is not a quoted string"));
}

TEST(GmshTextCheck, BadNumbers) {
  EXPECT_THAT(message_of(replace_line(cube_22, "2 1 0 0", "2 1 nan 0")),
              HasSubstr("m.msh:14: node 2: 'nan' is not finite"));
  EXPECT_THAT(message_of(replace_line(cube_22, "2 1 0 0", "2 1 1e999 0")),
              HasSubstr("node 2: '1e999' is not a number"));
  EXPECT_THAT(message_of(replace_line(cube_41, "15 14 1 14", "15 x 1 14")),
              HasSubstr("number of nodes: 'x' is not an integer"));
}

// The reader runs the check before Gmsh: the file that crashed libgmsh gives the message.
TEST(GmshTextCheck, ReadGmshReportsInsteadOfCrashing) {
  const fs::path dir = fixtures::temp_dir();
  const fs::path path = dir / "bad.msh";
  std::ofstream(path) << replace_line(cube_41, "10 13 9 14 10 ", "10 13 9 -1 10 ");
  try {
    read_gmsh(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":102: element 10: node -1"));
  }
  std::ofstream(dir / "good.msh") << cube_41;
  EXPECT_EQ(read_gmsh(dir / "good.msh").n_cells(), 24);
}

// libgmsh gives up on an element type it does not know and leaves the file open: a descriptor
// lost per file (tests/data/fuzz_regressions/msh22_unknown_element_type.msh). The check names
// the element; a file libgmsh still refuses leaves nothing open (meshio/descriptor_guard.h).
TEST(GmshTextCheck, UnknownElementTypeIsRefusedWithoutLeavingTheFileOpen) {
  EXPECT_THAT(message_of(replace_line(cube_22, "2 2 2 2 1 1 2 9", "2 202 2 2 1 1 2 9")),
              HasSubstr("m.msh:31: element 2: element type 202 is not a Gmsh type Mortise knows"));
  const fs::path regression = data_dir / "fuzz_regressions" / "msh22_unknown_element_type.msh";
  const int before = fixtures::lowest_free_descriptor();
  for (int i = 0; i < 3; ++i) EXPECT_THROW(read_gmsh(regression), InputError);
  EXPECT_EQ(fixtures::lowest_free_descriptor(), before);
}

// Every input that once crashed or stalled a reader is refused with an Error.
TEST(GmshTextCheck, FuzzRegressionsAreRefused) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(data_dir / "fuzz_regressions")) {
    const fs::path& p = entry.path();
    if (p.extension() == ".msh") {
      EXPECT_THROW(read_gmsh(p), Error) << p;
      ++n;
    } else if (p.extension() == ".exo") {
      EXPECT_THROW(read_exodus(p), Error) << p;
      ++n;
    }
  }
  EXPECT_GE(n, 5);
}

TEST(NetcdfHeaderCheck, DamagedCountsAreRefusedQuickly) {
  const std::string exo = read(data_dir / "fuzz_regressions" / "exodus_long_dimension_name_1.exo");
  const std::vector<unsigned char> bytes(exo.begin(), exo.end());
  try {
    check_netcdf_header(bytes, bytes.size(), "m.exo");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.exo: not a valid netCDF (Exodus II) file: header byte 568: "
                                    "a dimension name of 1768910336 characters"));
  }
  // Truncated inside the header.
  EXPECT_THROW(check_netcdf_header(std::span(bytes).first(100), 100, "m.exo"), InputError);
  // Only the first bytes given: the check stops where they end.
  EXPECT_NO_THROW(check_netcdf_header(std::span(bytes).first(100), 1u << 20, "m.exo"));
  // Not netCDF classic: left to the library.
  const std::vector<unsigned char> hdf5 = {0x89, 'H', 'D', 'F', 0, 0};
  EXPECT_NO_THROW(check_netcdf_header(hdf5, hdf5.size(), "m.exo"));
}

}  // namespace
}  // namespace mortise::meshio
