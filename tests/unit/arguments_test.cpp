// The command-line value formats.
#include <gtest/gtest.h>

#include "common/arguments.hpp"
#include "sortboth/error.hpp"

namespace sb::cli {
namespace {

TEST(Arguments, SizesRectsSlabsAndLists) {
  EXPECT_EQ(parseSize("1280x960").width, 1280u);
  EXPECT_EQ(parseSize("7x3").height, 3u);
  EXPECT_EQ(parseRect("1,2,30,40"), (Rect{1, 2, 30, 40}));
  EXPECT_EQ(parseSlabIndex("2/5"), std::make_pair(2u, 5u));
  EXPECT_EQ(parseFloatPair("1.5,20"), std::make_pair(1.5f, 20.0f));
  EXPECT_EQ(parseView("10,-20,1.5").elevationDeg, -20.0f);
  EXPECT_EQ(parseCountList("100000,500000"), (std::vector<uint64_t>{100000, 500000}));
}

TEST(Arguments, FrameFileNamesTakeOneIntegerConversionOnly) {
  EXPECT_EQ(frameFileName("out/frame_%04d.exr", 7), "out/frame_0007.exr");
  EXPECT_EQ(frameFileName("f%d.png", 12), "f12.png");
  EXPECT_EQ(frameFileName("f%3d_100%%.exr", 5), "f  5_100%.exr");
  for (const char* bad : {"out/x_%s.exr", "out/%n.exr", "plain.exr", "%d_%d.exr", "%123d.exr", "%x.exr", "%", "%-5d"}) {
    EXPECT_THROW(frameFileName(bad, 1), Error) << bad;
  }
}

TEST(Arguments, MalformedValuesAreRejected) {
  for (const char* bad : {"0x10", "10x0", "10", "10x", "x10", "-5x5", "10x10x1", "axb", "99999999999x1"}) {
    EXPECT_THROW(parseSize(bad), Error) << bad;
  }
  EXPECT_THROW(parseRect("1,2,3"), Error);
  EXPECT_THROW(parseRect("1,2,3,-4"), Error);
  EXPECT_THROW(parseSlabIndex("2"), Error);
  EXPECT_THROW(parseFloatPair("1,nan"), Error);
  EXPECT_THROW(parseView("1,2,0"), Error);
  EXPECT_THROW(parseCountList("1,,2"), Error);
  EXPECT_THROW(parseCountList("0"), Error);
}

}  // namespace
}  // namespace sb::cli

#include <filesystem>
#include <fstream>

#include "common/camera_path.hpp"
#include "sortboth/builtin_scenes.hpp"

namespace sb::cli {
namespace {

TEST(CameraPaths, KeyFramesInterpolateAndHold) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 1000});
  const auto file = std::filesystem::temp_directory_path() / "sortboth-camera.json";
  std::ofstream(file)
      << R"({"keyframes":[{"frame":10,"azimuth":90,"elevation":0,"distance":1},{"frame":0,"azimuth":0,"elevation":0,"distance":1}]})";
  const CameraPath path = CameraPath::parse(file.string());
  auto same = [](const Camera& a, const Camera& b) { return a.view == b.view && a.projection == b.projection; };
  EXPECT_TRUE(same(path.at(scene, 5, 20, 1.0f), Camera::orbit(scene.bounds, {45, 0, 1}, 1.0f)));
  EXPECT_TRUE(same(path.at(scene, 30, 40, 1.0f), Camera::orbit(scene.bounds, {90, 0, 1}, 1.0f)));
  EXPECT_TRUE(same(CameraPath::parse("orbit").at(scene, 0, 4, 1.5f), Camera::orbit(scene.bounds, {30, 20, 1}, 1.5f)));
  std::ofstream(file) << "{\"keyframes\": []}";
  EXPECT_THROW(CameraPath::parse(file.string()), LoadError);
  std::ofstream(file) << "not json";
  EXPECT_THROW(CameraPath::parse(file.string()), LoadError);
  std::ofstream(file) << R"({"keyframes":[{"frame":1e400}]})";  // JSON that overflows a double: not readable
  EXPECT_THROW(CameraPath::parse(file.string()), LoadError);
  // Values that are not finite are bad arguments (exit 2), named.
  for (const char* bad :
       {R"({"keyframes":[{"frame":0,"azimuth":1e39}]})", R"({"keyframes":[{"frame":0,"distance":1e30}]})",
        R"({"keyframes":[{"frame":0,"elevation":-1e39}]})"}) {
    std::ofstream(file) << bad;
    try {
      CameraPath::parse(file.string());
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << bad << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("must be finite numbers"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(file);
  EXPECT_THROW(CameraPath::parse("/no/such/path.json"), LoadError);
  EXPECT_THROW(CameraPath::parse("gltf:x"), Error);
  EXPECT_THROW(CameraPath::parse("gltf:0").at(scene, 0, 1, 1.0f), Error) << "the built-in scene has no cameras";
}

}  // namespace
}  // namespace sb::cli
