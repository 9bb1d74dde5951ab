// PDB / mmCIF molecules through gemmi: atoms become icospheres (CPK colours, van der
// Waals radii), optional distance-based bonds become cylinders.
#include <gemmi/gz.hpp>
#include <gemmi/mmread.hpp>

#include <cctype>
#include <cmath>
#include <algorithm>
#include <numeric>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <unordered_map>

#include "scene/icosphere.hpp"
#include "scene/molecule_geometry.hpp"
#include "scene/piece_groups.hpp"
#include "support/stopwatch.hpp"
#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

struct AtomRecord {
  glm::vec3 position;
  gemmi::El element;
  size_t model;
};

// Jmol's CPK palette for the elements of biomolecules; everything else pink.
glm::vec3 cpkColor(gemmi::El el) {
  using gemmi::El;
  switch (el) {
    case El::H:
    case El::D:
      return {1.00f, 1.00f, 1.00f};
    case El::C:
      return {0.56f, 0.56f, 0.56f};
    case El::N:
      return {0.19f, 0.31f, 0.97f};
    case El::O:
      return {1.00f, 0.05f, 0.05f};
    case El::S:
      return {1.00f, 1.00f, 0.19f};
    case El::P:
      return {1.00f, 0.50f, 0.00f};
    case El::F:
    case El::Cl:
      return {0.12f, 0.94f, 0.12f};
    case El::Br:
      return {0.65f, 0.16f, 0.16f};
    case El::I:
      return {0.58f, 0.00f, 0.58f};
    case El::Na:
      return {0.67f, 0.36f, 0.95f};
    case El::K:
      return {0.56f, 0.25f, 0.83f};
    case El::Mg:
      return {0.54f, 1.00f, 0.00f};
    case El::Ca:
      return {0.24f, 1.00f, 0.00f};
    case El::Fe:
      return {0.88f, 0.40f, 0.20f};
    case El::Zn:
      return {0.49f, 0.50f, 0.69f};
    case El::Cu:
      return {0.78f, 0.50f, 0.20f};
    case El::Mn:
      return {0.61f, 0.48f, 0.78f};
    case El::Se:
      return {1.00f, 0.63f, 0.00f};
    default:
      return {1.00f, 0.08f, 0.58f};
  }
}

// (No std::string::ends_with: this file also builds as C++17, see lib/CMakeLists.txt.)
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool isPdbName(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (endsWith(name, ".gz")) name.resize(name.size() - 3);
  return endsWith(name, ".pdb") || endsWith(name, ".ent");
}

// Legacy PDB files (before the 1996 format) put a segment ID and line numbers in
// columns 73-80, where the element (77-78) and charge (79-80) now live; gemmi rejects
// those as charges. Blank the columns out when they are not a valid element + charge,
// so the element is inferred from the atom name instead.
void blankLegacyColumns(char* data, size_t size) {
  size_t start = 0;
  while (start < size) {
    size_t end = start;
    while (end < size && data[end] != '\n') ++end;
    char* line = data + start;
    const size_t length = end - start;
    const bool atom =
        (length >= 6 && std::strncmp(line, "ATOM  ", 6) == 0) || (length >= 6 && std::strncmp(line, "HETATM", 6) == 0);
    if (atom && length > 76) {
      auto validCharge = [&] {
        if (length <= 78) return true;
        const char d = line[78], sign = length > 79 ? line[79] : ' ';
        return (d == ' ' && (sign == ' ' || sign == '\r')) ||
               (std::isdigit(static_cast<unsigned char>(d)) && (sign == '+' || sign == '-'));
      };
      const bool digitInElement = std::isdigit(static_cast<unsigned char>(line[76])) ||
                                  (length > 77 && std::isdigit(static_cast<unsigned char>(line[77])));
      if (digitInElement || !validCharge()) {
        for (size_t c = 76; c < length && c < 80; ++c)
          if (line[c] != '\r') line[c] = ' ';
      }
    }
    start = end + 1;
  }
}

// PDB and mmCIF are ASCII. Bytes above 0x7f (a UTF-8 name in a REMARK, or garbage) become
// '?': gemmi shifts signed chars when it compares names, which is undefined for them.
void replaceNonAscii(std::string& text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) > 0x7f) c = '?';
}

gemmi::Structure structureFromPdbText(std::string text, const std::string& name) {
  replaceNonAscii(text);
  blankLegacyColumns(text.data(), text.size());
  return gemmi::read_pdb_from_memory(text.data(), text.size(), name);
}

gemmi::Structure readStructure(const std::filesystem::path& path) {
  gemmi::MaybeGzipped input(path.string());
  std::string text;
  if (input.is_compressed()) {
    gemmi::CharArray bytes = input.uncompress_into_buffer();
    text.assign(bytes.data(), bytes.size());
  } else {
    std::ifstream file(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    if (!file && !file.eof()) throw std::runtime_error("cannot read the file");
  }
  if (isPdbName(path)) return structureFromPdbText(std::move(text), path.string());
  replaceNonAscii(text);
  return gemmi::make_structure_from_doc(gemmi::cif::read_memory(text.data(), text.size(), path.string().c_str()), true);
}

// The atoms to draw; `name` is the file (or bundled model) for error messages.
std::vector<AtomRecord> atomsOf(const gemmi::Structure& structure, const std::string& name,
                                const MoleculeOptions& options) {
  if (structure.models.empty()) throw LoadError(name, "the file holds no model");
  std::vector<AtomRecord> atoms;
  const size_t models = options.allModels ? structure.models.size() : 1;
  for (size_t m = 0; m < models; ++m) {
    for (const gemmi::Chain& chain : structure.models[m].chains) {
      for (const gemmi::Residue& residue : chain.residues) {
        if (options.dropWaters && residue.is_water()) continue;
        for (const gemmi::Atom& atom : residue.atoms) {
          if (options.dropHydrogens && atom.is_hydrogen()) continue;
          if (atom.altloc != '\0' && atom.altloc != 'A') continue;  // first conformer only
          const glm::vec3 p(static_cast<float>(atom.pos.x), static_cast<float>(atom.pos.y),
                            static_cast<float>(atom.pos.z));
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            throw LoadError(name, "atom " + atom.name + " of residue " + residue.name + " " + residue.seqid.str() +
                                      " has a non-finite position");
          }
          atoms.push_back({p, atom.element.elem, m});
        }
      }
    }
  }
  if (atoms.empty()) throw LoadError(name, "no atoms left to draw (after the water/hydrogen filters)");
  return atoms;
}

// Pairs of atoms closer than their covalent radii allow (+0.4 angstrom), via a hash grid.
std::vector<std::pair<uint32_t, uint32_t>> findBonds(const std::vector<AtomRecord>& atoms) {
  constexpr float cell = 2.5f;
  auto key = [](const glm::ivec3& c) {
    return (static_cast<int64_t>(c.x) * 73856093) ^ (static_cast<int64_t>(c.y) * 19349663) ^
           (static_cast<int64_t>(c.z) * 83492791);
  };
  std::unordered_multimap<int64_t, uint32_t> grid;
  grid.reserve(atoms.size());
  for (uint32_t i = 0; i < atoms.size(); ++i) grid.emplace(key(glm::ivec3(glm::floor(atoms[i].position / cell))), i);
  std::vector<std::pair<uint32_t, uint32_t>> bonds;
  for (uint32_t i = 0; i < atoms.size(); ++i) {
    const glm::ivec3 c(glm::floor(atoms[i].position / cell));
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const glm::ivec3 n = c + glm::ivec3(dx, dy, dz);
          auto [first, last] = grid.equal_range(key(n));
          for (auto it = first; it != last; ++it) {
            const uint32_t j = it->second;
            if (j <= i || atoms[j].model != atoms[i].model) continue;
            if (glm::ivec3(glm::floor(atoms[j].position / cell)) != n) continue;  // hash collision
            const float d = glm::distance(atoms[i].position, atoms[j].position);
            const float limit =
                gemmi::covalent_radius(atoms[i].element) + gemmi::covalent_radius(atoms[j].element) + 0.4f;
            if (d > 0.4f && d < limit) bonds.emplace_back(i, j);
          }
        }
  }
  return bonds;
}

}  // namespace

uint32_t sphereDetailForTriangles(uint64_t atoms, uint64_t triangles) {
  uint32_t best = 0;
  double bestError = -1.0;
  for (uint32_t level = 0; level <= 5; ++level) {
    const double total = static_cast<double>(atoms) * 20.0 * std::pow(4.0, level);
    const double error = std::abs(total - static_cast<double>(triangles));
    if (bestError < 0 || error < bestError) {
      best = level;
      bestError = error;
    }
  }
  return best;
}

namespace {

void checkOptions(const MoleculeOptions& options) {
  if (!(options.radiusScale > 0.0f) || !(options.radiusScale <= 100.0f)) {
    throw Error(ErrorCode::InvalidArgument, "the radius scale must be a positive number up to 100");
  }
  if (options.detail && *options.detail > 5) throw Error(ErrorCode::InvalidArgument, "sphere detail must be 0..5");
}

// Sphere level per atom. With a triangle target (and no fixed detail), the atoms are
// split between the two adjacent levels that bracket it, the larger atoms getting the
// finer one, so the total lands within one atom's difference of the target.
std::vector<uint32_t> sphereLevels(const std::vector<AtomRecord>& atoms, const MoleculeOptions& options) {
  if (options.detail || !options.triangles)
    return std::vector<uint32_t>(atoms.size(), options.detail.value_or(kDefaultSphereDetail));
  const auto perAtom = [](uint32_t level) { return 20.0 * std::pow(4.0, level); };
  const double target = double(*options.triangles), n = double(atoms.size());
  uint32_t coarse = 0;
  while (coarse < 4 && n * perAtom(coarse + 1) <= target) ++coarse;
  const double finer = std::clamp((target - n * perAtom(coarse)) / (perAtom(coarse + 1) - perAtom(coarse)), 0.0, n);
  std::vector<uint32_t> order(atoms.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return gemmi::vdw_radius(atoms[a].element) > gemmi::vdw_radius(atoms[b].element);
  });
  std::vector<uint32_t> levels(atoms.size(), coarse);
  for (size_t i = 0; i < static_cast<size_t>(std::llround(finer)); ++i) levels[order[i]] = coarse + 1;
  return levels;
}

// Atoms (and bond halves) are the pieces: grouped from their boxes before tessellation,
// so a rank that holds some groups only builds only their triangles.
Scene moleculeScene(const std::vector<AtomRecord>& atoms, const std::string& name, const MoleculeOptions& options,
                    uint32_t groupSize, const GroupsToHold& hold, LoadTimings* timings, detail::Stopwatch& clock,
                    double parseMs) {
  const std::vector<uint32_t> levels = sphereLevels(atoms, options);
  std::vector<detail::UnitSphere> spheres;
  for (uint32_t level = 0; level <= *std::max_element(levels.begin(), levels.end()); ++level)
    spheres.push_back(detail::makeIcosphere(level));
  std::vector<uint32_t> colors(atoms.size());
  std::vector<float> radii(atoms.size());
  for (size_t i = 0; i < atoms.size(); ++i) {
    colors[i] = packColor(glm::vec4(cpkColor(atoms[i].element), 1.0f));
    radii[i] = gemmi::vdw_radius(atoms[i].element) * options.radiusScale;
  }
  struct BondHalf {
    glm::vec3 from, to;
    uint32_t color;
  };
  std::vector<BondHalf> halves;
  if (options.bonds) {
    for (auto [i, j] : findBonds(atoms)) {
      const glm::vec3 mid = 0.5f * (atoms[i].position + atoms[j].position);
      halves.push_back({atoms[i].position, mid, colors[i]});  // half in each atom's colour
      halves.push_back({mid, atoms[j].position, colors[j]});
    }
  }
  constexpr uint32_t kBondSides = 8;
  const detail::AppendPiece append = [&](Scene& scene, uint32_t id) {
    if (id < atoms.size())
      return detail::appendSphere(scene, spheres[levels[id]], atoms[id].position, radii[id], colors[id]);
    const BondHalf& b = halves[id - atoms.size()];
    detail::appendCylinder(scene, b.from, b.to, 0.2f, b.color, kBondSides);
  };
  // Each piece's box from its own vertices, built one at a time in a scratch scene.
  std::vector<detail::Piece> pieces(atoms.size() + halves.size());
  Scene scratch;
  for (uint32_t id = 0; id < pieces.size(); ++id) {
    scratch.vertices.clear();
    scratch.indices.clear();
    append(scratch, id);
    detail::Piece& piece = pieces[id];
    for (const Vertex& v : scratch.vertices) piece.bounds.extend(v.position);
    piece.triangles = uint32_t(scratch.indices.size() / 3);
    piece.vertices = uint32_t(scratch.vertices.size());
  }
  Scene scene;
  scene.name = name;
  scene.atomCount = atoms.size();
  scene.materials.push_back({.name = "cpk"});
  const double tessellateMs = clock.lap();
  detail::buildPieceGroups(scene, pieces, groupSize, append, hold);
  if (timings) *timings = {parseMs, tessellateMs, clock.lap()};
  return scene;
}

}  // namespace

Scene loadMolecule(const std::filesystem::path& path, const MoleculeOptions& options, uint32_t groupSize,
                   LoadTimings* timings, const GroupsToHold& hold) {
  detail::Stopwatch clock;
  checkOptions(options);
  if (!std::filesystem::is_regular_file(path)) throw LoadError(path.string(), "no such file");
  gemmi::Structure structure;
  try {
    structure = readStructure(path);
  } catch (const std::exception& e) {
    throw LoadError(path.string(), std::string("not a readable PDB/mmCIF file: ") + e.what());
  }
  const std::vector<AtomRecord> atoms = atomsOf(structure, path.string(), options);
  const double parseMs = clock.lap();
  return moleculeScene(atoms, path.filename().string(), options, groupSize, hold, timings, clock, parseMs);
}

Scene loadMoleculeFromPdbText(std::string text, const std::string& name, const MoleculeOptions& options,
                              uint32_t groupSize, const GroupsToHold& hold) {
  detail::Stopwatch clock;
  checkOptions(options);
  gemmi::Structure structure;
  try {
    structure = structureFromPdbText(std::move(text), name);
  } catch (const std::exception& e) {
    throw LoadError(name, std::string("not a readable PDB text: ") + e.what());
  }
  const std::vector<AtomRecord> atoms = atomsOf(structure, name, options);
  const double parseMs = clock.lap();
  return moleculeScene(atoms, name, options, groupSize, hold, nullptr, clock, parseMs);
}

}  // namespace sb
