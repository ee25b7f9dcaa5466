#include "hanim/hanim/skin.hpp"

#include <algorithm>
#include <cmath>

namespace hanim {

namespace {
template <typename T>
const T* field(const vrml::Node& n, const char* name) {
  const vrml::Value* v = n.get(name);
  return v ? std::get_if<T>(v) : nullptr;
}

// One problem counted over many vertices: reported once, with its first occurrence.
struct Tally {
  std::size_t count = 0;
  std::string first;
  void add(const std::string& where) {
    if (count++ == 0) first = where;
  }
};
}  // namespace

SkinResult build_skin(const Skeleton& skeleton, const std::string& file) {
  SkinResult out;
  SkinBinding& skin = out.skin;
  const vrml::Node* hn = skeleton.humanoid_node;
  auto report = [&](ErrorCode code, const vrml::Node& at, const std::string& detail) {
    out.diagnostics.push_back({Severity::Warning, code, file, at.line, at.column,
                               std::string(message_text(code)) + ": " + detail});
  };

  const std::vector<vrml::Vec3f>* points = nullptr;
  if (hn)
    if (const auto* c = field<vrml::Node*>(*hn, "skinCoord"); c && *c) {
      skin.coord = *c;
      points = field<std::vector<vrml::Vec3f>>(**c, "point");
    }
  bool any_weights = false;
  for (const vrml::Node* j : skeleton.joint_nodes)
    if (const auto* idx = field<std::vector<std::int32_t>>(*j, "skinCoordIndex");
        idx && !idx->empty())
      any_weights = true;
  out.present = skin.coord != nullptr || any_weights;
  if (!out.present) return out;
  if (!points) {
    if (any_weights && hn)
      report(ErrorCode::SkinNoCoordinates, *hn, "humanoid '" + skeleton.name + "'");
    return out;
  }

  const std::size_t nv = points->size();
  skin.vertex_count = nv;
  skin.rest_positions.reserve(nv);
  for (const vrml::Vec3f& p : *points) skin.rest_positions.push_back({p.x, p.y, p.z});

  // All influences per vertex first; cut to kInfluences afterwards.
  std::vector<std::vector<std::pair<float, std::uint16_t>>> infl(nv);
  Tally out_of_range, bad_weight;
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const vrml::Node& jn = *skeleton.joint_nodes[j];
    const auto* idx = field<std::vector<std::int32_t>>(jn, "skinCoordIndex");
    if (!idx || idx->empty()) continue;
    const auto* w = field<std::vector<float>>(jn, "skinCoordWeight");
    const std::size_t nw = w ? w->size() : 0;
    if (nw != idx->size())
      report(ErrorCode::SkinWeightCountMismatch, jn,
             "joint '" + skeleton.joint_names[j] + "' has " + std::to_string(idx->size()) +
                 " indices and " + std::to_string(nw) + " weights" +
                 (nw == 0 ? " (weight 1 used)" : " (extra entries ignored)"));
    const std::size_t n = nw == 0 ? idx->size() : std::min(nw, idx->size());
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t v = (*idx)[k];
      const float weight = nw == 0 ? 1.0f : (*w)[k];
      if (v < 0 || static_cast<std::size_t>(v) >= nv) {
        out_of_range.add("joint '" + skeleton.joint_names[j] + "' index " + std::to_string(v));
      } else if (!std::isfinite(weight) || weight < 0) {
        bad_weight.add("joint '" + skeleton.joint_names[j] + "' vertex " + std::to_string(v));
      } else if (weight > 0) {
        infl[v].push_back({weight, static_cast<std::uint16_t>(j)});
      }
    }
  }
  const vrml::Node& at = *hn;
  if (out_of_range.count)
    report(ErrorCode::SkinIndexOutOfRange, at,
           std::to_string(out_of_range.count) + " entries, first " + out_of_range.first +
               " (skinCoord has " + std::to_string(nv) + " points)");
  if (bad_weight.count)
    report(ErrorCode::SkinBadWeight, at,
           std::to_string(bad_weight.count) + " entries, first " + bad_weight.first);

  constexpr int K = SkinBinding::kInfluences;
  skin.joints.assign(nv * K, 0);
  skin.weights.assign(nv * K, 0.0f);
  Tally unweighted, bad_sum, too_many;
  for (std::size_t v = 0; v < nv; ++v) {
    auto& list = infl[v];
    if (list.empty()) {
      unweighted.add("vertex " + std::to_string(v));
      skin.weights[v * K] = 1.0f;  // joint 0, the root
      continue;
    }
    float sum = 0;
    for (const auto& e : list) sum += e.first;
    if (std::fabs(sum - 1.0f) > 1e-3f)
      bad_sum.add("vertex " + std::to_string(v) + " sums to " + std::to_string(sum));
    if (list.size() > static_cast<std::size_t>(K)) {
      too_many.add("vertex " + std::to_string(v) + " has " + std::to_string(list.size()));
      std::partial_sort(list.begin(), list.begin() + K, list.end(),
                        [](const auto& a, const auto& b) { return a.first > b.first; });
      list.resize(K);
      sum = 0;
      for (const auto& e : list) sum += e.first;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      skin.joints[v * K + i] = list[i].second;
      skin.weights[v * K + i] = list[i].first / sum;
    }
  }
  if (unweighted.count)
    report(ErrorCode::SkinUnweightedVertex, at,
           std::to_string(unweighted.count) + " vertices, first " + unweighted.first +
               " (bound to '" + skeleton.joint_names[0] + "')");
  if (bad_sum.count)
    report(ErrorCode::SkinWeightSum, at,
           std::to_string(bad_sum.count) + " vertices, first " + bad_sum.first + " (normalised)");
  if (too_many.count)
    report(ErrorCode::SkinTooManyInfluences, at,
           std::to_string(too_many.count) + " vertices, first " + too_many.first + " (kept " +
               std::to_string(K) + " largest)");

  // Bind matrices: the rest pose's model matrices, inverted.
  FkSetup setup = make_fk_setup(skeleton);
  std::vector<Mat4> rest_model(skeleton.joint_count());
  // The rest pose of the skeleton the setup was made from: the sizes match.
  (void)compute_model_matrices(setup, Pose::rest(skeleton), rest_model);
  skin.inverse_bind.reserve(rest_model.size());
  // Skin points are in the humanoid's space, before its own transform: bring them to model
  // space (base) and then into each joint's rest frame.
  for (const Mat4& m : rest_model)
    skin.inverse_bind.push_back(mul_affine(inverse_affine(m), setup.base));
  return out;
}

void skin_vertices(const SkinBinding& skin, std::span<const Mat4> model, std::span<Vec3> out) {
  constexpr int K = SkinBinding::kInfluences;
  for (std::size_t v = 0; v < skin.vertex_count; ++v) {
    Vec3 acc{};
    for (int i = 0; i < K; ++i) {
      float w = skin.weights[v * K + i];
      if (w == 0) continue;
      std::uint16_t j = skin.joints[v * K + i];
      Vec3 p = transform_point(skin.inverse_bind[j], skin.rest_positions[v]);
      acc = acc + w * transform_point(model[j], p);
    }
    out[v] = acc;
  }
}

}  // namespace hanim
