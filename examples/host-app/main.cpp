// host-app: the smallest program that uses sortboth as a library. It renders the
// built-in molecule, checks that the picture is not empty and writes it out.
#include <cstdint>
#include <cstdio>
#include <sortboth/sortboth.hpp>

#include "check.comp.spv.h"

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "host-app.png";
  try {
    const sb::Scene scene = sb::makeBuiltinScene("molecule", {.triangles = 50000});
    sb::VulkanDevice device;  // SB_VALIDATION=1 turns on validation layers
    sb::Renderer renderer(device, scene);
    const uint32_t width = 320, height = 240;
    const sb::Camera camera = sb::Camera::orbit(scene.bounds, {}, float(width) / float(height));
    sb::RenderRequest request;
    request.frameWidth = width;
    request.frameHeight = height;
    const sb::Image image = renderer.render(camera, request);
    sb::writeImage(out, image);
    std::printf("host-app: %s, %llu triangles on %s, coverage %.1f %%, embedded shader of %zu words -> %s\n",
                scene.name.c_str(), static_cast<unsigned long long>(scene.triangleCount()), device.deviceName().c_str(),
                image.coverage() * 100.0, sizeof(check_comp_spv) / sizeof(uint32_t), out);
    return image.coverage() > 0.05 ? 0 : 1;
  } catch (const sb::Error& e) {
    std::fprintf(stderr, "host-app: %s\n", e.what());
    return 1;
  }
}
