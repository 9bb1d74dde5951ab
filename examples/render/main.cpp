// sortboth-render: renders one frame, one tile of it or one depth slab of it on a
// single node and writes EXR or PNG. The per-node building block of every mode.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <filesystem>
#include <optional>

#include "common/arguments.hpp"
#include "common/cli_main.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/sortboth.hpp"

namespace {

struct Options {
  sb::cli::ModelArguments model;
  bool info = false;
  std::optional<uint32_t> cameraIndex;
  std::string size = "1280x960";
  std::string out = "out/render.exr";
  std::string tile;
  std::string slab;
  std::string slabRange;
  std::string depthOut;
  std::string view = "30,20,1";
  std::string format = "rgba8";
};

int run(const Options& o) {
  // Check every argument before the (slow) scene build and device creation.
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  const sb::OrbitView view = sb::cli::parseView(o.view);
  std::optional<sb::Rect> tile;
  if (!o.tile.empty()) {
    tile = sb::cli::parseRect(o.tile);
    if (tile->empty() || !tile->fitsIn(size.width, size.height)) {
      throw sb::Error(sb::ErrorCode::InvalidArgument,
                      fmt::format("tile {} is empty or outside the {}x{} frame", o.tile, size.width, size.height));
    }
  }
  std::optional<std::pair<uint32_t, uint32_t>> slabIndex;
  if (!o.slab.empty()) {
    slabIndex = sb::cli::parseSlabIndex(o.slab);
    if (slabIndex->second == 0 || slabIndex->first >= slabIndex->second) {
      throw sb::Error(sb::ErrorCode::InvalidArgument,
                      fmt::format("slab {} is out of range: need K >= 1 and 0 <= I < K", o.slab));
    }
  }
  std::optional<std::pair<float, float>> slabRange;
  if (!o.slabRange.empty()) {
    slabRange = sb::cli::parseFloatPair(o.slabRange);
    if (!(slabRange->first < slabRange->second)) {
      throw sb::Error(sb::ErrorCode::InvalidArgument, "slab range needs NEAR < FAR, got " + o.slabRange);
    }
  }
  if (o.format != "rgba8" && o.format != "rgba16f") {
    throw sb::Error(sb::ErrorCode::InvalidArgument, "format must be rgba8 or rgba16f, got " + o.format);
  }
  const std::filesystem::path out(o.out);
  const auto ext = out.extension().string();
  if (ext != ".exr" && ext != ".png")
    throw sb::Error(sb::ErrorCode::InvalidArgument, "--out must end in .exr or .png: " + o.out);
  if (!o.depthOut.empty() && std::filesystem::path(o.depthOut).extension() != ".exr") {
    throw sb::Error(sb::ErrorCode::InvalidArgument, "--depth-out must end in .exr: " + o.depthOut);
  }

  const sb::Scene scene = sb::cli::loadScene(o.model);
  if (o.info) {
    fmt::print("{}\n", sb::cli::sceneInfoJson(o.model, scene));
    return 0;
  }
  const float aspect = static_cast<float>(size.width) / static_cast<float>(size.height);
  sb::Camera camera = sb::Camera::orbit(scene.bounds, view, aspect);
  if (o.cameraIndex) {
    if (*o.cameraIndex >= scene.cameras.size()) {
      throw sb::Error(sb::ErrorCode::InvalidArgument, fmt::format("--camera-index {}: the model has {} camera(s)",
                                                                  *o.cameraIndex, scene.cameras.size()));
    }
    camera = sb::Camera::fromSceneCamera(scene.cameras[*o.cameraIndex], scene.bounds, aspect);
  }

  sb::RenderRequest request{.frameWidth = size.width, .frameHeight = size.height, .tile = tile};
  request.format = o.format == "rgba8" ? sb::PixelFormat::Rgba8 : sb::PixelFormat::Rgba16F;
  request.readDepth = !o.depthOut.empty();
  if (slabIndex) request.slab = sb::equalSlab(camera, scene.bounds, slabIndex->first, slabIndex->second);
  if (slabRange) request.slab = sb::slabFromEyeDistances(camera, slabRange->first, slabRange->second);

  sb::VulkanDevice device;
  sb::Renderer renderer(device, scene);
  const sb::Image image = renderer.render(camera, request);
  const sb::RenderStats& stats = renderer.lastStats();

  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  sb::writeImage(out, image, {.includeDepth = false});
  if (!o.depthOut.empty()) {
    try {
      sb::writeDepthImage(o.depthOut, image);
    } catch (...) {
      std::filesystem::remove(out);  // all outputs or none
      throw;
    }
  }
  fmt::print("wrote {} ({}x{} {}, '{}' {} triangles, {} drawn in {} draws, {:.1f} ms on {})\n", out.string(),
             image.width(), image.height(), sb::pixelFormatName(image.format()), scene.name, scene.triangleCount(),
             stats.trianglesDrawn, stats.drawCalls, stats.totalMs, device.deviceName());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Render one frame, tile or depth slab of a model or built-in scene with sortboth's per-node Vulkan renderer."};
  Options o;
  sb::cli::addModelOptions(app, o.model);
  app.add_flag("--info", o.info,
               "Print the scene as one JSON object (file, triangles, groups, atoms, bounds) and exit");
  app.add_option("--camera-index", o.cameraIndex, "Use the model's camera N (glTF cameras) instead of --view");
  app.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  app.add_option("--out", o.out, "Output image, .exr (half RGBA) or .png")->capture_default_str();
  app.add_option("--tile", o.tile, "Render only the tile X,Y,W,H of the frame; the output is tile-sized");
  auto* slab = app.add_option("--slab", o.slab, "Depth slab I/K: slab I of K equal eye-space divisions (0 = nearest)");
  auto* range = app.add_option("--slab-range", o.slabRange, "Depth slab NEAR,FAR in eye-space distance");
  slab->excludes(range);
  app.add_option("--depth-out", o.depthOut, "Also write the window depth as a float EXR (channel Z)");
  app.add_option("--view", o.view, "Camera AZ,EL,DIST: degrees, degrees, multiple of the framing distance")
      ->capture_default_str();
  app.add_option("--format", o.format, "Colour format: rgba8 or rgba16f")->capture_default_str();
  app.footer(
      "Environment: SB_VALIDATION=1 enables Vulkan validation; SB_VK_DEVICE=<index|name> picks a device;\n"
      "LP_NUM_THREADS sets lavapipe's rasterizer threads. Exit codes: 0 ok, 1 failure, 2 bad arguments.");
  return sb::cli::runTool("sortboth-render", app, argc, argv, [&] { return run(o); });
}
