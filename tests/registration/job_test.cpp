// One registration job (job.hpp) as `mocapreg register` and a batch run it: on a mesh prepared
// once, it gives what it gives when it reads the mesh itself.

#include <gtest/gtest.h>

#include "pgm/error.hpp"
#include "registration/job.hpp"
#include "registration/markers.hpp"
#include "registration/result_io.hpp"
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
  const PreparedMesh prepared = prepare_mesh(q);
  ASSERT_TRUE(prepared.proposal);
  const TrialRegistration read = register_trial(q), shared = register_trial(q, prepared);
  EXPECT_EQ(vertices(shared.result), vertices(read.result));
  EXPECT_EQ(shared.frames.size(), 4u);  // 0:4 is frames 0 to 3
  EXPECT_EQ(shared.info.priors, "proposed from the mesh");
  // A mesh prepared without a proposal (for the paper's method, with priors given, which needs
  // none) cannot stand in for priors the request lacks.
  RegistrationRequest with_priors = q;
  with_priors.priors = "priors.json";  // not read by prepare_mesh
  with_priors.options.method = Method::Paper;
  const PreparedMesh bare = prepare_mesh(with_priors);
  EXPECT_FALSE(bare.proposal);
  try {
    register_trial(q, bare);
    ADD_FAILURE() << "registered with neither priors nor a proposal";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no priors"), std::string::npos) << e.what();
  }
}

// With priors given, the body fit's places come from the prepared mesh's proposal (a batch
// proposes once per mesh): the same answer as a Registrar that proposes them itself.
TEST(Job, GivenPriorsTakeTheirPlacesFromThePreparedProposal) {
  SKIP_WITHOUT_DATA("mocap/07_01.c3d");
  SKIP_WITHOUT_DATA("mesh/base.obj");
  RegistrationRequest q = base_obj_request();
  q.frames = "0:1";
  const PreparedMesh proposed = prepare_mesh(q);
  const auto dir = test_support::temp_dir("job-priors");
  q.priors = (dir / "priors.json").string();
  write_priors(q.priors, step_priors(*proposed.proposal));
  const PreparedMesh prepared = prepare_mesh(q);
  ASSERT_TRUE(prepared.proposal);  // for the places, though the priors are given
  const TrialRegistration shared = register_trial(q, prepared);
  EXPECT_EQ(shared.info.priors, q.priors);
  const Registrar itself(prepared.mesh, prepared.candidates, MarkerSet::cmu41(),
                         read_priors(q.priors));
  EXPECT_EQ(vertices(shared.result), vertices(itself.run(read_markers(q.markers).frame(0))));
}
