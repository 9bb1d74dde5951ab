// Molecules: atom counts, element inference on legacy files, filters, models,
// formats, tessellation totals and bonds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

std::filesystem::path data(const char* name) { return std::filesystem::path(SORTBOTH_TEST_DATA) / "molecules" / name; }

// Colours of the atoms, from the first vertex of each sphere.
std::map<uint32_t, size_t> colourCounts(const Scene& s, size_t verticesPerAtom) {
  std::map<uint32_t, size_t> counts;
  for (size_t v = 0; v < s.atomCount * verticesPerAtom; v += verticesPerAtom) ++counts[s.vertices[v].color];
  return counts;
}

TEST(MoleculeLoader, LegacyPdbInfersElementsFromAtomNames) {
  const Scene s = loadMolecule(data("1hpv.pdb"));
  EXPECT_EQ(s.atomCount, 1631u);
  EXPECT_EQ(s.triangleCount(), 1631u * 80u) << "default detail 1: 80 triangles per atom";
  const auto counts = colourCounts(s, 42);  // icosphere level 1 has 42 vertices
  const uint32_t carbon = packColor({0.56f, 0.56f, 0.56f, 1}), oxygen = packColor({1, 0.05f, 0.05f, 1});
  const uint32_t nitrogen = packColor({0.19f, 0.31f, 0.97f, 1}), sulfur = packColor({1, 1, 0.19f, 1});
  const uint32_t unknown = packColor({1, 0.08f, 0.58f, 1});
  EXPECT_GT(counts.at(carbon), 800u);
  EXPECT_GT(counts.at(oxygen), 200u);
  EXPECT_GT(counts.at(nitrogen), 200u);
  EXPECT_GT(counts.at(sulfur), 0u);
  EXPECT_EQ(counts.count(unknown), 0u) << "every element was inferred";
}

TEST(MoleculeLoader, WaterHydrogenAndModelFilters) {
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb")).atomCount, 7u) << "first model only";
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb"), {.allModels = true}).atomCount, 14u);
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb"), {.dropWaters = true}).atomCount, 6u);
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb"), {.dropWaters = true, .dropHydrogens = true}).atomCount, 5u);
  EXPECT_LT(loadMolecule(data("1hpv.pdb"), {.dropWaters = true}).atomCount, 1631u);
}

TEST(MoleculeLoader, PdbCifAndGzipAgree) {
  const Scene pdb = loadMolecule(data("tiny_nmr.pdb"));
  for (const char* other : {"tiny_nmr.pdb.gz", "tiny.cif", "tiny.cif.gz"}) {
    const Scene s = loadModel(data(other));
    EXPECT_EQ(s.atomCount, pdb.atomCount) << other;
    EXPECT_EQ(s.bounds.min, pdb.bounds.min) << other;
    EXPECT_EQ(s.bounds.max, pdb.bounds.max) << other;
  }
}

TEST(MoleculeLoader, TessellationByDetailOrClosestTotal) {
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb"), {.detail = 0}).triangleCount(), 7u * 20u);
  EXPECT_EQ(loadMolecule(data("tiny_nmr.pdb"), {.detail = 3}).triangleCount(), 7u * 1280u);
  EXPECT_EQ(sphereDetailForTriangles(16755, 1340000), 1u);  // the dissertation's 1kx5 at 80 per atom
  EXPECT_EQ(sphereDetailForTriangles(58870, 1180000), 0u);  // 1aon at 20 per atom
  EXPECT_EQ(sphereDetailForTriangles(1631, 520000), 2u);    // 1hpv at 320 per atom
  EXPECT_EQ(loadMolecule(data("1hpv.pdb"), {.triangles = 1631 * 320}).triangleCount(), 1631u * 320u);  // a pure level
  // Between levels 2 and 3 the atoms split so the total lands within one atom's difference.
  const Scene mixed = loadMolecule(data("1hpv.pdb"), {.triangles = 1000000});
  EXPECT_NEAR(double(mixed.triangleCount()), 1e6, 1280 - 320);
  EXPECT_EQ(mixed.atomCount, 1631u);
  // Outside the range the nearest pure level is used: level 0 below, level 5 above.
  EXPECT_EQ(loadMolecule(data("1hpv.pdb"), {.triangles = 1000}).triangleCount(), 1631u * 20u);
  EXPECT_THROW(loadMolecule(data("tiny_nmr.pdb"), {.detail = 6}), Error);
  EXPECT_THROW(loadMolecule(data("tiny_nmr.pdb"), {.radiusScale = 0.0f}), Error);
}

TEST(MoleculeLoader, RadiusScaleAndBonds) {
  const Scene plain = loadMolecule(data("tiny_nmr.pdb"), {.detail = 0});
  const Scene small = loadMolecule(data("tiny_nmr.pdb"), {.detail = 0, .radiusScale = 0.5f});
  EXPECT_LT(glm::length(small.bounds.extent()), glm::length(plain.bounds.extent()));
  const Scene bonded = loadMolecule(data("tiny_nmr.pdb"), {.detail = 0, .bonds = true});
  // N-CA, CA-C, C=O, N-H, C-SG: five bonds, two 8-sided half cylinders (16 triangles) each.
  EXPECT_EQ(bonded.triangleCount(), plain.triangleCount() + 5u * 32u);
}

TEST(MoleculeLoader, BrokenFilesAreLoadErrors) {
  const auto folder = std::filesystem::temp_directory_path() / "sortboth-molecules";
  std::filesystem::create_directories(folder);
  const auto nan = folder / "nan.pdb";
  std::ofstream(nan) << "ATOM      1  CA  GLY A   1         nan   0.000   0.000  1.00  0.00           C\nEND\n";
  const auto empty = folder / "empty.pdb";
  std::ofstream(empty) << "HEADER    NOTHING\nEND\n";
  const auto badCif = folder / "bad.cif";
  std::ofstream(badCif) << "data_X\nloop_\n_atom_site.id\n_atom_site.Cartn_x\n1\n";
  for (const auto& path : {nan, empty, badCif, folder / "absent.pdb"}) {
    EXPECT_THROW(loadModel(path), LoadError) << path;
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace sb
