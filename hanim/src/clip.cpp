#include "hanim/hanim/clip.hpp"

namespace hanim {

int Clip::find_joint(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joint_names.size(); ++i)
    if (joint_names[i] == joint_name) return static_cast<int>(i);
  return -1;
}

}  // namespace hanim
