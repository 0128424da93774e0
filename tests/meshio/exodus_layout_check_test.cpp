// The checks that keep libexodus 6.02 from writing past Mortise's buffers or losing a file
// descriptor on a damaged Exodus file (meshio/exodus_layout_check.h, found by the libFuzzer
// target): each damage is made on a copy of a good file through libnetcdf.
#include "mortise/meshio/exodus_layout_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netcdf.h>

#include <filesystem>
#include <functional>
#include <string>

#include "mortise/base/error.h"
#include "mortise/meshio/exodus_reader.h"
#include "support/descriptors.h"
#include "support/mesh_fixtures.h"

namespace mortise::meshio {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path data_dir = fs::path(MORTISE_SOURCE_DIR) / "tests" / "data";

int id_of(int file, const char* variable) {
  int var = -1;
  EXPECT_EQ(nc_inq_varid(file, variable, &var), NC_NOERR) << variable;
  return var;
}

/// A copy of box_hex8.exo changed by `edit` (in define mode, on the netCDF id).
fs::path damaged(const std::string& name, const std::function<void(int)>& edit) {
  const fs::path path = fixtures::temp_dir() / (name + ".exo");
  fs::copy_file(data_dir / "exodus" / "box_hex8.exo", path, fs::copy_options::overwrite_existing);
  int id = -1;
  EXPECT_EQ(nc_open(path.c_str(), NC_WRITE, &id), NC_NOERR);
  EXPECT_EQ(nc_redef(id), NC_NOERR);
  edit(id);
  EXPECT_EQ(nc_close(id), NC_NOERR);
  return path;
}

std::string refusal(const fs::path& path) {
  try {
    (void)read_exodus(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ExodusLayoutCheck, GoodFilePasses) {
  EXPECT_NO_THROW(check_exodus_layout(data_dir / "exodus" / "box_hex8.exo", "box_hex8.exo"));
  EXPECT_NO_THROW(check_exodus_layout(data_dir / "exodus" / "box_tet4.exo", "box_tet4.exo"));
}

// libexodus' ex_open refused such a file after opening it and kept it open: a descriptor lost
// per try (tests/data/fuzz_regressions/exodus_no_version.exo ran a CI machine out of them).
TEST(ExodusLayoutCheck, MissingVersionIsRefusedWithoutLeavingTheFileOpen) {
  const fs::path path = damaged("no_version", [](int id) { nc_del_att(id, NC_GLOBAL, "version"); });
  const int free_before = fixtures::lowest_free_descriptor();
  for (int i = 0; i < 3; ++i)
    EXPECT_THAT(refusal(path), HasSubstr(path.string() + ": not a valid Exodus II file: it has no "
                                                         "global attribute 'version'"));
  EXPECT_THAT(refusal(data_dir / "fuzz_regressions" / "exodus_no_version.exo"),
              HasSubstr("no global attribute 'version'"));
  EXPECT_EQ(fixtures::lowest_free_descriptor(), free_before);
}

// Mortise sizes its buffers from the dimensions (ExodusFile::ids allocated 4 GB for one).
TEST(ExodusLayoutCheck, DimensionLongerThanTheFileCanHoldIsRefused) {
  EXPECT_THAT(refusal(data_dir / "fuzz_regressions" / "exodus_huge_block_count.exo"),
              HasSubstr("dimension 'num_nso' = 1023410203, more than a file of 863 bytes can "
                        "hold"));
}

// libexodus reads these into one number: several values were written past it.
TEST(ExodusLayoutCheck, ScalarAttributeWithSeveralValuesIsRefused) {
  const float three[] = {7.0f, 7.0f, 7.0f};
  const fs::path version = damaged("three_versions", [&](int id) {
    nc_put_att_float(id, NC_GLOBAL, "version", NC_FLOAT, 3, three);
  });
  EXPECT_THAT(refusal(version),
              HasSubstr("the global attribute 'version' is not one number (3 values"));
  const fs::path word_size = damaged("text_word_size", [](int id) {
    nc_put_att_text(id, NC_GLOBAL, "floating_point_word_size", 1, "8");
  });
  EXPECT_THAT(refusal(word_size),
              HasSubstr("the global attribute 'floating_point_word_size' is not one number"));
  const int old_version = 1;
  const fs::path bad_size = damaged("word_size_5", [&](int id) {
    const int five = 5;
    nc_put_att_int(id, NC_GLOBAL, "floating_point_word_size", NC_INT, 1, &five);
  });
  EXPECT_THAT(refusal(bad_size), HasSubstr("floating-point word size 5 (4 or 8 expected)"));
  const fs::path old = damaged("version_1", [&](int id) {
    nc_put_att_int(id, NC_GLOBAL, "version", NC_INT, 1, &old_version);
  });
  EXPECT_THAT(refusal(old), HasSubstr("Exodus II version 1 (2.0 or later is read)"));
}

// libexodus reads a variable whole into a buffer sized from its conventional dimensions.
TEST(ExodusLayoutCheck, VariableWithOtherDimensionsIsRefused) {
  const fs::path path = damaged("connect_over_nodes", [](int id) {
    nc_rename_var(id, id_of(id, "connect1"), "connect_moved");
    nc_rename_var(id, id_of(id, "coordx"), "connect1");
  });
  EXPECT_THAT(refusal(path), HasSubstr("variable 'connect1' has the dimensions (num_nodes), "
                                       "Exodus II gives it (num_el_in_blk1, num_nod_per_el1)"));
}

TEST(ExodusLayoutCheck, OverlongTitleAndElementTypeAreRefused) {
  const std::string long_text(100, 'x');
  const fs::path title = damaged("long_title", [&](int id) {
    nc_put_att_text(id, NC_GLOBAL, "title", long_text.size(), long_text.c_str());
  });
  EXPECT_THAT(refusal(title), HasSubstr("the title is not text of at most 80 characters"));
  const fs::path type = damaged("long_type", [&](int id) {
    nc_put_att_text(id, id_of(id, "connect1"), "elem_type", 40, long_text.c_str());
  });
  EXPECT_THAT(refusal(type),
              HasSubstr("the element type of 'connect1' is not text of at most 32 characters"));
}

// libexodus 6.02 took the API integer width from the file: "64-bit API" in int64_status made it
// write 8-byte ids and connectivity into Mortise's 4-byte buffers. The file now reads as it is.
TEST(ExodusLayoutCheck, FileInt64StatusDoesNotChangeTheApi) {
  const fs::path path = damaged("int64_api", [](int id) {
    const int all = 0x1FFFF;  // every EX_*_INT64_API and EX_*_INT64_DB bit
    nc_put_att_int(id, NC_GLOBAL, "int64_status", NC_INT, 1, &all);
  });
  const mesh::Mesh good = read_exodus(data_dir / "exodus" / "box_hex8.exo");
  const mesh::Mesh read = read_exodus(path);
  EXPECT_EQ(read.coordinates, good.coordinates);
  ASSERT_EQ(read.blocks.size(), good.blocks.size());
  for (std::size_t b = 0; b < good.blocks.size(); ++b) {
    EXPECT_EQ(read.blocks[b].id, good.blocks[b].id);
    EXPECT_EQ(read.blocks[b].connectivity, good.blocks[b].connectivity);
  }
  ASSERT_EQ(read.side_sets.size(), good.side_sets.size());
  for (std::size_t s = 0; s < good.side_sets.size(); ++s)
    EXPECT_EQ(read.side_sets[s].sides.size(), good.side_sets[s].sides.size());
}

}  // namespace
}  // namespace mortise::meshio
