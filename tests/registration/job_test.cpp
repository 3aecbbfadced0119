// One registration job (job.hpp) as `mocapreg register` and a batch run it: on a mesh prepared
// once, it gives what it gives when it reads the mesh itself.

#include <gtest/gtest.h>

#include "pgm/error.hpp"
#include "registration/job.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

RegistrationRequest base_obj_request() {
  RegistrationRequest q;
  q.mesh = test_support::data_file("mesh/base.obj").string();
  q.mesh_units = LengthUnit::Decimetre;
  q.mesh_groups = {"body"};
  q.markers = test_support::data_file("mocap/07_01.c3d").string();
  q.frames = "0:4";
  return q;
}

std::map<std::string, int> vertices(const Registration& r) {
  std::map<std::string, int> out;
  for (const PlacedMarker& m : r.markers) out[m.name] = m.vertex;
  return out;
}

}  // namespace

TEST(Job, APreparedMeshGivesWhatReadingItGives) {
  SKIP_WITHOUT_DATA("mocap/07_01.c3d");
  SKIP_WITHOUT_DATA("mesh/base.obj");
  const RegistrationRequest q = base_obj_request();  // no priors: proposed from the mesh
  const PreparedMesh prepared = prepare_mesh(q, true);
  ASSERT_TRUE(prepared.proposal);
  const TrialRegistration read = register_trial(q), shared = register_trial(q, prepared);
  EXPECT_EQ(vertices(shared.result), vertices(read.result));
  EXPECT_EQ(shared.frames.size(), 4u);  // 0:4 is frames 0 to 3
  EXPECT_EQ(shared.info.priors, "proposed from the mesh");
  // A mesh prepared without a proposal cannot stand in for priors the request lacks.
  try {
    register_trial(q, prepare_mesh(q, false));
    ADD_FAILURE() << "registered with neither priors nor a proposal";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no priors"), std::string::npos) << e.what();
  }
}
