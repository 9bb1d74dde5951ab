#pragma once
// Umbrella header of the sortboth library.
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/camera.hpp"
#include "sortboth/error.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/image.hpp"
#include "sortboth/image_io.hpp"
#include "sortboth/process_tuning.hpp"
#include "sortboth/model_loading.hpp"
#include "sortboth/renderer.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/slabs.hpp"
#include "sortboth/vulkan_device.hpp"
