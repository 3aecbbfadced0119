// The batch manifest reader (manifest.hpp).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pgm/error.hpp"
#include "registration/manifest.hpp"

namespace registration {
namespace {

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "pgmreg_manifest_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(Manifest, ResolvesPathsAndReadsOptionalColumns) {
  const fs::path p = write("m.csv",
                           "\n trial,mesh,priors,frames,mesh_group,mesh_units\r\n"
                           "s1/a.c3d,../mesh.obj,p.json,0:10:2,body helper,dm\n\n"
                           "\"s2/b, \"\"x\"\".c3d\",/abs/m.obj,,,,\n");
  // The header has a leading space: " trial" is an unknown column.
  EXPECT_THROW(read_manifest(p), pgm::ParseError);
  const fs::path q = write("q.csv",
                           "trial,mesh,priors,frames,mesh_group,mesh_units\r\n"
                           "s1/a.c3d,../mesh.obj,p.json,0:10:2,body helper,dm\n\n"
                           "\"s2/b, \"\"x\"\".c3d\",/abs/m.obj,,,,\n");
  const auto rows = read_manifest(q);
  ASSERT_EQ(rows.size(), 2u);
  const fs::path dir = q.parent_path();
  EXPECT_EQ(rows[0].line, 2u);
  EXPECT_EQ(rows[0].trial, (dir / "s1/a.c3d").lexically_normal().string());
  EXPECT_EQ(rows[0].mesh, (dir / "../mesh.obj").lexically_normal().string());
  EXPECT_EQ(rows[0].frames, "0:10:2");
  EXPECT_EQ(rows[0].mesh_units, "dm");
  EXPECT_EQ(rows[0].mesh_groups, (std::vector<std::string>{"body", "helper"}));
  EXPECT_EQ(rows[0].result_name, "s1_a.json");
  EXPECT_EQ(rows[1].line, 4u);
  EXPECT_EQ(rows[1].mesh, "/abs/m.obj");
  EXPECT_TRUE(rows[1].priors.empty());
  EXPECT_EQ(rows[1].result_name, "s2_b, \"x\".json");
}

TEST(Manifest, BadManifestsNameTheFileAndLine) {
  const auto error = [](const std::string& text) {
    try {
      read_manifest(write("bad.csv", text));
    } catch (const pgm::ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("").find("no header"), std::string::npos);
  EXPECT_NE(error("trial,mesh\n").find("\"priors\" column"), std::string::npos);
  EXPECT_NE(error("trial,mesh,priors,colour\n").find("unknown column"), std::string::npos);
  EXPECT_NE(error("trial,mesh,priors\na,b\n").find(":2"), std::string::npos);
  EXPECT_NE(error("trial,mesh,priors\n,b,c\n").find("needs a trial"), std::string::npos);
  EXPECT_NE(error("trial,mesh,priors\n\"a,b,c\n").find("not closed"), std::string::npos);
  EXPECT_NE(error("trial,mesh,priors\na,b,c\na,b,d\n").find("already on line 2"),
            std::string::npos);
  EXPECT_EQ(read_manifest(write("empty.csv", "trial,mesh,priors\n")).size(), 0u);
}

}  // namespace
}  // namespace registration
