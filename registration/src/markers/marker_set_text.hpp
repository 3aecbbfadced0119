#pragma once
// The text of the built-in marker sets, compiled in from registration/data/.

namespace registration::detail {
const char* cmu41_marker_set_json();
}
