#pragma once
// The shared data's base.obj with MakeHuman's rig, targets and landmarks, loaded once per test
// program (tests using it skip with SKIP_WITHOUT_DATA(test_support::kMakeHumanRig)).

#include "registration/subjects.hpp"
#include "test_support.hpp"

namespace test_support {

inline constexpr const char* kMakeHumanRig = "mesh/makehuman/default.mhskel";

inline const registration::BaseBody& base_body() {
  static const registration::BaseBody b = registration::load_base_body(shared_data());
  return b;
}

}  // namespace test_support
