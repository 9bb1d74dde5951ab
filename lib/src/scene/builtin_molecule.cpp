// The built-in synthetic molecules: atoms as icospheres with CPK colours and van der
// Waals radii, placed in Gaussian clusters of uneven size so that they are unevenly
// spread on screen (the case sort-first load balancing exists for).
#include <algorithm>
#include <new>
#include <cmath>
#include <cstdint>
#include <string>

#include "scene/icosphere.hpp"
#include "scene/bundled_molecule.hpp"
#include "scene/molecule_geometry.hpp"
#include "scene/piece_groups.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"

namespace sb {
namespace {

// SplitMix64: tiny, and identical on every platform (unlike std:: distributions).
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  float uniform() { return static_cast<float>(next() >> 40) / static_cast<float>(1 << 24); }
  /// Standard normal (Box-Muller), cut at 2.5 sigma so stray atoms do not inflate the bounds.
  float gaussian() {
    const float u1 = std::max(uniform(), 1e-7f);
    const float u2 = uniform();
    return std::clamp(std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853f * u2), -2.5f, 2.5f);
  }

 private:
  uint64_t state_;
};

struct Element {
  float share;   // fraction of atoms
  float radius;  // van der Waals, angstrom
  glm::vec3 cpk;
};

// C, O, N, H, S in roughly protein proportions.
constexpr Element kElements[] = {
    {0.50f, 1.70f, {0.56f, 0.56f, 0.56f}}, {0.20f, 1.52f, {1.00f, 0.05f, 0.05f}}, {0.15f, 1.55f, {0.19f, 0.31f, 0.97f}},
    {0.12f, 1.20f, {0.95f, 0.95f, 0.95f}}, {0.03f, 1.80f, {1.00f, 0.78f, 0.20f}},
};

const Element& pickElement(float u) {
  for (const Element& e : kElements) {
    if (u < e.share) return e;
    u -= e.share;
  }
  return kElements[0];
}

Scene makeMolecule(const std::string& name, const BuiltinSceneOptions& options, bool translucent) {
  // Big targets use 80-triangle atoms (as the dissertation's 1kx5 workload); small ones 20.
  const uint32_t level = options.triangles >= 80 * 200 ? 1 : 0;
  const detail::UnitSphere sphere = detail::makeIcosphere(level);
  const uint64_t perAtom = sphere.indices.size() / 3;
  const uint64_t atoms = std::max<uint64_t>(1, (options.triangles + perAtom / 2) / perAtom);
  if (atoms * sphere.vertices.size() > UINT32_MAX) {
    throw Error(ErrorCode::InvalidArgument,
                "builtin scene: too many triangles requested (" + std::to_string(options.triangles) + ")");
  }
  // A share is checked once it is known (buildPieceGroups).
  if (!options.hold)
    detail::checkSceneFits(atoms * sphere.vertices.size(), atoms * sphere.indices.size(), "builtin scene " + name);

  SplitMix64 rng(options.seed);
  const uint32_t clusterCount = 4 + static_cast<uint32_t>(std::min<uint64_t>(20, atoms / 1500));
  struct Cluster {
    glm::vec3 center;
    float weight;
    float sigma;
  };
  std::vector<Cluster> clusters(clusterCount);
  float totalWeight = 0.0f;
  const float spread = 2.2f * std::cbrt(static_cast<float>(atoms));
  for (Cluster& c : clusters) {
    c.center = glm::vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * spread * 0.3f;
    const float u = rng.uniform();
    c.weight = 0.15f + 3.0f * u * u * u;
    totalWeight += c.weight;
  }
  for (Cluster& c : clusters) c.sigma = 0.9f * std::cbrt(static_cast<float>(atoms) * c.weight / totalWeight + 1.0f);

  // Atoms first, then their groups (scene/piece_groups.hpp), then the held atoms' triangles.
  struct Atom {
    glm::vec3 center;
    float radius;
    uint32_t color;
  };
  std::vector<Atom> placed(atoms);
  std::vector<detail::Piece> pieces(atoms);
  const uint32_t sphereTriangles = uint32_t(sphere.indices.size() / 3),
                 sphereVertices = uint32_t(sphere.vertices.size());
  for (uint64_t a = 0; a < atoms; ++a) {
    float pick = rng.uniform() * totalWeight;
    uint32_t ci = 0;
    while (ci + 1 < clusterCount && pick >= clusters[ci].weight) pick -= clusters[ci++].weight;
    const Cluster& c = clusters[ci];
    const glm::vec3 center = c.center + glm::vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * c.sigma;
    const Element& e = pickElement(rng.uniform());
    const float alpha = translucent && (ci % 2 == 1) ? 0.5f : 1.0f;
    placed[a] = {center, e.radius, packColor(glm::vec4(e.cpk, alpha))};
    detail::Piece& piece = pieces[a];
    for (const glm::vec3& v : sphere.vertices) piece.bounds.extend(center + e.radius * v);
    piece.triangles = sphereTriangles;
    piece.vertices = sphereVertices;
    piece.translucent = alpha < 1.0f;
  }
  Scene scene;
  scene.name = name;
  scene.atomCount = atoms;
  detail::buildPieceGroups(
      scene, pieces, options.groupSize,
      [&](Scene& out, uint32_t id) {
        detail::appendSphere(out, sphere, placed[id].center, placed[id].radius, placed[id].color);
      },
      options.hold);
  return scene;
}

}  // namespace

std::vector<std::string> builtinSceneNames() { return {"1hpv", "molecule", "translucent"}; }

Scene makeBuiltinScene(const std::string& name, const BuiltinSceneOptions& options) {
  if (options.triangles == 0) throw Error(ErrorCode::InvalidArgument, "builtin scene: triangle count must be positive");
  try {
    if (name == "1hpv") return detail::bundledMolecule(options);
    const MoleculeOptions& m = options.molecule;
    const bool moleculeOptions =
        m.detail || m.triangles || m.radiusScale != 1.0f || m.dropWaters || m.dropHydrogens || m.allModels || m.bonds;
    if (moleculeOptions && (name == "molecule" || name == "translucent"))
      throw Error(
          ErrorCode::InvalidArgument,
          "builtin scene " + name + ": molecule options apply to 1hpv and molecule files, not to the synthetic scenes");
    if (name == "molecule") return makeMolecule(name, options, false);
    if (name == "translucent") return makeMolecule(name, options, true);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::OutOfMemory, "builtin scene " + name + ": ran out of memory building " +
                                            std::to_string(options.triangles) + " triangles");
  }
  throw Error(ErrorCode::InvalidArgument, "unknown builtin scene '" + name + "' (known: 1hpv, molecule, translucent)");
}

}  // namespace sb
