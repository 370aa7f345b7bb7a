#include "tryon/motion/joint_mapping.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace tryon::motion {

namespace {

bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }
bool is_alnum(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

std::string lower_alnum(std::string_view s) {
  std::string out;
  for (char c : s)
    if (is_alnum(c)) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

// Limb patterns per role, in priority order.
struct LimbRole {
  JointRole role;
  std::vector<std::string> patterns;
};

const std::vector<LimbRole>& limb_roles() {
  static const std::vector<LimbRole> roles = {
      {JointRole::Hip, {"upleg", "upperleg", "upperleg01", "thigh", "hip"}},
      {JointRole::Knee, {"leg", "lowerleg", "lowerleg01", "shin", "calf", "knee"}},
      {JointRole::Ankle, {"foot", "ankle"}},
      {JointRole::Toe, {"toebase", "toe", "toes", "toe0", "toe31", "toe11"}},
      {JointRole::Shoulder, {"arm", "upperarm", "upperarm01", "shoulder"}},
      {JointRole::Elbow, {"forearm", "lowerarm", "lowerarm01", "elbow"}},
      {JointRole::Wrist, {"wrist", "hand"}}};
  return roles;
}

bool is_limb_base(const std::string& base) {
  for (const LimbRole& r : limb_roles())
    if (std::find(r.patterns.begin(), r.patterns.end(), base) != r.patterns.end()) return true;
  return false;
}

std::vector<int> depths(const BvhMotion& m) {
  std::vector<int> d(m.joints.size(), 0);
  for (std::size_t j = 1; j < m.joints.size(); ++j) d[j] = d[m.joints[j].parent] + 1;
  return d;
}

// True if a is a proper ancestor of b.
bool is_ancestor(const BvhMotion& m, int a, int b) {
  for (int p = m.joints[b].parent; p >= 0; p = m.joints[p].parent)
    if (p == a) return true;
  return false;
}

}  // namespace

const char* to_string(MappingOrigin origin) {
  switch (origin) {
    case MappingOrigin::None: return "none";
    case MappingOrigin::Automatic: return "automatic";
    case MappingOrigin::Override: return "override";
  }
  return "?";
}

int JointMapping::num_mapped() const {
  return static_cast<int>(std::count_if(source.begin(), source.end(), [](int s) { return s >= 0; }));
}

NormalisedJointName normalise_joint_name(std::string_view name) {
  const std::size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
  for (std::string_view bip : {"Bip001", "Bip01"}) {
    if (istarts_with(name, bip) && name.size() > bip.size() && !is_alnum(name[bip.size()])) {
      name.remove_prefix(bip.size() + 1);
      break;
    }
  }
  NormalisedJointName out;
  // Suffix: separator and a single L or R.
  if (name.size() >= 3 && !is_alnum(name[name.size() - 2])) {
    const char c = name.back();
    if (c == 'L' || c == 'l' || c == 'R' || c == 'r') {
      out.side = (c == 'L' || c == 'l') ? Side::Left : Side::Right;
      name.remove_suffix(2);
    }
  }
  if (out.side == Side::Center) {
    if (istarts_with(name, "left") && name.size() > 4) {
      out.side = Side::Left;
      name.remove_prefix(4);
    } else if (istarts_with(name, "right") && name.size() > 5) {
      out.side = Side::Right;
      name.remove_prefix(5);
    } else if (name.size() >= 3 && (name[0] == 'L' || name[0] == 'l' || name[0] == 'R' || name[0] == 'r')) {
      const Side side = (name[0] == 'L' || name[0] == 'l') ? Side::Left : Side::Right;
      if (!is_alnum(name[1])) {  // "L_Thigh", "r.hand", "L Thigh"
        out.side = side;
        name.remove_prefix(2);
      } else if (is_upper(name[0]) && is_upper(name[1])) {  // "LHipJoint", "RThumb"
        out.side = side;
        name.remove_prefix(1);
      } else if (!is_upper(name[0]) && is_limb_base(lower_alnum(name.substr(1)))) {  // "lhand", "rfoot"
        out.side = side;
        name.remove_prefix(1);
      }
    }
  }
  out.base = lower_alnum(name);
  return out;
}

namespace {

// The spine path of MakeHuman's default skeleton: spine05, spine04, ..., spine01.
bool is_makehuman_spine(const BvhMotion& m, const std::vector<int>& path) {
  constexpr const char* names[] = {"spine05", "spine04", "spine03", "spine02", "spine01"};
  if (path.size() != 5) return false;
  for (int i = 0; i < 5; ++i)
    if (normalise_joint_name(m.joints[path[i]].name).base != names[i]) return false;
  return true;
}

}  // namespace

JointMapping automatic_joint_mapping(const BvhMotion& m, const Skeleton& ours) {
  JointMapping map;
  map.source.assign(ours.joints.size(), -1);
  map.origin.assign(ours.joints.size(), MappingOrigin::None);
  const int n = static_cast<int>(m.joints.size());
  if (n == 0) return map;
  std::vector<NormalisedJointName> names(n);
  for (int j = 0; j < n; ++j) names[j] = normalise_joint_name(m.joints[j].name);
  const std::vector<int> depth = depths(m);
  std::set<int> used;

  auto set = [&](int ours_joint, int src) {
    if (ours_joint < 0 || src < 0) return;
    map.source[ours_joint] = src;
    map.origin[ours_joint] = MappingOrigin::Automatic;
    used.insert(src);
  };
  // The candidate nearest the root, then first in the file.
  auto best = [&](const std::vector<int>& candidates) {
    int b = -1;
    for (int c : candidates)
      if (b < 0 || depth[c] < depth[b]) b = c;
    return b;
  };

  // Limbs, chain by chain.
  const std::vector<JointRole> leg = {JointRole::Hip, JointRole::Knee, JointRole::Ankle, JointRole::Toe};
  const std::vector<JointRole> arm = {JointRole::Shoulder, JointRole::Elbow, JointRole::Wrist};
  for (Side side : {Side::Left, Side::Right}) {
    for (const std::vector<JointRole>* chain : {&leg, &arm}) {
      int above = -1;
      for (JointRole role : *chain) {
        const auto& patterns =
            std::find_if(limb_roles().begin(), limb_roles().end(), [&](const LimbRole& r) { return r.role == role; })
                ->patterns;
        int chosen = -1;
        for (const std::string& pattern : patterns) {
          std::vector<int> candidates;
          for (int j = 0; j < n; ++j)
            if (names[j].side == side && names[j].base == pattern && !used.count(j) &&
                (above < 0 || is_ancestor(m, above, j)))
              candidates.push_back(j);
          chosen = best(candidates);
          if (chosen >= 0) break;
        }
        const auto targets = ours.joints_with_role(role, side);
        if (chosen >= 0 && !targets.empty()) set(targets[0], chosen);
        if (chosen >= 0) above = chosen;
        else break;  // the rest of the chain must lie below this joint
      }
    }
  }

  // Neck and head.
  const auto our_neck = ours.joints_with_role(JointRole::Neck);
  const auto our_head = ours.joints_with_role(JointRole::Head);
  int neck = -1, head = -1;
  {
    std::vector<int> candidates;
    for (int j = 0; j < n; ++j)
      if (names[j].side == Side::Center && names[j].base.find("neck") != std::string::npos && !used.count(j))
        candidates.push_back(j);
    neck = best(candidates);
    candidates.clear();
    for (int j = 0; j < n; ++j)
      if (names[j].side == Side::Center && names[j].base == "head" && !used.count(j) &&
          (neck < 0 || is_ancestor(m, neck, j)))
        candidates.push_back(j);
    head = best(candidates);
  }
  if (!our_neck.empty()) set(our_neck[0], neck);
  if (!our_head.empty()) set(our_head[0], head);

  // Pelvis: the lowest common ancestor of the hips and the neck.
  std::vector<int> anchors;
  for (Side side : {Side::Left, Side::Right}) {
    const auto hip = ours.joints_with_role(JointRole::Hip, side);
    if (!hip.empty() && map.source[hip[0]] >= 0) anchors.push_back(map.source[hip[0]]);
  }
  if (neck >= 0) anchors.push_back(neck);
  int pelvis = 0;
  if (anchors.size() >= 2) {
    // Walk up from the first anchor until the joint is an ancestor of every anchor.
    int a = m.joints[anchors[0]].parent;
    while (a > 0) {
      bool all = true;
      for (int x : anchors)
        if (!is_ancestor(m, a, x)) all = false;
      if (all) break;
      a = m.joints[a].parent;
    }
    pelvis = a < 0 ? 0 : a;
  }
  const auto our_pelvis = ours.joints_with_role(JointRole::Pelvis);
  if (!our_pelvis.empty() && !used.count(pelvis)) set(our_pelvis[0], pelvis);

  // Spine: the joints strictly between pelvis and neck.
  const auto our_spine = ours.joints_with_role(JointRole::Spine);
  if (neck >= 0 && !our_spine.empty() && is_ancestor(m, pelvis, neck)) {
    std::vector<int> path;
    for (int p = m.joints[neck].parent; p >= 0 && p != pelvis; p = m.joints[p].parent) path.push_back(p);
    std::reverse(path.begin(), path.end());
    const int k = static_cast<int>(path.size());
    const int ns = static_cast<int>(our_spine.size());
    if (is_makehuman_spine(m, path) && ns == 3) {
      // MakeHuman's default skeleton: spine05 starts at the pelvis and our skeleton
      // made from its base mesh puts spine_1..3 at the heads of spine03, spine02 and
      // spine01 (joint-spine-3, -2, -1 in data/skeleton/makehuman_joints.json).
      for (int i = 0; i < 3; ++i) set(our_spine[i], path[2 + i]);
    } else if (k >= 1 && ns >= 1) {
      if (k == 1 || ns == 1) {
        set(our_spine[0], path[0]);
      } else if (k >= ns) {
        for (int i = 0; i < ns; ++i)
          set(our_spine[i], path[static_cast<int>(std::lround(static_cast<double>(i) * (k - 1) / (ns - 1)))]);
      } else {
        for (int i = 0; i < k; ++i)
          set(our_spine[static_cast<int>(std::lround(static_cast<double>(i) * (ns - 1) / (k - 1)))], path[i]);
      }
    }
  }
  return map;
}

void apply_mapping_overrides(JointMapping& mapping, const BvhMotion& motion, const Skeleton& ours,
                             std::string_view json_text, const std::string& name) {
  using nlohmann::json;
  json j = parse_json_text(json_text, name);
  if (!j.is_object() || !j.contains("mapping") || !j["mapping"].is_object())
    throw InvalidInput(name + ": expected {\"mapping\": {\"<our joint>\": \"<BVH joint>\" or null, ...}}");
  if (mapping.source.size() != ours.joints.size()) {
    mapping.source.assign(ours.joints.size(), -1);
    mapping.origin.assign(ours.joints.size(), MappingOrigin::None);
  }
  for (const auto& [key, value] : j["mapping"].items()) {
    const int k = ours.find(key);
    if (k < 0) {
      std::string names;
      for (const SkeletonJoint& sj : ours.joints) names += (names.empty() ? "" : ", ") + sj.name;
      throw InvalidInput(name + ": '" + key + "' is not a joint of our skeleton (" + names + ")");
    }
    if (value.is_null()) {
      mapping.source[k] = -1;
      mapping.origin[k] = MappingOrigin::Override;
      continue;
    }
    if (!value.is_string())
      throw InvalidInput(name + ": the value for '" + key + "' must be a BVH joint name or null");
    const int s = motion.find_joint(value.get<std::string>());
    if (s < 0)
      throw InvalidInput(name + ": '" + key + "' maps to '" + value.get<std::string>() +
                         "', which is not a joint of the BVH file");
    mapping.source[k] = s;
    mapping.origin[k] = MappingOrigin::Override;
  }
}

void apply_mapping_overrides(JointMapping& mapping, const BvhMotion& motion, const Skeleton& ours,
                             const std::filesystem::path& path) {
  apply_mapping_overrides(mapping, motion, ours, read_file_to_string(path), path.string());
}

void check_joint_mapping(const JointMapping& mapping, const BvhMotion& m, const Skeleton& ours) {
  if (mapping.source.size() != ours.joints.size())
    throw InvalidInput("the joint mapping has " + std::to_string(mapping.source.size()) + " entries, our skeleton " +
                       std::to_string(ours.joints.size()) + " joints");
  if (ours.joints.empty() || mapping.source[0] < 0)
    throw InvalidInput("our root joint '" + (ours.joints.empty() ? std::string("?") : ours.joints[0].name) +
                       "' is not mapped to any BVH joint: name it in a mapping file");
  std::vector<int> owner(m.joints.size(), -1);
  for (std::size_t k = 0; k < ours.joints.size(); ++k) {
    const int s = mapping.source[k];
    if (s < 0) continue;
    if (s >= static_cast<int>(m.joints.size()))
      throw InvalidInput("joint '" + ours.joints[k].name + "' is mapped to a BVH joint index out of range");
    if (owner[s] >= 0)
      throw InvalidInput("BVH joint '" + m.joints[s].name + "' is mapped to both '" + ours.joints[owner[s]].name +
                         "' and '" + ours.joints[k].name + "'");
    owner[s] = static_cast<int>(k);
    int a = ours.joints[k].parent;
    while (a >= 0 && mapping.source[a] < 0) a = ours.joints[a].parent;
    if (a >= 0 && !is_ancestor(m, mapping.source[a], s))
      throw InvalidInput("'" + ours.joints[k].name + "' is mapped to BVH joint '" + m.joints[s].name +
                         "', which is not below '" + m.joints[mapping.source[a]].name + "' (mapped to '" +
                         ours.joints[a].name + "') in the BVH hierarchy");
  }
}

}  // namespace tryon::motion
