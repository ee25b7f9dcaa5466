// hanim-view built without GLFW: only --headless works.
#include <cstdio>

#include "view.hpp"

namespace hanim::view {

int run_window(const Options&) {
  std::fputs(
      "hanim-view: window mode was not built (GLFW 3.3 was not found when configuring); use "
      "--headless\n",
      stderr);
  return 1;
}

}  // namespace hanim::view
